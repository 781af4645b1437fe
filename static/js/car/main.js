// The car page: a car-like robot on a 2-D map, planned by POST /api/car/plan on the heading
// lattice, or run live on a server session of its own (common/live.js: PUT
// /api/sessions/{id}/car, the car driving a pose a tick, a painted wall replanning it), and
// its configuration space opened in 3-D (POST /api/car/scene). Wiring only: the problem
// (model.js), the canvas (view.js), the toolbar, the θ slider; `window.neurofieldCar`
// exposes a read-only state for the tests.

import { api, request } from "../api.js";
import { LiveSession } from "../common/live.js";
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
let live = null; // a LiveSession while the car drives on a session of its own
let liveStarting = false;
let scenes = 0; // C-space scenes the server opened for this page
let lastScene = null; // the answer of the last POST /api/car/scene
const MIN_DRAG_PX = 4; // a shorter drag keeps the pose's heading

function say(text, kind = "info") {
  const m = $("message");
  m.textContent = text;
  m.dataset.kind = kind;
}

const number = (id, name, { positive = true } = {}) => {
  const text = $(id).value.trim();
  const v = Number(text);
  if (text === "" || !Number.isFinite(v) || (positive && v <= 0)) {
    const what = positive ? "a positive number" : "a number";
    throw new Error(`${name}: ${what}, got ${text || "nothing"}`);
  }
  return v;
};

// The polygon of the footprint input ("x,y x,y ..." [m], commas or spaces between numbers,
// spaces or semicolons between vertices), or null when it is empty (the rectangle). Its
// shape (at least 3 vertices, edges that do not cross) is the server's to judge.
export function parseFootprint(text) {
  const trimmed = text.trim();
  if (!trimmed) return null;
  const numbers = trimmed.split(/[\s,;]+/).filter(Boolean);
  const values = numbers.map(Number);
  const bad = numbers.findIndex((t, i) => !Number.isFinite(values[i]));
  if (bad >= 0) throw new Error(`vehicle.footprint: ${JSON.stringify(numbers[bad])} is not a number of metres`);
  if (values.length % 2) throw new Error(`vehicle.footprint: ${values.length} numbers are not x,y pairs`);
  const out = [];
  for (let i = 0; i < values.length; i += 2) out.push([values[i], values[i + 1]]);
  return out;
}

function vehicle() {
  const polygon = parseFootprint($("car-footprint").value);
  const shape = polygon
    ? { footprint: polygon }
    : { length: number("car-length", "vehicle.length"), width: number("car-width", "vehicle.width") };
  return {
    ...shape,
    turning_radius: number("car-radius", "vehicle.turning_radius"),
    reverse: $("car-reverse").checked,
    headings: Number($("car-headings").value),
  };
}

// The goal's tolerances as the API names them, those not 0 (the API's default; their range
// is the server's to judge).
function tolerances() {
  const out = {
    position_tolerance: number("goal-position-tol", "position_tolerance", { positive: false }),
    heading_tolerance: number("goal-heading-tol", "heading_tolerance", { positive: false }),
  };
  return Object.fromEntries(Object.entries(out).filter(([, v]) => v !== 0));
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
  view.draw(model, live ? live.current?.vehicle || currentVehicle() : currentVehicle(), bin(), live && live.current);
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
  showCspace();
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
  if (live) return; // the live car keeps what it was put with (paint walls to replan it)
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
  if (planning || liveStarting) return;
  if (tool === "walls") {
    const cell = [Math.floor(point.row), Math.floor(point.col)];
    if (!inside(cell)) return;
    paintWall = model.isFree(cell);
    paintAt(cell);
    drag = { cell };
    return;
  }
  if (live) {
    say("stop the live run first: the live car keeps its start and goal (paint walls to replan it)", "error");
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
  if (live) {
    livePaint(cell);
    return;
  }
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
  if (live) await stopLive(); // a new map ends the live run
  if (value.startsWith("session:")) {
    await loadSession(value.slice(8));
    return;
  }
  attached = null;
  model.origin = [0, 0];
  $("resolution").disabled = false;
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
  if (live) {
    say("stop the live run first", "error");
    return;
  }
  let body;
  try {
    body = model.body(vehicle(), tolerances());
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
    $("btn-plan").disabled = !!live;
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
  if (live) stopLive();
  model.resolution = v;
  model.start = null;
  model.goal = null;
  setTool("start");
  problemChanged();
  say(`${v} m a cell: drag the start and the goal again`);
});
for (const id of ["car-length", "car-width", "car-radius", "car-reverse", "car-headings", "car-footprint", "goal-position-tol", "goal-heading-tol"]) {
  $(id).addEventListener("change", problemChanged);
}
// -- live: the car on a session of its own ---------------------------------------------------
// The session's car's plan as the page's plan (null while it is blocked).
function planOf(car) {
  return car && car.path ? { ...car.path, time: car.plan_time } : null;
}

function showLive() {
  const car = live && live.current;
  const button = $("btn-live");
  button.dataset.live = String(!!live);
  button.textContent = live ? "Stop live" : "Run live";
  $("btn-plan").disabled = planning || !!live;
  const link = $("live-link");
  link.hidden = !live;
  if (live) link.href = `/?session=${encodeURIComponent(live.id)}`;
  const status = $("live-status");
  if (!car) {
    status.textContent = liveStarting ? "starting…" : "";
    document.body.dataset.live = liveStarting ? "starting" : "off";
    return;
  }
  const why = car.state === "blocked" && car.reason ? ` (${car.reason})` : "";
  status.textContent = `live: ${car.state}${why}, pose ${car.index}, ${car.steps} ticks driven, ${car.replans} replan${car.replans === 1 ? "" : "s"}`;
  document.body.dataset.live = car.state;
  document.body.dataset.liveReplans = String(car.replans);
  document.body.dataset.liveSteps = String(car.steps);
  document.body.dataset.liveIndex = String(car.index);
}

function liveCar(car, reason) {
  if (!car) {
    say(`the session dropped the car (${reason})`, "error");
    stopLive();
    return;
  }
  model.clearPlan();
  model.plan = planOf(car);
  if (reason === "replan") {
    say(car.path ? `replanned from where the car stood (${car.replans})` : `blocked: ${car.reason}`, car.path ? "info" : "error");
  }
  showFigures();
  showLive();
  redraw();
}

function liveStep() {
  showLive();
  redraw();
}

async function startLive() {
  if (!model.start || !model.goal) {
    say("drag a start pose and a goal pose first (press on the position, drag towards the heading)", "error");
    return;
  }
  let body;
  try {
    body = model.carBody(vehicle(), tolerances());
  } catch (err) {
    say(err.message, "error");
    return;
  }
  liveStarting = true;
  showLive();
  const runner = new LiveSession("car", { onWhole: liveCar, onStep: liveStep });
  const fps = Number($("live-fps").value);
  try {
    if (attached) {
      const id = attached.id;
      const rows = model.rows();
      if (rows.join("\n") !== attached.rows.join("\n")) {
        // walls painted here first: the page's map becomes the session's
        await request("PATCH", `/api/sessions/${encodeURIComponent(id)}`, { json: { grid: { rows } } });
        attached.rows = rows;
      }
      const put = (sid) => request("PUT", `/api/sessions/${encodeURIComponent(sid)}/car`, {
        json: attached.frame ? body : { ...body, resolution: model.resolution },
      });
      await runner.attach(id, put, fps);
    } else {
      const put = (sid) => request("PUT", `/api/sessions/${encodeURIComponent(sid)}/car`, { json: body });
      await runner.start(model.sessionBody(), put, fps);
    }
    live = runner;
    liveCar(runner.current, "set");
    say(`live on session ${runner.id.slice(0, 8)}${runner.owned ? "" : " (the main page's)"}: paint walls to make the car replan`);
  } catch (err) {
    await runner.stop(); // the session goes with the failed start
    say(err.message, "error");
  } finally {
    liveStarting = false;
    showLive();
  }
}

async function stopLive() {
  const runner = live;
  live = null;
  model.clearPlan();
  showFigures();
  showLive();
  redraw();
  if (runner) await runner.stop();
}

// A click or drag on the live map paints a wall (or erases one) on the session; the server
// refuses a wall under the car (422, shown in its words) and the cell stays as it was.
async function livePaint(cell) {
  if (model.isFree(cell) !== paintWall) return;
  model.paint(cell, paintWall);
  view.gridChanged(model);
  redraw();
  const runner = live;
  try {
    await runner.paint(cell, paintWall);
    if (attached && attached.id === runner.id) attached.rows = model.rows();
  } catch (err) {
    model.paint(cell, !paintWall);
    view.gridChanged(model);
    redraw();
    say(err.message, "error");
  }
}

// -- the configuration space in 3-D -----------------------------------------------------------
// The server opens a viser scene of the last plan's lattice (its own port on 127.0.0.1) and
// answers its address; the page links it.
async function openCspace() {
  if (!lastBody || !model.plan || !model.plan.reached) return;
  const button = $("btn-cspace");
  button.disabled = true;
  document.body.dataset.cspace = "opening";
  say("opening the configuration space in 3-D…");
  try {
    const body = { ...lastBody };
    delete body.include_field;
    const out = await request("POST", "/api/car/scene", { json: body });
    scenes++;
    lastScene = out;
    const link = $("cspace-link");
    link.href = out.url;
    link.textContent = `the C-space scene (${out.url})`;
    link.hidden = false;
    document.body.dataset.cspace = out.url;
    say(`the configuration space is at ${out.url} (${out.voxels} voxels, ${out.poses} poses to drive)`);
  } catch (err) {
    document.body.dataset.cspace = "error";
    say(err.message, "error");
  } finally {
    showCspace();
  }
}

function showCspace() {
  $("btn-cspace").disabled = !lastBody || !model.plan || !model.plan.reached || !!live;
}

$("btn-plan").addEventListener("click", plan);
$("btn-live").addEventListener("click", () => (live ? stopLive() : liveStarting ? null : startLive()));
$("btn-cspace").addEventListener("click", openCspace);
$("goal-heading-tol").addEventListener("input", (e) => {
  const v = Number(e.target.value);
  $("goal-heading-deg").textContent = Number.isFinite(v) ? degrees(v) : "–";
});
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
    live: live && live.current && { id: live.id, owned: live.owned, ...copy(live.current) },
    attached: attached && attached.id,
    scenes,
    scene: copy(lastScene),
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

// -- a session of the main page (/car?session=ID) ----------------------------------------------
// Its grid and world frame become the page's map; Run live drives the car on that session
// (its grid first made the page's, when painted here) and Stop live takes the car off it.
let attached = null; // {id, frame: the session has a world frame} while the map is a session's

async function loadSession(id) {
  document.body.dataset.loading = "true";
  try {
    const s = await request("GET", `/api/sessions/${encodeURIComponent(id)}?grid=rows`);
    if (s.shape.length !== 2 || s.periodic.some(Boolean)) {
      throw new Error(`session ${id.slice(0, 8)} is not a 2-D map without wrap-around: a car cannot drive it`);
    }
    model.loadRows(s.grid.rows, null);
    if (s.resolution) {
      model.resolution = s.resolution;
      model.origin = [...s.origin];
      $("resolution").value = String(s.resolution);
    } else {
      model.origin = [0, 0];
    }
    $("resolution").disabled = !!s.resolution; // a world frame is the session's own
    attached = { id, frame: !!s.resolution, rows: s.grid.rows };
    view.setGrid(model);
    problemChanged();
    say(`session ${id.slice(0, 8)} (${s.height} × ${s.width}, ${model.resolution} m a cell): drag the start and the goal, Run live drives the car on it`);
  } catch (err) {
    attached = null;
    say(`cannot open session ${id.slice(0, 8)}: ${err.message}`, "error");
  } finally {
    delete document.body.dataset.loading;
    showLive();
  }
}

// The map picker's entry for the session, chosen.
function addSessionOption(id) {
  const option = document.createElement("option");
  option.value = `session:${id}`;
  option.textContent = `session ${id.slice(0, 8)}`;
  $("map-select").prepend(option);
  $("map-select").value = option.value;
}

async function boot() {
  view.setGrid(model);
  problemChanged();
  const id = new URL(location.href).searchParams.get("session");
  if (id) {
    addSessionOption(id);
    await loadSession(id);
  }
  await listLibrary();
}

boot().finally(() => {
  document.body.dataset.ready = "true";
});
