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

const FREE = "rgb(34, 41, 56)";
const WALL = "rgb(120, 128, 146)";
const GRID_LINE = "rgba(14, 17, 23, 0.55)";

// Size `canvas` for a height x width grid in square cells no bigger than maxSide pixels
// across the longer side; returns the cell's side in pixels.
export function fitCells(canvas, height, width, maxSide) {
  const cell = Math.max(1, Math.floor(maxSide / Math.max(height, width)));
  canvas.width = width * cell;
  canvas.height = height * cell;
  canvas.style.width = `${canvas.width}px`;
  canvas.style.height = `${canvas.height}px`;
  return cell;
}

// An offscreen canvas with the free cells and walls (free: 1 free, row-major) and, from
// `linesFrom` pixels a cell on, the grid lines: drawn once, copied on every frame.
export function gridBackground(free, height, width, cell, linesFrom = 6) {
  const bg = document.createElement("canvas");
  bg.width = width * cell;
  bg.height = height * cell;
  const ctx = bg.getContext("2d");
  ctx.fillStyle = FREE;
  ctx.fillRect(0, 0, bg.width, bg.height);
  ctx.fillStyle = WALL;
  for (let r = 0; r < height; r++) {
    for (let c = 0; c < width; c++) if (!free[r * width + c]) ctx.fillRect(c * cell, r * cell, cell, cell);
  }
  if (cell >= linesFrom) {
    ctx.strokeStyle = GRID_LINE;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let r = 1; r < height; r++) {
      ctx.moveTo(0, r * cell + 0.5);
      ctx.lineTo(bg.width, r * cell + 0.5);
    }
    for (let c = 1; c < width; c++) {
      ctx.moveTo(c * cell + 0.5, 0);
      ctx.lineTo(c * cell + 0.5, bg.height);
    }
    ctx.stroke();
  }
  return bg;
}
