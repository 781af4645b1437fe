// The car page: a car-like robot on a 2-D map, planned by POST /api/car/plan on the heading
// lattice. Wiring only: the problem (model.js), the canvas (view.js), the toolbar, the θ
// slider; `window.neurofieldCar` exposes a read-only state for the tests.

import { api } from "../api.js";
import { CarModel } from "./model.js";
import { CarView } from "./view.js";

const $ = (id) => document.getElementById(id);
const model = new CarModel();
const view = new CarView($("car-canvas"), { onPress: pressed, onMove: moved, onRelease: released });
let tool = "start";
let paintWall = true;
let drag = null; // {anchor: [x, y] m, pose} while a pose is dragged
let planning = false;
let plans = 0; // answers shown so far (reached, not reached or refused)
let lastBody = null;
const MIN_DRAG_PX = 4; // a shorter drag keeps the pose's heading

function say(text, kind = "info") {
  const m = $("message");
  m.textContent = text;
  m.dataset.kind = kind;
}

function vehicle() {
  const number = (id, name) => {
    const v = Number($(id).value);
    if (!Number.isFinite(v) || v <= 0) throw new Error(`${name}: a positive number of metres, got ${$(id).value || "nothing"}`);
    return v;
  };
  return {
    length: number("car-length", "length"),
    width: number("car-width", "width"),
    turning_radius: number("car-radius", "turning radius"),
    reverse: $("car-reverse").checked,
    headings: Number($("car-headings").value),
  };
}

// The vehicle to draw with: the inputs, or the last good ones while an input is being typed.
let drawVehicle = { length: 0.5, width: 0.3, turning_radius: 1, reverse: false, headings: 72 };
function currentVehicle() {
  try {
    drawVehicle = vehicle();
  } catch {
    // keep the last good one
  }
  return drawVehicle;
}

function bin() {
  return model.field ? Number($("theta").value) : null;
}

function redraw() {
  view.draw(model, currentVehicle(), bin());
  document.body.dataset.draws = String(Number(document.body.dataset.draws || 0) + 1);
}

function setFigure(id, value, text) {
  const el = $(id);
  el.textContent = text;
  el.dataset.value = value == null ? "" : String(value);
}

const degrees = (rad) => `${((rad * 180) / Math.PI).toFixed(1)}°`;
const poseText = (p) => `(${p.x.toFixed(2)}, ${p.y.toFixed(2)}, ${degrees(p.theta)})`;

function showFigures() {
  const p = model.plan;
  const ids = ["fig-reached", "fig-length", "fig-cost", "fig-time", "fig-cusps", "fig-engine", "fig-expansions"];
  if (!p) {
    for (const id of ids) setFigure(id, null, "–");
    $("fig-reached").removeAttribute("data-reached");
  } else {
    setFigure("fig-reached", p.reached, p.reached ? "yes" : "no");
    $("fig-reached").dataset.reached = String(p.reached);
    setFigure("fig-length", p.reached ? p.length : null, p.reached ? `${p.length.toFixed(3)} m` : "–");
    setFigure("fig-cost", p.cost, p.cost == null ? "–" : p.cost.toFixed(3));
    setFigure("fig-time", p.time, `${(p.time * 1000).toFixed(1)} ms`);
    setFigure("fig-cusps", p.cusps, String(p.cusps));
    setFigure("fig-engine", p.engine, p.engine);
    setFigure("fig-expansions", p.expansions, String(p.expansions));
  }
  const slider = $("theta");
  slider.disabled = !model.field;
  if (model.fieldShape) slider.max = String(model.fieldShape[2] - 1);
  showTheta();
  const parts = [];
  if (model.start) parts.push(`start ${poseText(model.start)}`);
  if (model.goal) parts.push(`goal ${poseText(model.goal)}`);
  $("poses-readout").textContent = parts.length ? parts.join(", ") : "drag a start pose";
}

function showTheta() {
  if (!model.fieldShape) {
    $("theta-readout").textContent = "–";
    return;
  }
  const b = Number($("theta").value);
  $("theta-readout").textContent = `bin ${b}: ${degrees((2 * Math.PI * b) / model.fieldShape[2])}`;
}

// Anything that changes the problem drops the plan shown.
function problemChanged() {
  model.clearPlan();
  lastBody = null;
  showFigures();
  redraw();
}

function poseAt(point) {
  const [x, y] = model.toWorld(point.col, point.row);
  return [x, y];
}

function pressed(point) {
  if (planning) return;
  if (tool === "walls") {
    const cell = [Math.floor(point.row), Math.floor(point.col)];
    if (!inside(cell)) return;
    paintWall = model.isFree(cell);
    paintAt(cell);
    drag = { cell };
    return;
  }
  const [x, y] = poseAt(point);
  const previous = model[tool];
  drag = { anchor: [x, y], px: [point.px, point.py], theta: previous ? previous.theta : 0 };
  model[tool] = { x, y, theta: drag.theta };
  problemChanged();
}

function moved(point) {
  if (!drag) return;
  if (tool === "walls") {
    const cell = [Math.floor(point.row), Math.floor(point.col)];
    if (inside(cell) && (cell[0] !== drag.cell[0] || cell[1] !== drag.cell[1])) {
      drag.cell = cell;
      paintAt(cell);
    }
    return;
  }
  const dx = point.px - drag.px[0];
  const dy = point.py - drag.px[1];
  if (Math.hypot(dx, dy) < MIN_DRAG_PX) return;
  model[tool] = { x: drag.anchor[0], y: drag.anchor[1], theta: Math.atan2(-dy, dx) };
  showFigures();
  redraw();
}

function released(point) {
  if (!drag) return;
  moved(point);
  const was = tool;
  drag = null;
  if (was === "walls") return;
  say(`${was} ${poseText(model[was])}`);
  if (was === "start" && !model.goal) setTool("goal");
  document.body.dataset.poses = String(Number(document.body.dataset.poses || 0) + 1);
}

function inside([r, c]) {
  return r >= 0 && c >= 0 && r < model.height && c < model.width;
}

function paintAt(cell) {
  if (model.paint(cell, paintWall)) {
    view.gridChanged(model);
    problemChanged();
  }
}

function setTool(name) {
  tool = name;
  for (const t of ["start", "goal", "walls"]) $(`tool-${t}`).setAttribute("aria-pressed", String(t === name));
}

async function chooseMap(value) {
  if (value.startsWith("blank:")) {
    const [h, w] = value.slice(6).split("x").map(Number);
    model.blank(h, w);
    view.setGrid(model);
    problemChanged();
    say(`a blank ${h} × ${w} grid: paint walls, drag the start and the goal`);
    return;
  }
  const name = value.slice(4);
  document.body.dataset.loading = "true";
  try {
    const stored = await api.getMap(name);
    model.loadRows(stored.grid.rows, name);
    const res = stored.meta && Number(stored.meta.resolution);
    if (res > 0) {
      $("resolution").value = String(res);
      model.resolution = res;
    }
    view.setGrid(model);
    problemChanged();
    say(`library map ${name} (${stored.height} × ${stored.width}, ${model.resolution} m a cell)`);
  } catch (err) {
    say(`cannot load ${name}: ${err.message}`, "error");
  } finally {
    delete document.body.dataset.loading;
  }
}

async function listLibrary() {
  try {
    const maps = await api.listMaps();
    const select = $("map-select");
    for (const m of maps) {
      if (m.shape.length !== 2) continue; // a car drives on 2-D maps
      const option = document.createElement("option");
      option.value = `map:${m.name}`;
      option.textContent = `${m.name} (${m.height} × ${m.width})`;
      select.append(option);
    }
  } catch (err) {
    say(`the library is not available: ${err.message}`, "error");
  }
}

async function plan() {
  if (planning) return;
  if (!model.start || !model.goal) {
    say("drag a start pose and a goal pose first (press on the position, drag towards the heading)", "error");
    return;
  }
  let body;
  try {
    body = model.body(vehicle());
  } catch (err) {
    say(err.message, "error");
    return;
  }
  planning = true;
  document.body.dataset.planning = "true";
  $("btn-plan").disabled = true;
  say("planning…");
  try {
    const answer = await api.carPlan(body);
    model.setPlan(answer);
    lastBody = body;
    if (model.fieldShape) $("theta").value = String(answer.start.state[2]);
    const p = model.plan;
    const field = body.include_field ? "" : " (the field is not shown: over 3 million lattice states)";
    say(p.reached ? `reached: ${p.length.toFixed(3)} m, ${p.cusps} cusps${field}` : `not reached: ${p.reason}`, p.reached ? "info" : "error");
  } catch (err) {
    model.clearPlan();
    lastBody = body;
    say(err.message, "error");
  } finally {
    planning = false;
    delete document.body.dataset.planning;
    $("btn-plan").disabled = false;
    plans++;
    document.body.dataset.plans = String(plans);
    showFigures();
    redraw();
  }
}

$("tool-start").addEventListener("click", () => setTool("start"));
$("tool-goal").addEventListener("click", () => setTool("goal"));
$("tool-walls").addEventListener("click", () => setTool("walls"));
$("map-select").addEventListener("change", (e) => chooseMap(e.target.value));
$("resolution").addEventListener("change", (e) => {
  const v = Number(e.target.value);
  if (!(v > 0)) {
    say(`m/cell: a positive number, got ${e.target.value || "nothing"}`, "error");
    return;
  }
  model.resolution = v;
  model.start = null;
  model.goal = null;
  setTool("start");
  problemChanged();
  say(`${v} m a cell: drag the start and the goal again`);
});
for (const id of ["car-length", "car-width", "car-radius", "car-reverse", "car-headings"]) {
  $(id).addEventListener("change", problemChanged);
}
$("btn-plan").addEventListener("click", plan);
$("theta").addEventListener("input", () => {
  showTheta();
  redraw();
});
$("show-field").addEventListener("change", (e) => {
  view.showField = e.target.checked;
  redraw();
});

const copy = (v) => (v == null ? v : JSON.parse(JSON.stringify(v)));

// Read-only views for the tests: what the page shows, never a way to change it.
window.neurofieldCar = Object.freeze({
  state: () => ({
    height: model.height,
    width: model.width,
    resolution: model.resolution,
    mapName: model.mapName,
    rows: model.rows(),
    start: copy(model.start),
    goal: copy(model.goal),
    tool,
    plan: copy(model.plan),
    body: copy(lastBody),
    fieldShape: copy(model.fieldShape),
    planning,
    plans,
    drawn: copy(view.drawn),
  }),
  // page coordinates of a point in metres
  clientXY: (x, y) => view.clientXY(...model.toCells(x, y)),
  // the canvas pixel [r, g, b, a] under a point in metres
  pixel: (x, y) => {
    const [px, py] = view.pixel(model, x, y);
    return Array.from(view.ctx.getImageData(Math.floor(px), Math.floor(py), 1, 1).data);
  },
  // the field value the heat map shows at cell (r, c) of the bin on the slider (null: none)
  shownField: (r, c) => {
    const b = view.drawn.bin;
    if (b == null) return null;
    const d = model.fieldAt(r, c, b);
    return Number.isFinite(d) ? d : "inf";
  },
  heatPixel: (r, c) => {
    const cell = view.cell;
    return Array.from(view.ctx.getImageData(Math.floor((c + 0.5) * cell), Math.floor((r + 0.5) * cell), 1, 1).data);
  },
});

view.setGrid(model);
problemChanged();
listLibrary().finally(() => {
  document.body.dataset.ready = "true";
});
