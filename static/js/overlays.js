// What the map draws over its cells, one layer each: grid lines (zoomed in), the planned
// path, the early stops, the start and goal markers, the walking robot, the session's car. A layer is
// `{ name, draw(ctx, renderer, size), boxes(renderer) }`; the renderer draws LAYERS in order
// (render.js `addLayer` puts new ones, e.g. a cost layer or moving obstacles, among them).
// `boxes` gives the canvas rectangles [x0, y0, x1, y1] (CSS pixels) its drawing covers: a
// paint redraws only its part of the canvas unless that touches one (an antialiased shape
// drawn under a clip comes out a shade different); null, or no `boxes`: anywhere (the
// canvas is then redrawn whole).

import { CAR_STATE_COLOURS, footprint, FORWARD, gearRuns, REVERSE, vehicleLength } from "./common/car.js";

// The square of half-side `half` around a cell's centre.
const around = (r, cell, half) => {
  const [x, y] = r.center(cell);
  return [x - half, y - half, x + half, y + half];
};

// The side of the start's circle and of a goal's square [px] at `scale` px a cell: never
// under 14 px, so they stay visible and easy to grab when zoomed out (paint.js grabs a
// marker anywhere it is drawn).
export const markerSize = (scale) => Math.max(14, scale * 0.9);

const marker = (ctx, r, cell, color, shape) => {
  if (!cell) return;
  const [x, y] = r.center(cell);
  const s = markerSize(r.view.scale);
  ctx.fillStyle = color;
  ctx.strokeStyle = "#0b0d12";
  ctx.lineWidth = 2;
  ctx.beginPath();
  if (shape === "circle") ctx.arc(x, y, s / 2, 0, 2 * Math.PI);
  else ctx.rect(x - s / 2, y - s / 2, s, s);
  ctx.fill();
  ctx.stroke();
};

const cross = (ctx, r, cell, color) => {
  const [x, y] = r.center(cell);
  const s = Math.max(6, r.view.scale * 0.45);
  ctx.strokeStyle = color;
  ctx.lineWidth = 2.5;
  ctx.beginPath();
  ctx.moveTo(x - s, y - s);
  ctx.lineTo(x + s, y + s);
  ctx.moveTo(x + s, y - s);
  ctx.lineTo(x - s, y + s);
  ctx.stroke();
};

export const gridLines = {
  name: "grid-lines",
  boxes: (r) => (r.view.scale < 10 ? [] : null), // (drawn zoomed in: all over the view)
  draw(ctx, r, { w, h }) {
    const g = r.model.grid;
    const v = r.view;
    if (v.scale < 10) return;
    const c0 = Math.max(0, Math.floor(-v.ox / v.scale));
    const c1 = Math.min(g.width, Math.ceil((w - v.ox) / v.scale));
    const r0 = Math.max(0, Math.floor(-v.oy / v.scale));
    const r1 = Math.min(g.height, Math.ceil((h - v.oy) / v.scale));
    ctx.beginPath();
    for (let c = c0; c <= c1; c++) {
      const x = Math.round(v.ox + c * v.scale) + 0.5;
      ctx.moveTo(x, v.oy + r0 * v.scale);
      ctx.lineTo(x, v.oy + r1 * v.scale);
    }
    for (let row = r0; row <= r1; row++) {
      const y = Math.round(v.oy + row * v.scale) + 0.5;
      ctx.moveTo(v.ox + c0 * v.scale, y);
      ctx.lineTo(v.ox + c1 * v.scale, y);
    }
    ctx.strokeStyle = "rgba(0, 0, 0, 0.28)";
    ctx.lineWidth = 1;
    ctx.stroke();
  },
};

export const pathLayer = {
  name: "path",
  boxes(r) {
    const path = r.model.path;
    if (!path || path.length < 2) return [];
    let [x0, y0, x1, y1] = [Infinity, Infinity, -Infinity, -Infinity];
    for (const cell of path) {
      const [x, y] = r.center(cell);
      [x0, y0, x1, y1] = [Math.min(x0, x), Math.min(y0, y), Math.max(x1, x), Math.max(y1, y)];
    }
    const pad = Math.max(5, r.view.scale * 0.42) / 2 + 2;
    return [[x0 - pad, y0 - pad, x1 + pad, y1 + pad]];
  },
  draw(ctx, r) {
    const path = r.model.path;
    if (!path || path.length < 2) return;
    ctx.save();
    ctx.lineJoin = "round";
    ctx.lineCap = "round";
    ctx.beginPath();
    path.forEach((cell, i) => {
      const [x, y] = r.center(cell);
      if (i === 0) ctx.moveTo(x, y);
      else ctx.lineTo(x, y);
    });
    // White on a dark casing reads on the dark map and on the light end of the heat map.
    ctx.strokeStyle = "rgba(0, 0, 0, 0.7)";
    ctx.lineWidth = Math.max(5, r.view.scale * 0.42);
    ctx.stroke();
    ctx.strokeStyle = "#f4f7fb";
    ctx.lineWidth = Math.max(2.5, r.view.scale * 0.22);
    ctx.stroke();
    ctx.restore();
  },
};

export const stopsLayer = {
  name: "stops",
  boxes: (r) => (r.model.stops || []).map((s) => around(r, s, Math.max(6, r.view.scale * 0.45) + 3)),
  draw(ctx, r) {
    for (const s of r.model.stops || []) cross(ctx, r, s, "#f2c14e");
  },
};

// The start and the goals, or where the painter is dragging one of them (renderer.preview:
// a goal with an index moves that goal; without one it stands for the only goal).
export const markersLayer = {
  name: "markers",
  boxes(r) {
    const m = r.model;
    const half = markerSize(r.view.scale) / 2 + 2;
    const cells = [m.start, m.goal, ...(m.goals || []), r.preview?.cell].filter(Boolean);
    return cells.map((cell) => around(r, cell, half));
  },
  draw(ctx, r) {
    const m = r.model;
    const p = r.preview;
    let goals = m.goals?.length ? m.goals : m.goal ? [m.goal] : [];
    if (p?.which === "goal") {
      goals = p.index == null ? [p.cell] : goals.map((g, i) => (i === p.index ? p.cell : g));
    }
    for (const g of goals) marker(ctx, r, g, "#ff5d73", "square");
    marker(ctx, r, p?.which === "start" ? p.cell : m.start, "#4cd38a", "circle");
  },
};

export const robotLayer = {
  name: "robot",
  boxes(r) {
    const pos = r.walkPosition();
    return pos ? [around(r, pos.cell, Math.max(6, r.view.scale * 0.36) + 16)] : []; // + its glow
  },
  draw(ctx, r) {
    const pos = r.walkPosition();
    if (!pos) return;
    const [x, y] = r.center(pos.cell);
    const radius = Math.max(6, r.view.scale * 0.36);
    ctx.save();
    ctx.shadowColor = "rgba(255, 255, 255, 0.6)";
    ctx.shadowBlur = 10;
    ctx.fillStyle = "#ffd166";
    ctx.strokeStyle = "#0b0d12";
    ctx.lineWidth = 2.5;
    ctx.beginPath();
    ctx.arc(x, y, radius, 0, 2 * Math.PI);
    ctx.fill();
    ctx.stroke();
    ctx.restore();
  },
};

// Moving obstacles (POST /api/sessions/{id}/movers): rectangles, from the movers events.
export const moversLayer = {
  name: "movers",
  boxes: (r) => (r.movers?.length || r.moverPreview ? null : []), // arrows: redraw it all
  draw(ctx, r) {
    const movers = r.movers;
    if ((!movers || !movers.length) && !r.moverPreview) return;
    const v = r.view;
    ctx.save();
    ctx.fillStyle = "rgba(180, 120, 255, 0.75)";
    ctx.strokeStyle = "#0b0d12";
    ctx.lineWidth = 1.5;
    const box = ([[r0, c0], [r1, c1]]) => [
      v.ox + Math.min(c0, c1) * v.scale,
      v.oy + Math.min(r0, r1) * v.scale,
      (Math.abs(c1 - c0) + 1) * v.scale,
      (Math.abs(r1 - r0) + 1) * v.scale,
    ];
    const arrow = (cells, [dr, dc]) => {
      if (!dr && !dc) return;
      const [x, y, w, h] = box(cells);
      const [cx, cy] = [x + w / 2, y + h / 2];
      const len = Math.max(w, h) / 2 + v.scale;
      const [ex, ey] = [cx + dc * len, cy + dr * len];
      ctx.beginPath();
      ctx.moveTo(cx, cy);
      ctx.lineTo(ex, ey);
      ctx.stroke();
    };
    const preview = r.moverPreview;
    for (const [i, m] of (movers || []).entries()) {
      const [x, y, w, h] = box(m.cells);
      ctx.fillRect(x, y, w, h);
      ctx.strokeRect(x, y, w, h);
      let velocity = m.velocity;
      if (preview?.velocity?.index === i) {
        const { from, to } = preview.velocity;
        velocity = [Math.sign(to[0] - from[0]), Math.sign(to[1] - from[1])];
      }
      ctx.save();
      ctx.strokeStyle = "#e8dcff";
      ctx.lineWidth = 2;
      arrow(m.cells, velocity);
      ctx.restore();
    }
    if (preview?.rect) {
      ctx.setLineDash([4, 3]);
      ctx.strokeStyle = "#b478ff";
      ctx.strokeRect(...box(preview.rect));
    }
    ctx.restore();
  },
};

// The session's own robot (POST /api/sessions/{id}/robot), drawn from its robot events:
// every viewer of the session sees it walk, wait and re-route as the map changes.
const ROBOT_COLORS = { walking: "#5ad1ff", reached: "#4cd38a", blocked: "#ff5d73" };

export const serverRobotLayer = {
  name: "server-robot",
  boxes(r) {
    const robot = r.serverRobot;
    return robot?.cell ? [around(r, robot.cell, Math.max(6, r.view.scale * 0.42) + 3)] : [];
  },
  draw(ctx, r) {
    const robot = r.serverRobot;
    if (!robot || !robot.cell) return;
    const [x, y] = r.center(robot.cell);
    const half = Math.max(6, r.view.scale * 0.42);
    ctx.save();
    ctx.fillStyle = ROBOT_COLORS[robot.state] || "#c9d2e3";
    ctx.strokeStyle = "#0b0d12";
    ctx.lineWidth = 2.5;
    ctx.beginPath(); // a diamond, unlike the plan's walking disc
    ctx.moveTo(x, y - half);
    ctx.lineTo(x + half, y);
    ctx.lineTo(x, y + half);
    ctx.lineTo(x - half, y);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
    ctx.restore();
  },
};

// The session's car (PUT /api/sessions/{id}/car), from its car events: the planned path
// (forward runs and reverse runs in the car page's colours) and the footprint at its pose,
// filled in its state's colour, with a tick towards its heading. Poses are metres in the
// car's frame (its resolution and origin: ROS map_server's, row 0 at the top).
export function carCanvasPoint(r, car, [x, y]) {
  const v = r.view;
  const col = (x - car.origin[0]) / car.resolution;
  const row = r.model.grid.height - (y - car.origin[1]) / car.resolution;
  return [v.ox + col * v.scale, v.oy + row * v.scale];
}

export const carLayer = {
  name: "car",
  boxes: (r) => (r.car ? null : []), // a footprint at any angle: redraw it all
  draw(ctx, r) {
    const car = r.car;
    if (!car || !r.model?.grid) return;
    const at = (p) => carCanvasPoint(r, car, p);
    ctx.save();
    ctx.lineJoin = "round";
    const path = car.path;
    if (path && path.poses.length > 1) {
      ctx.lineWidth = Math.max(2, r.view.scale / 4);
      for (const run of gearRuns(path.reverse)) {
        ctx.strokeStyle = `rgb(${(run.reverse ? REVERSE : FORWARD).join(", ")})`;
        ctx.beginPath();
        ctx.moveTo(...at(path.poses[run.from]));
        for (let j = run.from + 1; j <= run.to; j++) ctx.lineTo(...at(path.poses[j]));
        ctx.stroke();
      }
    }
    const outline = footprint(car.vehicle, car.pose).map(at);
    ctx.fillStyle = CAR_STATE_COLOURS[car.state] || CAR_STATE_COLOURS.planning;
    ctx.strokeStyle = "#0b0d12";
    ctx.lineWidth = 2;
    ctx.beginPath();
    outline.forEach(([px, py], k) => (k === 0 ? ctx.moveTo(px, py) : ctx.lineTo(px, py)));
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
    const [cx, cy] = at(car.pose);
    const reach = Math.max(8, (vehicleLength(car.vehicle) / car.resolution) * r.view.scale * 0.6);
    ctx.beginPath();
    ctx.moveTo(cx, cy);
    ctx.lineTo(cx + reach * Math.cos(car.pose[2]), cy - reach * Math.sin(car.pose[2]));
    ctx.stroke();
    ctx.restore();
    r.carDrawn = { pose: [...car.pose], state: car.state, outline, path: path ? path.poses.length : 0 };
  },
};

export const LAYERS = [
  gridLines,
  pathLayer,
  stopsLayer,
  moversLayer,
  markersLayer,
  robotLayer,
  serverRobotLayer,
  carLayer,
];
