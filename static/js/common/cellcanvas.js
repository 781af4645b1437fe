// A map canvas whose cells are squares of `cell` pixels: a press or drag reports each new cell
// under the pointer once (onCell(cell, "down" | "move")), and converts between cells and page
// coordinates. The compare and fleet views build on it (their drawing is their own).

export class CellCanvas {
  constructor(canvas, { onCell }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.onCell = onCell;
    this.height = 0;
    this.width = 0;
    this.cell = 1;
    this.dragging = null; // {last} while the pointer is down
    canvas.addEventListener("pointerdown", (e) => this.pointer(e, "down"));
    canvas.addEventListener("pointermove", (e) => this.pointer(e, "move"));
    window.addEventListener("pointerup", () => (this.dragging = null));
  }

  pointer(event, kind) {
    if (kind === "down") {
      event.preventDefault();
      this.dragging = { last: null };
    }
    if (!this.dragging) return;
    const cell = this.cellAt(event.clientX, event.clientY);
    if (cell == null) return;
    const last = this.dragging.last;
    if (last && last[0] === cell[0] && last[1] === cell[1]) return;
    this.dragging.last = cell;
    this.onCell(cell, kind);
  }

  // The cell [row, col] under a page (client) point, or null off the map.
  cellAt(clientX, clientY) {
    const box = this.canvas.getBoundingClientRect();
    const x = ((clientX - box.left - this.canvas.clientLeft) / this.canvas.clientWidth) * this.canvas.width;
    const y = ((clientY - box.top - this.canvas.clientTop) / this.canvas.clientHeight) * this.canvas.height;
    const cell = [Math.floor(y / this.cell), Math.floor(x / this.cell)];
    return cell[0] >= 0 && cell[1] >= 0 && cell[0] < this.height && cell[1] < this.width ? cell : null;
  }

  // The page (client) coordinates of a cell's centre.
  clientXY(r, c) {
    const box = this.canvas.getBoundingClientRect();
    const sx = this.canvas.clientWidth / this.canvas.width;
    const sy = this.canvas.clientHeight / this.canvas.height;
    return [
      box.left + this.canvas.clientLeft + (c + 0.5) * this.cell * sx,
      box.top + this.canvas.clientTop + (r + 0.5) * this.cell * sy,
    ];
  }
}
