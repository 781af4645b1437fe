// The car page's canvas: the grid (cached offscreen), the field at one heading bin as a heat
// map, the path split into forward and reverse runs, the footprint along it, and the start
// and goal poses as footprints with an arrow. `drawn` keeps what the last draw put on the
// canvas, in metres, for the tests.

import {
  CAR_STATE_COLOURS,
  footprint,
  footprintStops,
  FORWARD,
  gearRuns,
  REVERSE,
  vehicleLength,
} from "../common/car.js";
import { fitCells, gridBackground } from "../common/cellcanvas.js";

export { FORWARD, REVERSE };
const START = "#4cd38a";
const GOAL = "#f2c14e";
const MAX_SIDE = 720;

// A perceptual-ish ramp (dark violet near the goal, yellow far) for the field.
function heat(t) {
  const stops = [
    [48, 18, 110],
    [160, 40, 120],
    [235, 110, 60],
    [250, 230, 120],
  ];
  const x = Math.min(1, Math.max(0, t)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(x));
  const f = x - i;
  return stops[i].map((v, k) => Math.round(v + f * (stops[i + 1][k] - v)));
}

export class CarView {
  constructor(canvas, { onPress, onMove, onRelease }) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d");
    this.cell = 1;
    this.background = null;
    this.heat = null; // {bin, canvas} of the field layer drawn
    this.showField = true;
    this.drawn = { path: [], gears: [], footprints: [], bin: null, car: null };
    this.dragging = false;
    canvas.addEventListener("pointerdown", (e) => {
      e.preventDefault();
      this.dragging = true;
      onPress(this.pointAt(e));
    });
    canvas.addEventListener("pointermove", (e) => {
      if (this.dragging) onMove(this.pointAt(e));
    });
    window.addEventListener("pointerup", (e) => {
      if (!this.dragging) return;
      this.dragging = false;
      onRelease(this.pointAt(e));
    });
  }

  // The pointer as canvas pixels and as grid units ([col, row], fractional).
  pointAt(event) {
    const box = this.canvas.getBoundingClientRect();
    const px = ((event.clientX - box.left - this.canvas.clientLeft) / this.canvas.clientWidth) * this.canvas.width;
    const py = ((event.clientY - box.top - this.canvas.clientTop) / this.canvas.clientHeight) * this.canvas.height;
    return { px, py, col: px / this.cell, row: py / this.cell };
  }

  // Page (client) coordinates of a point in grid units ([col, row], fractional).
  clientXY(col, row) {
    const box = this.canvas.getBoundingClientRect();
    const sx = this.canvas.clientWidth / this.canvas.width;
    const sy = this.canvas.clientHeight / this.canvas.height;
    return [box.left + this.canvas.clientLeft + col * this.cell * sx, box.top + this.canvas.clientTop + row * this.cell * sy];
  }

  setGrid(model) {
    this.height = model.height;
    this.width = model.width;
    this.cell = fitCells(this.canvas, model.height, model.width, MAX_SIDE);
    this.gridChanged(model);
  }

  gridChanged(model) {
    this.background = gridBackground(model.free, this.height, this.width, this.cell, 8);
    this.heat = null;
  }

  // The field at bin `bin` as one pixel a cell (drawn scaled): the cost to the goal over the
  // largest finite cost of that bin; unreachable and blocked states stay clear.
  heatLayer(model, bin) {
    if (this.heat && this.heat.bin === bin && this.heat.field === model.field) return this.heat.canvas;
    const [h, w] = model.fieldShape;
    let top = 0;
    for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) {
      const d = model.fieldAt(r, c, bin);
      if (Number.isFinite(d) && d > top) top = d;
    }
    const layer = document.createElement("canvas");
    layer.width = w;
    layer.height = h;
    const ctx = layer.getContext("2d");
    const image = ctx.createImageData(w, h);
    for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) {
      const d = model.fieldAt(r, c, bin);
      if (!Number.isFinite(d)) continue;
      const [red, green, blue] = heat(top > 0 ? d / top : 0);
      const i = 4 * (r * w + c);
      image.data[i] = red;
      image.data[i + 1] = green;
      image.data[i + 2] = blue;
      image.data[i + 3] = 255;
    }
    ctx.putImageData(image, 0, 0);
    this.heat = { bin, field: model.field, canvas: layer, top };
    return layer;
  }

  // Canvas pixels of a point in metres.
  pixel(model, x, y) {
    const [col, row] = model.toCells(x, y);
    return [col * this.cell, row * this.cell];
  }

  // The footprint at `pose` stroked in `colour` (and filled in `fill` when given).
  outline(model, vehicle, pose, colour, width, fill = null) {
    const { ctx } = this;
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.beginPath();
    footprint(vehicle, pose).forEach(([x, y], k) => {
      const [px, py] = this.pixel(model, x, y);
      if (k === 0) ctx.moveTo(px, py);
      else ctx.lineTo(px, py);
    });
    ctx.closePath();
    if (fill) {
      ctx.fillStyle = fill;
      ctx.fill();
    }
    ctx.stroke();
  }

  arrow(model, vehicle, [x, y, theta], colour) {
    const { ctx } = this;
    const reach = Math.max(vehicleLength(vehicle) * 0.8, (6 * model.resolution * 8) / this.cell);
    const [ax, ay] = this.pixel(model, x, y);
    const [bx, by] = this.pixel(model, x + reach * Math.cos(theta), y + reach * Math.sin(theta));
    ctx.strokeStyle = colour;
    ctx.fillStyle = colour;
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(ax, ay);
    ctx.lineTo(bx, by);
    ctx.stroke();
    const back = Math.atan2(ay - by, ax - bx);
    ctx.beginPath();
    ctx.moveTo(bx, by);
    ctx.lineTo(bx + 8 * Math.cos(back + 0.45), by + 8 * Math.sin(back + 0.45));
    ctx.lineTo(bx + 8 * Math.cos(back - 0.45), by + 8 * Math.sin(back - 0.45));
    ctx.closePath();
    ctx.fill();
    ctx.beginPath();
    ctx.arc(ax, ay, 3, 0, 2 * Math.PI);
    ctx.fill();
  }

  // `car`: a session's car driving live ({pose, state, ...}; null: none), drawn filled at
  // its pose in its state's colour.
  draw(model, vehicle, bin, car = null) {
    const { ctx } = this;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    if (this.background) ctx.drawImage(this.background, 0, 0);
    this.drawn = { path: [], gears: [], footprints: [], bin: null, car: null };
    if (model.field && this.showField && bin != null) {
      ctx.imageSmoothingEnabled = false;
      ctx.globalAlpha = 0.7;
      ctx.drawImage(this.heatLayer(model, bin), 0, 0, this.canvas.width, this.canvas.height);
      ctx.globalAlpha = 1;
      this.drawn.bin = bin;
    }
    const plan = model.plan;
    if (plan && plan.reached) {
      const poses = plan.poses;
      // the footprint every car length along the path, in the colour of its gear
      for (const i of footprintStops(poses, Math.max(vehicleLength(vehicle), model.resolution))) {
        const colour = `rgba(${(plan.reverse[i] ? REVERSE : FORWARD).join(", ")}, 0.55)`;
        this.outline(model, vehicle, poses[i], colour, 1.25);
        this.drawn.footprints.push([...poses[i]]);
      }
      // the path: one polyline per run of one gear (a cusp starts the next run)
      ctx.lineWidth = Math.max(2, this.cell / 4);
      ctx.lineJoin = "round";
      for (const run of gearRuns(plan.reverse)) {
        ctx.strokeStyle = `rgb(${(run.reverse ? REVERSE : FORWARD).join(", ")})`;
        ctx.beginPath();
        ctx.moveTo(...this.pixel(model, poses[run.from][0], poses[run.from][1]));
        for (let j = run.from + 1; j <= run.to; j++) ctx.lineTo(...this.pixel(model, poses[j][0], poses[j][1]));
        ctx.stroke();
      }
      this.drawn.path = poses.map((p) => [p[0], p[1]]);
      this.drawn.gears = [...plan.reverse];
    }
    if (model.start) {
      const s = [model.start.x, model.start.y, model.start.theta];
      this.outline(model, vehicle, s, START, 2);
      this.arrow(model, vehicle, s, START);
    }
    if (model.goal) {
      const g = [model.goal.x, model.goal.y, model.goal.theta];
      this.outline(model, vehicle, g, GOAL, 2);
      this.arrow(model, vehicle, g, GOAL);
    }
    if (car) {
      const colour = CAR_STATE_COLOURS[car.state] || CAR_STATE_COLOURS.planning;
      this.outline(model, car.vehicle, car.pose, "#0b0d12", 2, colour);
      this.drawn.car = { pose: [...car.pose], state: car.state, outline: footprint(car.vehicle, car.pose) };
    }
  }
}
