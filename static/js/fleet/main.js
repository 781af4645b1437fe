// The fleet page: many agents on one map, planned together by POST /api/mapf and played back
// tick by tick, or run live on a server session (live.js: the agents walk on the session's
// ticker, a painted wall replans them). Wiring only: the instance (model.js), the canvas
// (view.js), the toolbar and the timeline; `window.neurofieldFleet` exposes a read-only
// state for the tests.

import { api } from "./api.js";
import { agentColour } from "./colours.js";
import { LiveFleet } from "./live.js";
import { FleetModel } from "./model.js";
import { parseScen } from "./scen.js";
import { FleetView } from "./view.js";
import { addLibraryMaps } from "../common/library.js";

const $ = (id) => document.getElementById(id);
const model = new FleetModel();
const view = new FleetView($("fleet-canvas"), { onCell: cellClicked });
let tool = "agents";
let paintWall = true; // a wall drag paints walls, one that starts on a wall erases
let tick = 0; // fractional while playing
let playing = false;
let lastFrame = null;
let solves = 0; // answers shown so far (solved or not)
let solving = false;
let lastBody = null; // the body of the answer shown
let live = null; // a LiveFleet while the fleet runs on a session
let liveStarting = false;

function say(text, kind = "info") {
  const m = $("message");
  m.textContent = text;
  m.dataset.kind = kind;
}

function redraw() {
  view.draw(model, tick);
  const t = Math.floor(tick);
  const makespan = model.plan && model.plan.solved ? model.plan.makespan : 0;
  $("tick-readout").textContent = `tick ${t} / ${makespan}`;
  document.body.dataset.tick = String(t);
}

function setFigure(id, value, text) {
  const el = $(id);
  el.textContent = text;
  el.dataset.value = value == null ? "" : String(value);
}

function showFigures() {
  const p = model.plan;
  const n = model.agents.length;
  $("agent-count").textContent = `${n} agent${n === 1 ? "" : "s"}`;
  if (!p) {
    for (const id of ["fig-solved", "fig-soc", "fig-makespan", "fig-lb", "fig-gap", "fig-time", "fig-solver", "fig-nodes"]) setFigure(id, null, "–");
    $("fig-solved").removeAttribute("data-solved");
    $("fig-reason").hidden = true;
  } else {
    setFigure("fig-solved", p.solved, p.solved ? (p.optimal ? "yes (optimal)" : "yes") : "no");
    $("fig-solved").dataset.solved = String(p.solved);
    setFigure("fig-soc", p.sum_of_costs, p.sum_of_costs == null ? "–" : String(p.sum_of_costs));
    setFigure("fig-makespan", p.makespan, p.makespan == null ? "–" : String(p.makespan));
    setFigure("fig-lb", p.lower_bound, String(p.lower_bound));
    setFigure("fig-gap", p.gap, p.gap == null ? "–" : `${(p.gap * 100).toFixed(2)} %`);
    setFigure("fig-time", p.time, `${(p.time * 1000).toFixed(1)} ms`);
    setFigure("fig-solver", p.solver, p.solver);
    setFigure("fig-nodes", p.nodes, p.nodes == null ? "–" : String(p.nodes));
    $("fig-reason").hidden = !p.reason;
    $("fig-reason").textContent = p.reason || "";
  }
  const ready = !!(p && p.solved);
  const slider = $("timeline");
  slider.disabled = !ready || !!live;
  slider.max = String(ready ? p.makespan : 0);
  $("btn-play").disabled = !ready || !!live;
  $("pending").textContent = model.pending
    ? `start at [${model.pending.join(", ")}]: now click its goal (Esc drops it)`
    : "Click a free cell for an agent's start, then one for its goal.";
}

// Anything that changes the instance drops the plan shown.
function instanceChanged() {
  pause();
  tick = 0;
  $("timeline").value = "0";
  lastBody = null;
  showFigures();
  redraw();
}

function cellClicked(cell, kind) {
  if (solving || liveStarting) return;
  if (live) {
    livePaint(cell, kind);
    return;
  }
  if (tool === "walls") {
    if (kind === "down") paintWall = model.isFree(cell);
    if (model.paint(cell, paintWall)) {
      view.gridChanged(model);
      instanceChanged();
    }
    return;
  }
  if (kind !== "down") return;
  const before = model.agents.length;
  const out = model.click(cell);
  say(out.say, out.ok ? "info" : "error");
  if (model.agents.length !== before) instanceChanged();
  else {
    showFigures();
    redraw();
  }
}

function setTool(name) {
  tool = name;
  $("tool-agents").setAttribute("aria-pressed", String(name === "agents"));
  $("tool-walls").setAttribute("aria-pressed", String(name === "walls"));
}

function setGridFromModel() {
  view.setGrid(model);
  instanceChanged();
}

async function chooseMap(value) {
  if (value.startsWith("blank:")) {
    const [h, w] = value.slice(6).split("x").map(Number);
    model.blank(h, w);
    setGridFromModel();
    say(`a blank ${h} × ${w} grid: paint walls, place agents`);
    return;
  }
  const name = value.slice(4);
  document.body.dataset.loading = "true";
  try {
    const stored = await api.getMap(name);
    model.loadRows(stored.grid.rows, name);
    setGridFromModel();
    say(`library map ${name} (${stored.height} × ${stored.width})`);
  } catch (err) {
    say(`cannot load ${name}: ${err.message}`, "error");
  } finally {
    delete document.body.dataset.loading;
  }
}

function listLibrary() {
  return addLibraryMaps($("map-select"), say);
}

function intInput(id, lo, hi) {
  const v = Number($(id).value);
  if (!Number.isInteger(v) || v < lo || v > hi) throw new Error(`${id}: a whole number from ${lo} to ${hi}, got ${$(id).value}`);
  return v;
}

async function solve() {
  if (solving) return;
  if (live) {
    say("stop the live run first", "error");
    return;
  }
  if (model.agents.length === 0) {
    say("place agents first (click a start, then its goal), or N random agents", "error");
    return;
  }
  const body = model.body($("solver").value, 5);
  pause();
  solving = true;
  document.body.dataset.solving = "true";
  $("btn-solve").disabled = true;
  say(`solving ${model.agents.length} agents…`);
  try {
    model.plan = await api.mapf(body);
    lastBody = body;
    tick = 0;
    $("timeline").value = "0";
    const p = model.plan;
    say(p.solved ? `solved: ${p.makespan} ticks, sum of costs ${p.sum_of_costs}` : `not solved: ${p.reason}`, p.solved ? "info" : "error");
  } catch (err) {
    model.plan = null;
    lastBody = null;
    say(err.message, "error");
  } finally {
    solving = false;
    delete document.body.dataset.solving;
    $("btn-solve").disabled = false;
    solves++;
    document.body.dataset.solves = String(solves);
    showFigures();
    redraw();
  }
}

function frame(now) {
  if (!playing) return;
  const makespan = model.plan.makespan;
  if (lastFrame != null) tick = Math.min(makespan, tick + ((now - lastFrame) / 1000) * Number($("speed").value));
  lastFrame = now;
  $("timeline").value = String(Math.floor(tick));
  redraw();
  if (tick >= makespan) {
    pause();
    return;
  }
  requestAnimationFrame(frame);
}

function play() {
  if (!model.plan || !model.plan.solved || live) return;
  if (tick >= model.plan.makespan) tick = 0;
  playing = true;
  lastFrame = null;
  $("btn-play").dataset.playing = "true";
  document.body.dataset.playing = "true";
  requestAnimationFrame(frame);
}

function pause() {
  playing = false;
  $("btn-play").dataset.playing = "false";
  document.body.dataset.playing = "false";
}

// -- live: the fleet on a session of its own ------------------------------------------------
// The session's fleet as the page's plan: its current plan, from where it was made.
function planOf(fleet) {
  const gap = fleet.sum_of_costs == null || fleet.lower_bound === 0 ? null : fleet.sum_of_costs / fleet.lower_bound - 1;
  return {
    solved: fleet.solved,
    paths: fleet.paths,
    makespan: fleet.makespan,
    sum_of_costs: fleet.sum_of_costs,
    lower_bound: fleet.lower_bound,
    gap,
    time: fleet.plan_time,
    solver: fleet.solver,
    optimal: false,
    nodes: null,
    reason: fleet.reason,
  };
}

function showLive() {
  const fleet = live && live.fleet;
  const status = $("live-status");
  const button = $("btn-live");
  button.dataset.live = String(!!live);
  button.textContent = live ? "Stop live" : "Run live";
  if (!fleet) {
    status.textContent = liveStarting ? "starting…" : "";
    document.body.dataset.live = liveStarting ? "starting" : "off";
    return;
  }
  status.textContent = `live: ${fleet.state}, step ${fleet.step}, ${fleet.steps} ticks walked, ${fleet.replans} replan${fleet.replans === 1 ? "" : "s"}`;
  document.body.dataset.live = fleet.state;
  document.body.dataset.liveReplans = String(fleet.replans);
  document.body.dataset.liveSteps = String(fleet.steps);
}

function liveFleet(fleet, reason) {
  if (!fleet) {
    say(`the session dropped the fleet (${reason})`, "error");
    stopLive();
    return;
  }
  model.plan = planOf(fleet);
  tick = fleet.step;
  if (reason === "replan") say(fleet.solved ? `replanned from where the agents stand (${fleet.replans})` : `blocked: ${fleet.reason}`, fleet.solved ? "info" : "error");
  showFigures();
  showLive();
  redraw();
}

function liveStep(fleet) {
  tick = fleet.step;
  showLive();
  redraw();
}

async function startLive() {
  if (model.agents.length === 0) {
    say("place agents first (click a start, then its goal), or N random agents", "error");
    return;
  }
  pause();
  liveStarting = true;
  showLive();
  const runner = new LiveFleet({ onFleet: liveFleet, onStep: liveStep });
  const agents = model.agents.map((a) => ({ start: a.start, goal: a.goal }));
  try {
    const fleet = await runner.start(model.rows(), agents, $("solver").value, Number($("speed").value));
    live = runner;
    liveFleet(live.fleet || fleet, "set");
    say(`live on session ${runner.id.slice(0, 8)}: paint walls to make the fleet replan`);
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
  model.plan = null;
  tick = 0;
  showFigures();
  showLive();
  redraw();
  if (runner) await runner.stop();
}

// A click or drag on the live map paints a wall (or erases one) on the session.
async function livePaint(cell, kind) {
  if (kind === "down") paintWall = model.isFree(cell);
  if (model.isFree(cell) !== paintWall || !model.inside(cell)) return;
  model.setFree(cell, !paintWall);
  view.gridChanged(model);
  redraw();
  const runner = live;
  try {
    await runner.paint(cell, paintWall);
  } catch (err) {
    model.setFree(cell, paintWall); // the server refused: the cell is as it was
    view.gridChanged(model);
    redraw();
    say(err.message, "error");
  }
}

function guarded(action) {
  try {
    action();
  } catch (err) {
    say(err.message, "error");
  }
}

$("tool-agents").addEventListener("click", () => setTool("agents"));
$("tool-walls").addEventListener("click", () => setTool("walls"));
$("map-select").addEventListener("change", (e) => chooseMap(e.target.value));
$("btn-random-walls").addEventListener("click", () =>
  guarded(() => {
    model.randomWalls(0.2, intInput("seed", 0, 4294967295));
    view.gridChanged(model);
    instanceChanged();
  }),
);
$("btn-random-agents").addEventListener("click", () =>
  guarded(() => {
    model.randomAgents(intInput("n-agents", 1, 4096), intInput("seed", 0, 4294967295));
    instanceChanged();
    say(`${model.agents.length} random agents`);
  }),
);
$("scen-file").addEventListener("change", async (e) => {
  const file = e.target.files[0];
  e.target.value = ""; // the same file again is a new choice
  if (!file) return;
  const text = await file.text();
  guarded(() => {
    const n = intInput("n-agents", 1, 4096);
    model.scenarioAgents(parseScen(text, file.name), n);
    instanceChanged();
    say(`the first ${n} agents of ${file.name}`);
  });
  document.body.dataset.scenLoads = String(Number(document.body.dataset.scenLoads || 0) + 1);
});
$("btn-clear").addEventListener("click", () => {
  model.clearAgents();
  instanceChanged();
});
$("btn-solve").addEventListener("click", solve);
$("btn-live").addEventListener("click", () => (live ? stopLive() : liveStarting ? null : startLive()));
$("btn-play").addEventListener("click", () => (playing ? pause() : play()));
$("timeline").addEventListener("input", (e) => {
  pause();
  tick = Number(e.target.value);
  redraw();
});
$("show-paths").addEventListener("change", (e) => {
  view.showPaths = e.target.checked;
  redraw();
});
window.addEventListener("keydown", (e) => {
  const typing = e.target instanceof HTMLInputElement && e.target.type !== "range" && e.target.type !== "checkbox";
  if (typing) return;
  if (e.key === "Escape" && model.pending) {
    model.pending = null;
    showFigures();
    redraw();
  } else if (e.key === " " && !(e.target instanceof HTMLButtonElement)) {
    e.preventDefault();
    if (playing) pause();
    else play();
  }
});

// Read-only views for the tests: what the page shows, never a way to change it.
window.neurofieldFleet = Object.freeze({
  state: () => ({
    height: model.height,
    width: model.width,
    mapName: model.mapName,
    rows: model.rows(),
    agents: model.agents.map((a) => ({ start: [...a.start], goal: [...a.goal] })),
    pending: model.pending && [...model.pending],
    plan: model.plan && JSON.parse(JSON.stringify(model.plan)),
    body: lastBody && JSON.parse(JSON.stringify(lastBody)),
    tick,
    playing,
    solving,
    solves,
    drawn: view.drawn.map((p) => [...p]),
    colours: model.agents.map((_, i) => agentColour(i)),
    live: live && live.fleet && { id: live.id, ...JSON.parse(JSON.stringify(live.fleet)) },
  }),
  clientXY: (r, c) => view.clientXY(r, c),
  pixel: (r, c) => {
    const [x, y] = view.pixelXY(r, c);
    return Array.from(view.ctx.getImageData(x, y, 1, 1).data);
  },
});

setGridFromModel();
listLibrary().finally(() => {
  document.body.dataset.ready = "true";
});
