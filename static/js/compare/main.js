// The compare page: one map, the field's wave (left) and a search's closed and open sets
// (right), both from POST /api/plan/trace, driven by one slider. Wiring only: the cell
// states are frames.js's, the drawing view.js's; `window.neurofieldCompare` exposes a
// read-only state for the tests.

import { api } from "./api.js";
import { fieldFrame, searchFrame, share } from "./frames.js";
import { CompareView, FIELD_PALETTE, SEARCH_PALETTE } from "./view.js";
import { addLibraryMaps } from "../common/library.js";

const $ = (id) => document.getElementById(id);
const map = { height: 0, width: 0, free: new Uint8Array(0), name: null, start: null, goal: null };
const fieldView = new CompareView($("field-canvas"), FIELD_PALETTE, { onCell: cellClicked });
const searchView = new CompareView($("search-canvas"), SEARCH_PALETTE, { onCell: cellClicked });
let tool = "start";
let paintWall = true;
let trace = null; // the answer shown
let lastBody = null;
let pos = 0; // slider position, fractional while playing
let playing = false;
let lastFrame = null;
let planning = false;
let traces = 0; // answers handled (shown or failed)
let shown = null; // what the last draw showed: tick, step and the counts
let fieldStates = new Uint8Array(0);
let searchStates = new Uint8Array(0);

function say(text, kind = "info") {
  const m = $("message");
  m.textContent = text;
  m.dataset.kind = kind;
}

function setFigure(id, value, text) {
  const el = $(id);
  el.textContent = text;
  el.dataset.value = value == null ? "" : String(value);
}

const ms = (s) => `${(s * 1000).toFixed(1)} ms`;
const costText = (c) => (c == null ? "–" : Number.isInteger(c) ? String(c) : c.toFixed(3));

function search() {
  if (!trace) return null;
  return trace.searches.find((s) => s.algorithm === $("search-algo").value) || trace.searches[0];
}

function span() {
  if (!trace) return 0;
  return Math.max(trace.field ? trace.field.ticks || 0 : 0, ...trace.searches.map((s) => s.expanded));
}

function setSize(height, width) {
  map.height = height;
  map.width = width;
  map.free = new Uint8Array(height * width);
  fieldView.setSize(height, width);
  searchView.setSize(height, width);
  fieldStates = new Uint8Array(height * width);
  searchStates = new Uint8Array(height * width);
}

function redraw() {
  const P = span();
  const p = Math.floor(pos);
  const s = search();
  shown = { position: p, span: P, tick: null, step: null };
  if (trace && trace.field && trace.field.ticks != null) {
    const n = trace.field.ticks;
    const tick = share(p, P, n);
    const counts = fieldFrame(trace.field.fire, tick, fieldStates);
    Object.assign(shown, { tick, active: counts.active, fired: counts.fired });
    setFigure("fig-tick", tick, `${tick} / ${n}`);
    setFigure("fig-active", counts.active, String(counts.active));
    setFigure("fig-fired", counts.fired, String(counts.fired));
    fieldView.draw(map.free, fieldStates, map.start, map.goal, tick === n ? trace.field.path : null);
  } else {
    for (const id of ["fig-tick", "fig-active", "fig-fired"]) setFigure(id, null, "–");
    fieldView.draw(map.free, null, map.start, map.goal, null);
  }
  if (s) {
    const step = share(p, P, s.expanded);
    const counts = searchFrame(s, step, searchStates);
    Object.assign(shown, { step, expanded: counts.expanded, open: counts.open });
    setFigure("fig-step", step, `${step} / ${s.expanded}`);
    setFigure("fig-expanded", counts.expanded, String(counts.expanded));
    setFigure("fig-open", counts.open, String(counts.open));
    searchView.draw(map.free, searchStates, map.start, map.goal, step === s.expanded ? s.path : null);
  } else {
    for (const id of ["fig-step", "fig-expanded", "fig-open"]) setFigure(id, null, "–");
    searchView.draw(map.free, null, map.start, map.goal, null);
  }
  $("progress-readout").textContent = P ? `${Math.round((100 * p) / P)} %` : "0 %";
  document.body.dataset.position = String(p);
}

function showFigures() {
  const f = trace && trace.field;
  const s = search();
  setFigure("fig-field-cost", f ? f.cost : null, f ? costText(f.cost) : "–");
  setFigure("fig-field-time", f ? f.seconds : null, f ? ms(f.seconds) : "–");
  setFigure("fig-search-cost", s ? s.cost : null, s ? costText(s.cost) : "–");
  setFigure("fig-search-time", s ? s.seconds : null, s ? ms(s.seconds) : "–");
  $("search-title").textContent = $("search-algo").selectedOptions[0].textContent.split(" (")[0];
  const reason = trace && !f ? trace.field_reason : null;
  $("field-reason").hidden = !reason;
  $("field-reason").textContent = reason || "";
  const P = span();
  const slider = $("timeline");
  slider.disabled = !trace;
  slider.max = String(P);
  slider.value = String(Math.floor(pos));
  $("btn-play").disabled = !trace;
}

// Anything that changes the map drops the trace shown.
function mapChanged() {
  pause();
  trace = null;
  lastBody = null;
  pos = 0;
  showFigures();
  redraw();
}

const same = (a, b) => a && b && a[0] === b[0] && a[1] === b[1];

function cellClicked(cell, kind) {
  if (planning) return;
  const i = cell[0] * map.width + cell[1];
  if (tool === "walls") {
    if (kind === "down") paintWall = map.free[i] === 1;
    if (same(cell, map.start) || same(cell, map.goal)) return;
    const value = paintWall ? 0 : 1;
    if (map.free[i] === value) return;
    map.free[i] = value;
    map.name = null; // edited: sent as rows from now on
    mapChanged();
    return;
  }
  if (kind !== "down") return;
  if (!map.free[i]) {
    say(`[${cell.join(", ")}] is a wall: pick a free cell`, "error");
    return;
  }
  if (tool === "start") map.start = cell;
  else map.goal = cell;
  say(`${tool} at [${cell.join(", ")}]`);
  mapChanged();
}

function setTool(name) {
  tool = name;
  for (const t of ["start", "goal", "walls"]) $(`tool-${t}`).setAttribute("aria-pressed", String(t === name));
}

function rows() {
  const out = [];
  for (let r = 0; r < map.height; r++) {
    let row = "";
    for (let c = 0; c < map.width; c++) row += map.free[r * map.width + c] ? "." : "#";
    out.push(row);
  }
  return out;
}

function blank(height, width) {
  setSize(height, width);
  map.free.fill(1);
  map.name = null;
  map.start = [Math.floor(height / 2), 1];
  map.goal = [Math.floor(height / 2), width - 2];
}

async function chooseMap(value) {
  if (value.startsWith("blank:")) {
    const [h, w] = value.slice(6).split("x").map(Number);
    blank(h, w);
    mapChanged();
    say(`a blank ${h} × ${w} grid: place the start and goal, paint walls, then Plan`);
    return;
  }
  const name = value.slice(4);
  document.body.dataset.loading = "true";
  try {
    const stored = await api.getMap(name);
    const grid = stored.grid.rows;
    setSize(grid.length, grid[0].length);
    grid.forEach((row, r) => [...row].forEach((ch, c) => (map.free[r * map.width + c] = ch === "." ? 1 : 0)));
    map.name = name;
    map.start = stored.start;
    map.goal = stored.goal;
    mapChanged();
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

function body() {
  if (!map.start || !map.goal) throw new Error("place a start and a goal first");
  const out = map.name ? { map: map.name } : { grid: { rows: rows() } };
  return Object.assign(out, {
    start: [...map.start],
    goal: [...map.goal],
    metric: $("metric").value,
    corner_cutting: $("corner-cutting").checked,
  });
}

async function plan() {
  if (planning) return;
  let request;
  try {
    request = body();
  } catch (err) {
    say(err.message, "error");
    return;
  }
  pause();
  planning = true;
  document.body.dataset.planning = "true";
  $("btn-plan").disabled = true;
  say("tracing the field and the searches…");
  try {
    trace = await api.trace(request);
    lastBody = request;
    pos = span(); // the end: the whole wave and every expansion; Play replays from 0
    const f = trace.field;
    const s = search();
    const fieldText = f ? `field: ${f.ticks} ticks, ${f.fired} neurons fired` : "no field (see its pane)";
    say(`${fieldText}; ${s.algorithm}: ${s.expanded} cells expanded, cost ${costText(s.cost)}`);
  } catch (err) {
    trace = null;
    lastBody = null;
    say(err.message, "error");
  } finally {
    planning = false;
    delete document.body.dataset.planning;
    $("btn-plan").disabled = false;
    showFigures();
    redraw();
    traces++;
    document.body.dataset.traces = String(traces);
  }
}

function frame(now) {
  if (!playing) return;
  const P = span();
  if (lastFrame != null) pos = Math.min(P, pos + ((now - lastFrame) / 1000) * Number($("speed").value) * Math.max(1, P / 200));
  lastFrame = now;
  $("timeline").value = String(Math.floor(pos));
  redraw();
  if (pos >= P) {
    pause();
    return;
  }
  requestAnimationFrame(frame);
}

function play() {
  if (!trace) return;
  if (pos >= span()) pos = 0;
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

$("tool-start").addEventListener("click", () => setTool("start"));
$("tool-goal").addEventListener("click", () => setTool("goal"));
$("tool-walls").addEventListener("click", () => setTool("walls"));
$("btn-clear-walls").addEventListener("click", () => {
  map.free.fill(1);
  map.name = null;
  mapChanged();
});
$("map-select").addEventListener("change", (e) => chooseMap(e.target.value));
$("metric").addEventListener("change", mapChanged);
$("corner-cutting").addEventListener("change", mapChanged);
$("search-algo").addEventListener("change", () => {
  showFigures();
  redraw();
});
$("btn-plan").addEventListener("click", plan);
$("btn-play").addEventListener("click", () => (playing ? pause() : play()));
$("timeline").addEventListener("input", (e) => {
  pause();
  pos = Number(e.target.value);
  redraw();
});
window.addEventListener("keydown", (e) => {
  const typing = e.target instanceof HTMLInputElement && e.target.type !== "range" && e.target.type !== "checkbox";
  if (typing || e.target instanceof HTMLSelectElement) return;
  if (e.key === " " && !(e.target instanceof HTMLButtonElement)) {
    e.preventDefault();
    if (playing) pause();
    else play();
  }
});

// Read-only views for the tests: what the page shows, never a way to change it.
window.neurofieldCompare = Object.freeze({
  state: () => ({
    height: map.height,
    width: map.width,
    mapName: map.name,
    rows: rows(),
    start: map.start && [...map.start],
    goal: map.goal && [...map.goal],
    body: lastBody && JSON.parse(JSON.stringify(lastBody)),
    shown: shown && { ...shown },
    playing,
    planning,
    traces,
  }),
  clientXY: (pane, r, c) => (pane === "field" ? fieldView : searchView).clientXY(r, c),
});

blank(24, 24);
mapChanged();
listLibrary().finally(() => {
  document.body.dataset.ready = "true";
});
