// Boot: read the config, open the session named in the URL (or create one), wire the
// renderer, painter, controls, library and shortcuts together.

import { api, ApiError } from "./api.js";
import { loadConfig } from "./config.js";
import { Controls } from "./controls.js";
import { CostsCard } from "./costs.js";
import { Grid } from "./grid.js";
import { installGlossary } from "./glossary.js";
import { installShortcuts } from "./keys.js";
import { Library } from "./library.js";
import { notify } from "./messages.js";
import { Painter } from "./paint.js";
import { Renderer } from "./render.js";
import { SessionModel } from "./session.js";
import { rememberedSession, rememberSession, SessionList } from "./sessions.js";
import { Stats } from "./stats.js";

const $ = (id) => document.getElementById(id);
// Written only when they change: a paint's events come many times a second, and each
// write (even of the same value) makes the browser restyle, lay out and repaint.
const setData = (el, key, value) => {
  if (el.dataset[key] !== value) el.dataset[key] = value;
};
const setText = (el, text) => {
  if (el.textContent !== text) el.textContent = text;
};

const model = new SessionModel();
model.onError = (text, kind = "error") => notify(text, kind);
const canvas = $("map");
const renderer = new Renderer(canvas);
const painter = new Painter(canvas, renderer, model, { hover: $("hover"), onError: notify });

const view = { mode: $("view-mode").value };

// "auto": waves over the growing LTA while the wave spreads, then the bare LTA landscape
// (the paper's fig 2) once it has reached the start.
const effectiveMode = () =>
  view.mode === "auto" ? (model.reachedTick == null ? "both" : "lta") : view.mode;

function syncRenderer() {
  if (!model.grid) return;
  const cells = model.takeCells(); // painted cells only: the renderer recomposes their box
  renderer.setModel({
    grid: model.grid,
    cost: model.cost,
    unknown: model.unknown,
    sta: model.sta,
    lta: model.lta,
    ltaMin: model.ltaMin,
    ltaMax: model.ltaMax,
    start: model.start,
    goal: model.goal,
    goals: model.goals,
    path: model.plan?.path || null,
    stops: model.plan?.early_stops || [],
    mode: effectiveMode(),
  }, { cells });
}
let shownMovers = null; // what the map shows of the movers and of the server's robot
let shownRobot = null;
model.addEventListener("change", (e) => {
  // (every edit event of a paint repeats the movers and the robot: the map is drawn again
  // only when they changed)
  if (e.detail === "movers") {
    const movers = JSON.stringify(model.movers || []);
    renderer.movers = model.movers;
    if (movers !== shownMovers) renderer.request();
    shownMovers = movers;
    setData(document.body, "movers", movers);
  }
  if (e.detail === "robot") {
    const robot = model.robot;
    // a 3-D session's robot shows on its own slice only
    const shown = robot && model.volume ? model.onSlice(robot.cell) : robot?.cell;
    renderer.serverRobot = robot && shown ? { ...robot, cell: shown } : null;
    const drawn = JSON.stringify(renderer.serverRobot && [shown, robot.state]);
    if (drawn !== shownRobot) renderer.request();
    shownRobot = drawn;
    setData(document.body, "robot", robot ? `${robot.cell.join(",")}:${robot.state}` : "");
    const walking = robot && (robot.state === "walking" || robot.state === "blocked");
    setText($("btn-robot"), walking ? "Robot stop" : "Robot walk");
  }
  if (e.detail === "car") showCar();
  if (e.detail === "plan" && !model.plan) renderer.startWalk(null);
  if (["grid", "cost", "markers", "sta", "lta", "plan"].includes(e.detail)) syncRenderer();
  else if (e.detail === "status" && renderer.model && renderer.model.mode !== effectiveMode()) {
    syncRenderer();
  }
  if (e.detail === "grid") {
    setData(document.body, "size", `${model.grid.height}x${model.grid.width}`);
    $("legend-unknown").hidden = !model.unknown; // a map with cells it did not know
  }
  if (e.detail === "volume") {
    showSlice();
    if (model.robot) model.emit("robot"); // the robot on the new slice (or off it)
  }
  if (e.detail === "stream-open" || e.detail === "stream-closed") {
    const open = e.detail === "stream-open";
    if (!open && document.body.dataset.stream === "open") {
      notify("lost the connection to the server; reconnecting…", "info", { timeout: 4000 });
    }
    document.body.dataset.stream = open ? "open" : "closed";
    document.querySelector(".brand").title = open
      ? "connected to the server (live waves)"
      : "not connected to the server: reconnecting";
  }
});
// The session's car (put from the car page's Run live, or PUT /api/sessions/{id}/car):
// drawn over the map from its events, its state in the stage bar.
function showCar() {
  const car = model.car;
  renderer.car = car && !model.volume ? car : null;
  renderer.request();
  const box = $("car-status");
  box.hidden = !car;
  setText(box, car ? carText(car) : "");
  setData(document.body, "car", car ? `${car.state}:${car.index}` : "");
}

function carText(car) {
  const [x, y, th] = car.pose;
  const why = car.state === "blocked" && car.reason ? ` (${car.reason})` : "";
  return `car ${car.state}${why} at (${x.toFixed(2)}, ${y.toFixed(2)} m, ${((th * 180) / Math.PI).toFixed(0)}°), ` +
    `pose ${car.index}${car.path ? ` of ${car.path.poses.length - 1}` : ""}, ${car.replans} replan${car.replans === 1 ? "" : "s"}`;
}

// The session went away (deleted elsewhere, evicted after being idle, the server
// stopping): say so and go on with a fresh one, so the page never sits on a dead session.
model.addEventListener("change", async (e) => {
  if (e.detail !== "closed") return;
  const reason = model.closedReason;
  try {
    await newSession();
    notify(`started a new session: the one this page showed was ${reason}`, "info", {
      timeout: 8000,
    });
  } catch (err) {
    notify(`the session was ${reason} and no new one could start: ${err.message}`);
  }
});
// A 3-D session: the slice slider (z) under the map; hidden for 2-D sessions.
function showSlice() {
  const v = model.volume;
  const box = $("slice-box");
  box.hidden = !v;
  document.body.dataset.volume = v ? `${v.depth}x${v.height}x${v.width}` : "";
  if (!v) return;
  const input = $("slice-z");
  input.max = String(v.depth - 1);
  input.value = String(model.z);
  $("slice-z-value").textContent = `${model.z} of 0–${v.depth - 1}`;
}
$("slice-z").addEventListener("input", () => model.setSlice(Number($("slice-z").value)));
$("view-mode").addEventListener("change", () => {
  view.mode = $("view-mode").value;
  syncRenderer();
});

// Plan & walk runs the wave first when it has not reached the start yet (as the 3-D scene
// does), or, paused, when the field is still following an edit, so the map shows the LTA
// the robot climbs before it walks.
async function planAndWalk() {
  const missing = [!model.startCell && "a start", !model.goalCells.length && "a goal"].filter(Boolean);
  if (missing.length) {
    notify(`place ${missing.join(" and ")} first: pick the Start (4) or Goal (5) tool and ` +
      "click a free cell");
    return;
  }
  try {
    if (model.reachedTick == null || (model.settled === false && !model.playing)) {
      if (model.playing) model.pause();
      const s = await model.run();
      if (s && s.reached_tick == null) {
        notify("the wave never reached the start: it is walled off from the goal", "info");
      }
    }
    const result = await model.planPath();
    const steps = result.path.length;
    // a 3-D session walks through the slice shown: the path's cells on it
    renderer.startWalk(model.plan?.path || result.path, Math.max(12, steps / 4));
    if (!result.reached) {
      notify(result.reason || "the robot did not reach the goal", "info");
    }
  } catch (err) {
    notify(err.message);
  }
}

const controls = new Controls(model, { renderer, painter, notify, plan: planAndWalk });
const costs = new CostsCard(model, { painter, notify });
const library = new Library(model, { notify });
const stats = new Stats(model);
const sessions = new SessionList(model, {
  notify,
  open: (id) => model.open(id),
  fresh: () => newSession(),
});

installShortcuts({
  playPause: () => controls.togglePlay(),
  step: () => model.step(1).catch((e) => notify(e.message)),
  reset: () => model.reset().catch((e) => notify(e.message)),
  runToStart: () => controls.runToStart().catch((e) => notify(e.message)),
  plan: planAndWalk,
  fit: () => renderer.fit(),
  robotWalk: () => $("btn-robot").click(),
  clearPath: () => clearPath(),
  tool: (t) => controls.setTool(t),
  brush: (d) => {
    const b = $("brush-size");
    b.value = String(Number(b.value) + d);
    b.dispatchEvent(new Event("input"));
  },
});
$("btn-fit").addEventListener("click", () => renderer.fit());
installGlossary();
// Clear path: the plan and the walking robot off the map (the walls, the field stay).
function clearPath() {
  model.clearPlan();
  renderer.startWalk(null);
}
$("btn-clear-path").addEventListener("click", clearPath);
$("btn-clear-walls").addEventListener("click", () => library.clearWalls().catch((e) => notify(e.message)));
$("btn-robot").addEventListener("click", async () => {
  if (!model.id) return;
  const robot = model.robot;
  const walking = robot && (robot.state === "walking" || robot.state === "blocked");
  try {
    await model.robotAction(walking ? { action: "stop" } : { action: "walk", speed: 8 });
  } catch (err) {
    notify(err.message);
  }
});

// A session the model attached (opened, created, a 3-D map loaded): the URL names it, this
// browser remembers it for its next visit, the map fits it.
function showSession() {
  const id = model.id;
  const url = new URL(location.href);
  url.searchParams.set("session", id);
  history.replaceState(null, "", url);
  document.body.dataset.session = id;
  $("link-car").href = `/car?session=${encodeURIComponent(id)}`; // a car for this session
  rememberSession(id);
  controls.showFps(model.fps);
  syncRenderer();
  renderer.fit();
  if (model.tick > 0) model.scheduleLta(0);
  sessions.refresh().catch((err) => notify(err.message));
}
model.addEventListener("change", (e) => {
  if (e.detail === "session") showSession();
});

async function newSession() {
  // The paper's demo map from the library when the server has it, else a small blank map.
  try {
    return await model.create({ map: "paper-demo" });
  } catch (err) {
    if (!(err instanceof ApiError) || (err.status !== 404 && err.status !== 422)) throw err;
  }
  const grid = new Grid(40, 60);
  return model.create({ grid: { rows: grid.toRows() }, start: [20, 50], goal: [20, 9] });
}

async function boot() {
  const config = await loadConfig();
  controls.configure(config);
  library.configure(config);
  const viserPort = config.viser_port;
  const btn3d = $("btn-3d");
  btn3d.hidden = viserPort == null;
  btn3d.addEventListener("click", () => {
    window.open(`http://${location.hostname}:${viserPort}/?session=${encodeURIComponent(model.id)}`,
      "_blank", "noopener");
  });

  // the session named in the URL, else the one this browser showed last, else a new one
  const wanted = new URL(location.href).searchParams.get("session");
  const id = wanted || rememberedSession();
  if (id) {
    try {
      await model.open(id);
    } catch (err) {
      if (!(err instanceof ApiError) || err.status !== 404) throw err;
      if (wanted) notify(`session ${wanted} no longer exists; started a new one`, "info");
      await newSession();
    }
  } else {
    await newSession();
  }
  await library.refreshList().catch((err) => notify(err.message));
}

const ready = boot()
  .then(() => {
    document.body.dataset.ready = "true";
  })
  .catch((err) => {
    document.body.dataset.ready = "error";
    notify(`could not start the page: ${err.message}`, "error", { timeout: 0 });
  });

// Debug / test hook: read-only views of the page state.
window.neurofield = {
  model,
  renderer,
  painter,
  controls,
  costs,
  library,
  sessions,
  stats,
  api,
  ready,
  state() {
    return {
      id: model.id,
      rows: model.grid ? model.grid.toRows() : null,
      volume: model.volume ? [model.volume.depth, model.volume.height, model.volume.width] : null,
      z: model.volume ? model.z : null,
      start3: model.start3,
      goal3: model.goal3,
      start: model.start,
      goal: model.goal,
      goals: model.goals,
      cost: model.cost ? Array.from(model.cost, (v) => (Number.isFinite(v) ? v : null)) : null,
      params: model.params,
      tick: model.tick,
      activeCount: model.activeCount,
      startActive: model.startActive,
      reachedTick: model.reachedTick,
      playing: model.playing,
      plan: model.plan,
      planCount: model.planCount,
      ltaTick: model.ltaTick,
      pendingPaint: model.paintSync.pending,
      pendingPatches: model.patchesPending ?? 0,
      view: { ...renderer.view },
      walking: !!renderer.walk && !renderer.walkPosition()?.done,
      // frames received on the websocket and their bytes as sent (deltas are small)
      car: model.car ? JSON.parse(JSON.stringify(model.car)) : null,
      carDrawn: renderer.car ? renderer.carDrawn || null : null,
      frames: model.stream ? model.stream.frames : 0,
      frameBytes: model.stream ? model.stream.frameBytes : 0,
    };
  },
  // [row, col] of every active cell in the latest STA frame (decoded from the websocket).
  activeCells() {
    const f = model.sta;
    if (!f) return [];
    const out = [];
    for (let k = 0; k < f.height * f.width; k++) {
      if ((f.bits[k >> 3] >> (k & 7)) & 1) out.push([Math.floor(k / f.width), k % f.width]);
    }
    return out;
  },
  // Canvas point (CSS pixels, relative to the canvas) at the centre of cell (row, col).
  cellCenter(r, c) {
    return renderer.center([r, c]);
  },
};
