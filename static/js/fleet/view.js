// The map canvas: free cells and walls (cached in an offscreen canvas), every agent's path,
// goal marker and disc in its own colour (colours.js), and the start waiting for its goal.
// `drawn` keeps the agent positions ([row, col], fractional between ticks) of the last draw.

import { agentColour } from "./colours.js";

const FREE = "rgb(34, 41, 56)";
const WALL = "rgb(120, 128, 146)";
const GRID_LINE = "rgba(14, 17, 23, 0.55)";
const MAX_SIDE = 640;

export class FleetView {
  constructor(canvas, { onCell }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.onCell = onCell;
    this.cell = 1;
    this.drawn = [];
    this.background = null;
    this.showPaths = true;
    this.dragging = null; // {button} while the mouse is down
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

  // The canvas (pixel) coordinates of a cell's centre.
  pixelXY(r, c) {
    return [Math.floor((c + 0.5) * this.cell), Math.floor((r + 0.5) * this.cell)];
  }

  setGrid(model) {
    this.height = model.height;
    this.width = model.width;
    this.cell = Math.max(1, Math.floor(MAX_SIDE / Math.max(model.height, model.width)));
    this.canvas.width = this.width * this.cell;
    this.canvas.height = this.height * this.cell;
    this.canvas.style.width = `${this.canvas.width}px`;
    this.canvas.style.height = `${this.canvas.height}px`;
    this.gridChanged(model);
  }

  gridChanged(model) {
    const { width, height, cell } = this;
    const bg = document.createElement("canvas");
    bg.width = width * cell;
    bg.height = height * cell;
    const ctx = bg.getContext("2d");
    ctx.fillStyle = FREE;
    ctx.fillRect(0, 0, bg.width, bg.height);
    ctx.fillStyle = WALL;
    for (let r = 0; r < height; r++) {
      for (let c = 0; c < width; c++) if (!model.free[r * width + c]) ctx.fillRect(c * cell, r * cell, cell, cell);
    }
    if (cell >= 6) {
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
    this.background = bg;
  }

  draw(model, t) {
    const { ctx, cell } = this;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    if (this.background) ctx.drawImage(this.background, 0, 0);
    const centre = (v) => (v + 0.5) * cell;
    const plan = model.plan;
    if (plan && plan.solved && this.showPaths) {
      ctx.lineWidth = Math.max(1, cell / 8);
      ctx.globalAlpha = 0.45;
      plan.paths.forEach((path, i) => {
        ctx.strokeStyle = agentColour(i);
        ctx.beginPath();
        path.forEach(([r, c], k) => (k === 0 ? ctx.moveTo(centre(c), centre(r)) : ctx.lineTo(centre(c), centre(r))));
        ctx.stroke();
      });
      ctx.globalAlpha = 1;
    }
    // goal markers: a ring and a centre dot in the agent's colour
    model.agents.forEach((a, i) => {
      const colour = agentColour(i);
      const [r, c] = a.goal;
      ctx.fillStyle = colour;
      if (cell >= 6) {
        ctx.strokeStyle = colour;
        ctx.lineWidth = Math.max(1.5, cell / 10);
        const inset = cell * 0.16;
        ctx.strokeRect(c * cell + inset, r * cell + inset, cell - 2 * inset, cell - 2 * inset);
        const dot = Math.max(2, Math.round(cell * 0.16));
        ctx.fillRect(Math.floor(centre(c)) - dot + 1, Math.floor(centre(r)) - dot + 1, 2 * dot - 1, 2 * dot - 1);
      } else {
        ctx.fillRect(c * cell, r * cell, cell, cell);
      }
    });
    // the agents: at their path's cell at tick t, or on their start before a plan
    const solved = plan && plan.solved;
    this.drawn = model.agents.map((a, i) => (solved ? model.position(i, t) : [a.start[0], a.start[1]]));
    const radius = Math.max(1, cell * 0.38);
    this.drawn.forEach(([r, c], i) => {
      ctx.fillStyle = agentColour(i);
      ctx.beginPath();
      ctx.arc(centre(c), centre(r), radius, 0, 2 * Math.PI);
      ctx.fill();
    });
    if (model.pending) {
      const [r, c] = model.pending;
      ctx.strokeStyle = "#ffffff";
      ctx.setLineDash([3, 2]);
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      ctx.arc(centre(c), centre(r), radius, 0, 2 * Math.PI);
      ctx.stroke();
      ctx.setLineDash([]);
    }
  }
}
