// One map canvas of the compare page: walls, a state per cell (frames.js) in a palette, the
// start and goal markers and, at the end, the path. Both panes are one CompareView each;
// a click or drag reports the cell to main.js, which edits the shared map.

import { CellCanvas } from "../common/cellcanvas.js";

const FREE = [34, 41, 56];
const WALL = [120, 128, 146];
const MAX_SIDE = 440;

export const FIELD_PALETTE = [null, [60, 110, 170], [255, 190, 60]]; // none, fired, active
export const SEARCH_PALETTE = [null, [80, 200, 120], [70, 120, 200], [255, 90, 70]]; // none, open, closed, current

export class CompareView extends CellCanvas {
  constructor(canvas, palette, { onCell }) {
    super(canvas, { onCell });
    this.palette = palette;
    this.offscreen = document.createElement("canvas");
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
