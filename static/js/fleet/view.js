// The map canvas: free cells and walls (cached in an offscreen canvas), every agent's path,
// goal marker and disc in its own colour (colours.js), and the start waiting for its goal.
// `drawn` keeps the agent positions ([row, col], fractional between ticks) of the last draw.

import { CellCanvas, fitCells, gridBackground } from "../common/cellcanvas.js";
import { agentColour } from "./colours.js";

const MAX_SIDE = 640;

export class FleetView extends CellCanvas {
  constructor(canvas, { onCell }) {
    super(canvas, { onCell });
    this.drawn = [];
    this.background = null;
    this.showPaths = true;
  }

  // The canvas (pixel) coordinates of a cell's centre.
  pixelXY(r, c) {
    return [Math.floor((c + 0.5) * this.cell), Math.floor((r + 0.5) * this.cell)];
  }

  setGrid(model) {
    this.height = model.height;
    this.width = model.width;
    this.cell = fitCells(this.canvas, model.height, model.width, MAX_SIDE);
    this.gridChanged(model);
  }

  gridChanged(model) {
    this.background = gridBackground(model.free, this.height, this.width, this.cell, 6);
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
