// One map canvas of the compare page: walls, a state per cell (frames.js) in a palette, the
// start and goal markers and, at the end, the path. Both panes are one CompareView each;
// a click or drag reports the cell to main.js, which edits the shared map.

const FREE = [34, 41, 56];
const WALL = [120, 128, 146];
const MAX_SIDE = 440;

export const FIELD_PALETTE = [null, [60, 110, 170], [255, 190, 60]]; // none, fired, active
export const SEARCH_PALETTE = [null, [80, 200, 120], [70, 120, 200], [255, 90, 70]]; // none, open, closed, current

export class CompareView {
  constructor(canvas, palette, { onCell }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.palette = palette;
    this.onCell = onCell;
    this.height = 0;
    this.width = 0;
    this.cell = 1;
    this.dragging = null;
    this.offscreen = document.createElement("canvas");
    canvas.addEventListener("pointerdown", (e) => this.pointer(e, "down"));
    canvas.addEventListener("pointermove", (e) => this.pointer(e, "move"));
    window.addEventListener("pointerup", () => (this.dragging = null));
  }

  setSize(height, width) {
    this.height = height;
    this.width = width;
    this.cell = Math.max(1, Math.floor(MAX_SIDE / Math.max(height, width)));
    this.canvas.width = this.cell * width;
    this.canvas.height = this.cell * height;
    this.offscreen.width = width;
    this.offscreen.height = height;
    this.image = this.offscreen.getContext("2d").createImageData(width, height);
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
    return [box.left + this.canvas.clientLeft + (c + 0.5) * this.cell * sx, box.top + this.canvas.clientTop + (r + 0.5) * this.cell * sy];
  }

  // free: Uint8Array (1 free); states: Uint8Array or null; path: [[r, c], ...] or null.
  draw(free, states, start, goal, path) {
    const data = this.image.data;
    for (let i = 0; i < free.length; i++) {
      const colour = !free[i] ? WALL : (states && this.palette[states[i]]) || FREE;
      data[4 * i] = colour[0];
      data[4 * i + 1] = colour[1];
      data[4 * i + 2] = colour[2];
      data[4 * i + 3] = 255;
    }
    this.offscreen.getContext("2d").putImageData(this.image, 0, 0);
    const ctx = this.ctx;
    ctx.imageSmoothingEnabled = false;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.drawImage(this.offscreen, 0, 0, this.canvas.width, this.canvas.height);
    const k = this.cell;
    if (path && path.length > 1) {
      ctx.strokeStyle = "rgb(255, 80, 200)";
      ctx.lineWidth = Math.max(2, k / 3);
      ctx.lineJoin = "round";
      ctx.beginPath();
      path.forEach(([r, c], i) => (i ? ctx.lineTo((c + 0.5) * k, (r + 0.5) * k) : ctx.moveTo((c + 0.5) * k, (r + 0.5) * k)));
      ctx.stroke();
    }
    const marker = (cell, fill) => {
      if (!cell) return;
      const radius = Math.max(3, k * 0.45);
      ctx.fillStyle = fill;
      ctx.strokeStyle = "rgb(14, 17, 23)";
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc((cell[1] + 0.5) * k, (cell[0] + 0.5) * k, radius, 0, 2 * Math.PI);
      ctx.fill();
      ctx.stroke();
    };
    marker(start, "rgb(90, 220, 255)");
    marker(goal, "rgb(255, 100, 100)");
  }
}
