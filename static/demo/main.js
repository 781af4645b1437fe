// The demo page: paint walls, place the start and the goal, watch the STA waves and the
// LTA of the field computed in this browser, and walk the robot up the LTA.  No server:
// every module of this folder is plain JavaScript.

import { DEFAULT_INHIBITION, Field, hops, inhibitionBound } from "neurofield-demo/field.js";
import { blankMap, randomMap, wallMap } from "neurofield-demo/maps.js";
import { climb } from "neurofield-demo/robot.js";
import { View } from "neurofield-demo/view.js";

const $ = (id) => document.getElementById(id);
const view = new View($("map"));

const state = {
  rows: 0,
  cols: 0,
  free: new Uint8Array(0),
  start: [0, 0],
  goal: [0, 0],
  field: null,
  path: [],
  walked: 0, // cells of the path the robot has walked so far (drawn up to there)
  status: "",
  playing: false,
  drag: null, // { what: "start" | "goal" | "wall" | "erase", last: [r, c] }
};

function options() {
  return {
    inhibition: Number($("inhibition").value),
    cornerCutting: !$("no-corners").checked,
  };
}

// A new field on the current map, at rest (tick 0): every edit restarts the field.
function restart() {
  state.field = new Field(state.free, state.rows, state.cols, state.goal, options());
  state.path = [];
  state.walked = 0;
  state.status = "";
  render();
}

function load({ rows, start, goal }) {
  state.rows = rows.length;
  state.cols = rows[0].length;
  state.free = new Uint8Array(state.rows * state.cols);
  rows.forEach((line, r) => {
    for (let c = 0; c < state.cols; c++) state.free[r * state.cols + c] = line[c] === "#" ? 0 : 1;
  });
  state.start = [start[0], start[1]];
  state.goal = [goal[0], goal[1]];
  state.free[start[0] * state.cols + start[1]] = 1;
  state.free[goal[0] * state.cols + goal[1]] = 1;
  const box = $("map-box").getBoundingClientRect();
  view.fit(state.rows, state.cols, box.width - 4, box.height - 4);
  setPlaying(false);
  restart();
}

function render() {
  const { field } = state;
  view.draw({ ...state, path: state.path.slice(0, state.walked + 1), show: $("show").value });
  const at = state.start[0] * state.cols + state.start[1];
  let active = 0;
  for (let i = 0; i < field.sta.length; i++) active += field.sta[i] > 0 ? 1 : 0;
  $("stat-tick").textContent = String(field.tick);
  $("stat-active").textContent = String(active);
  const fired = field.firstActive[at];
  $("stat-fired").textContent = fired > 0 ? `yes, tick ${fired}` : "not yet";
  $("stat-lta").textContent = String(field.lta[at]);
  $("stat-path").textContent = state.path.length
    ? `${state.path.length - 1} steps, ${state.status}`
    : "none yet";
  document.body.dataset.walking = String(state.walked < state.path.length - 1);
  const bound = inhibitionBound(field.disturbance);
  $("inhibition-out").textContent = String(field.inhibition);
  $("bound").textContent = field.periodTwo
    ? `A ≥ ${bound}: every neuron keeps period 2, so LTA = tick − hops to the goal.`
    : `A < ${bound}, below the period-2 bound: neurons can stay on and the LTA can be wrong.`;
  $("bound").dataset.warn = String(!field.periodTwo);
  document.body.dataset.tick = String(field.tick);
}

function stepOnce() {
  state.field.step();
  const startFired = state.field.isActive(state.start);
  if (state.playing && $("stop-at-start").checked && startFired) setPlaying(false);
  render();
}

function setPlaying(on) {
  state.playing = on;
  $("btn-play").textContent = on ? "Pause" : "Play";
  if (on) requestAnimationFrame(loop);
}

let last = 0;
let owed = 0;
function loop(now) {
  if (!state.playing) return;
  const perSecond = Number($("speed").value);
  owed += last ? ((now - last) / 1000) * perSecond : 1;
  last = now;
  while (owed >= 1 && state.playing) {
    owed -= 1;
    stepOnce();
  }
  if (state.playing) requestAnimationFrame(loop);
  else last = owed = 0;
}

// The robot: run the field until the start fires (the paper's stop rule), then climb.
function walk() {
  setPlaying(false);
  const { field } = state;
  const reached = hops(state.free, state.rows, state.cols, state.goal, field.cornerCutting);
  if (reached[state.start[0] * state.cols + state.start[1]] < 0) {
    state.path = [state.start];
    state.status = "the wave cannot reach the start: walls cut it off from the goal";
    render();
    return;
  }
  if (field.firstActive[state.start[0] * state.cols + state.start[1]] < 0) {
    field.runUntilActive(state.start);
  }
  const run = climb(
    field.lta,
    state.free,
    state.rows,
    state.cols,
    state.start,
    state.goal,
    field.cornerCutting,
  );
  state.path = run.path;
  state.status = {
    reached: "reached the goal",
    spurious: "stopped at a spurious maximum of the LTA",
    stuck: "stopped: waiting beats every move",
    steps: "step limit reached",
  }[run.status];
  state.walked = 0;
  render();
  walkClock = 0;
  if (!robotMoving) {
    robotMoving = true;
    requestAnimationFrame(advanceRobot);
  }
}

// The robot walks its path at 20 cells a second (a new walk or an edit replaces the path).
let walkClock = 0;
let robotMoving = false;
function advanceRobot(now) {
  if (state.walked >= state.path.length - 1) {
    robotMoving = false;
    walkClock = 0;
    return;
  }
  if (!walkClock) walkClock = now;
  const due = Math.floor((now - walkClock) / 50);
  if (due > 0) {
    state.walked = Math.min(state.path.length - 1, state.walked + due);
    walkClock += due * 50;
    render();
  }
  requestAnimationFrame(advanceRobot);
}

// -- painting and dragging ----------------------------------------------------------------
const same = (a, b) => a[0] === b[0] && a[1] === b[1];

function paint(cell, what) {
  if (same(cell, state.start) || same(cell, state.goal)) return false;
  const i = cell[0] * state.cols + cell[1];
  const value = what === "wall" ? 0 : 1;
  if (state.free[i] === value) return false;
  state.free[i] = value;
  return true;
}

function apply(cell) {
  const { drag } = state;
  if (drag.what === "start" || drag.what === "goal") {
    const other = drag.what === "start" ? state.goal : state.start;
    if (!state.free[cell[0] * state.cols + cell[1]] || same(cell, other)) return false;
    if (same(cell, state[drag.what])) return false;
    state[drag.what] = cell;
    return true;
  }
  // every cell on the line from the last one, so a fast stroke leaves no gaps
  let changed = false;
  const [r0, c0] = drag.last;
  const n = Math.max(Math.abs(cell[0] - r0), Math.abs(cell[1] - c0), 1);
  for (let k = 1; k <= n; k++) {
    const r = Math.round(r0 + ((cell[0] - r0) * k) / n);
    const c = Math.round(c0 + ((cell[1] - c0) * k) / n);
    changed = paint([r, c], drag.what) || changed;
  }
  return changed;
}

$("map").addEventListener("pointerdown", (event) => {
  const cell = view.cellAt(event.clientX, event.clientY, state.rows, state.cols);
  if (!cell) return;
  $("map").setPointerCapture(event.pointerId);
  let what = state.free[cell[0] * state.cols + cell[1]] ? "wall" : "erase";
  if (same(cell, state.start)) what = "start";
  else if (same(cell, state.goal)) what = "goal";
  state.drag = { what, last: cell };
  if (paint(cell, what)) restart();
});

$("map").addEventListener("pointermove", (event) => {
  if (!state.drag) return;
  const cell = view.cellAt(event.clientX, event.clientY, state.rows, state.cols);
  if (!cell || same(cell, state.drag.last)) return;
  const changed = apply(cell);
  state.drag.last = cell;
  if (changed) restart();
});

for (const name of ["pointerup", "pointercancel"]) {
  $("map").addEventListener(name, () => {
    state.drag = null;
  });
}

// -- controls ------------------------------------------------------------------------------
$("btn-play").addEventListener("click", () => setPlaying(!state.playing));
$("btn-step").addEventListener("click", () => {
  setPlaying(false);
  stepOnce();
});
$("btn-reset").addEventListener("click", () => {
  setPlaying(false);
  restart();
});
$("btn-walk").addEventListener("click", walk);
$("btn-clear-path").addEventListener("click", () => {
  state.path = [];
  state.walked = 0;
  state.status = "";
  render();
});
$("btn-clear-walls").addEventListener("click", () =>
  load(blankMap(state.rows, state.cols, state.start, state.goal)),
);
$("btn-wall-map").addEventListener("click", () => load(wallMap(state.rows, state.cols)));
$("btn-random").addEventListener("click", () =>
  load(
    randomMap(
      state.rows,
      state.cols,
      Number($("density").value),
      Number($("seed").value),
      state.start,
      state.goal,
    ),
  ),
);
$("size").addEventListener("change", () => {
  const [rows, cols] = $("size").value.split("x").map(Number);
  load(wallMap(rows, cols));
});
$("inhibition").addEventListener("input", () => {
  setPlaying(false);
  restart();
});
$("no-corners").addEventListener("change", () => {
  setPlaying(false);
  restart();
});
$("show").addEventListener("change", render);
$("speed").addEventListener("input", () => {
  $("speed-out").textContent = `${$("speed").value} ticks/s`;
});

const KEYS = { " ": "btn-play", s: "btn-step", r: "btn-reset", w: "btn-walk" };
document.addEventListener("keydown", (event) => {
  if (event.target.closest("input, select, textarea") || event.ctrlKey || event.metaKey) return;
  const id = KEYS[event.key];
  if (!id) return;
  event.preventDefault();
  $(id).click();
});

// -- for tests and the console: read the field, load a map --------------------------------
window.neurofieldDemo = {
  load,
  state: () => ({
    rows: state.rows,
    cols: state.cols,
    map: Array.from({ length: state.rows }, (_, r) =>
      Array.from(state.free.subarray(r * state.cols, (r + 1) * state.cols), (v) =>
        v ? "." : "#",
      ).join(""),
    ),
    start: state.start,
    goal: state.goal,
    tick: state.field.tick,
    inhibition: state.field.inhibition,
    cornerCutting: state.field.cornerCutting,
    playing: state.playing,
    path: state.path,
    walking: state.walked < state.path.length - 1,
    status: state.status,
  }),
  frame: () => ({
    tick: state.field.tick,
    sta: Array.from(state.field.sta),
    lta: Array.from(state.field.lta),
  }),
  cellXY: (r, c) => view.clientXY(r, c, state.rows, state.cols),
};

$("inhibition").value = String(DEFAULT_INHIBITION);
$("speed-out").textContent = `${$("speed").value} ticks/s`;
const [rows, cols] = $("size").value.split("x").map(Number);
load(wallMap(rows, cols));
document.body.dataset.ready = "true";
