// The page's copy of one server session: grid, cost layer, start, goals, params, the latest
// STA frame, LTA and plan. It talks to the REST API and the websocket and announces every
// change with a "change" event whose detail says what changed ("grid", "cost", "markers",
// "params", "status", "sta", "lta", "plan", "volume").
//
// A 3-D session (a grid of shape [depth, height, width], axis 0 up) is shown one slice at a
// time: `z` picks the slice; `grid`, `start`, `goal`, `goals`, `sta`, `lta` and `plan.path`
// are that slice's (start / goal null when they lie on another slice), the whole volume is
// in `volume`, `start3` / `goal3` / `goals3`, `frame3`, `lta3` and `plan3`. Painting and
// setting start or goals act on slice z (obstacles only: no cost layer in 3-D on the page).

import { api } from "./api.js";
import { config } from "./config.js";
import { Grid, sameCell } from "./grid.js";
import { PaintSync } from "./paintsync.js";
import { countActive, Stream } from "./stream.js";

export const MAX_LTA_CELLS = 1024 * 1024;


const clone = (x) => JSON.parse(JSON.stringify(x));

// A session's cost layer ({"shape", "dtype": "float32", "data": base64}, docs/design.md §10.2) as a
// Float32Array in row-major order (Infinity = blocked), or null.
export function decodeCost(packed, height, width) {
  if (!packed || packed.dtype !== "float32" || typeof packed.data !== "string") return null;
  const bytes = Uint8Array.from(atob(packed.data), (ch) => ch.charCodeAt(0));
  if (bytes.length !== height * width * 4) return null;
  return new Float32Array(bytes.buffer);
}

// n cells (1 = free) from a packed grid's base64 (np.packbits, bitorder little).
export function unpackBits(b64, n) {
  const bin = atob(b64);
  const out = new Uint8Array(n);
  for (let k = 0; k < n; k++) out[k] = (bin.charCodeAt(k >> 3) >> (k & 7)) & 1;
  return out;
}

// The packed grid text of n cells (1 = free): base64 of np.packbits(free, bitorder little).
export function packBits(free) {
  const bytes = new Uint8Array(Math.ceil(free.length / 8));
  for (let k = 0; k < free.length; k++) if (free[k]) bytes[k >> 3] |= 1 << (k & 7);
  return base64(bytes);
}

function base64(bytes) {
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  }
  return btoa(bin);
}

// A cost layer (Float32Array, Infinity = blocked) as the API's packed float32 cost.
export function packCost(cost, shape) {
  const le = new Float32Array(cost); // a copy; typed arrays are little-endian on every browser host we target
  return { shape, dtype: "float32", data: base64(new Uint8Array(le.buffer)) };
}

// The 2-D frame of slice z of an STA3 frame.
export function sliceFrame(frame, z) {
  const { height, width } = frame;
  const n = height * width;
  const bits = new Uint8Array(Math.ceil(n / 8));
  const base = z * n;
  for (let k = 0; k < n; k++) {
    const j = base + k;
    if ((frame.bits[j >> 3] >> (j & 7)) & 1) bits[k >> 3] |= 1 << (k & 7);
  }
  return { tick: frame.tick, height, width, bits };
}

// The LTA endpoint's body: accept {"lta": [[...]]}, {"lta": [...], "height", "width"} or a bare
// 2-D list; return a Float32Array in row-major order.
export function parseLta(body, height, width) {
  let data = body && typeof body === "object" && !Array.isArray(body) ? body.lta ?? body.values : body;
  if (data && typeof data === "object" && !Array.isArray(data) && "rows" in data) data = data.rows;
  if (!Array.isArray(data)) return null;
  const out = new Float32Array(height * width);
  if (data.length && Array.isArray(data[0])) {
    for (let r = 0; r < Math.min(height, data.length); r++) {
      const row = data[r];
      for (let c = 0; c < Math.min(width, row.length); c++) out[r * width + c] = row[c] ?? 0;
    }
  } else {
    for (let k = 0; k < Math.min(out.length, data.length); k++) out[k] = data[k] ?? 0;
  }
  return out;
}

export class SessionModel extends EventTarget {
  constructor() {
    super();
    this.id = null;
    this.grid = null;
    this.start = null;
    this.goal = null; // the first goal
    this.goals = []; // every goal (the robot goes to the cheapest)
    this.cost = null; // the cost layer (Float32Array, 1 = plain ground) or null
    this.params = null; // the session's params (the server sends them whole)
    this.tick = 0;
    this.activeCount = 0;
    this.startActive = false;
    this.reachedTick = null; // tick the start neuron first fired (null: not yet)
    this.settled = true; // false while the field follows an edit (session JSON `settled`)
    this.playing = false;
    this.fps = 15;
    this.viewers = null;
    this.sta = null;
    this.lta = null;
    this.ltaMax = 0;
    this.ltaTick = -1;
    this.plan = null;
    this.warnings = []; // the server's warnings about the session's field (contract C2)
    this.planCount = 0; // plans received so far (tests and the walk animation key on it)
    this.stream = null;
    this.paintSync = new PaintSync(() => this.id, async (err) => {
      this.onError(err.message);
      await this.refresh().catch(() => {});
    });
    this.eventSeq = 0; // websocket messages received (to spot stale REST answers)
    this.ltaTimer = null;
    this.planInFlight = false;
    this.gridPatches = 0; // our own grid PATCHes in flight (their reset needs no re-fetch)
    this.costPatches = 0; // our own cost layer changes in flight (likewise)
    this.stopAtStart = true; // the paper's stop rule while playing
    this.onError = () => {};
    this.volume = null; // 3-D sessions: {depth, height, width, free} (see the top)
    this.z = 0;
    this.start3 = null;
    this.goal3 = null;
    this.goals3 = [];
    this.frame3 = null;
    this.lta3 = null;
    this.plan3 = null;
  }

  // The session's start and goal, whatever slice is shown.
  get startCell() {
    return this.volume ? this.start3 : this.start;
  }

  get goalCell() {
    return this.volume ? this.goal3 : this.goal;
  }

  // Every goal, whatever slice is shown.
  get goalCells() {
    return this.volume ? this.goals3 : this.goals;
  }

  projectMarkers() {
    this.start = this.onSlice(this.start3);
    this.goal = this.onSlice(this.goal3);
    this.goals = this.goals3.map((g) => this.onSlice(g)).filter(Boolean);
  }

  // ---- 3-D sessions: the slice shown ----
  onSlice(cell) {
    return cell && cell[0] === this.z ? [cell[1], cell[2]] : null;
  }

  sliceGrid() {
    const { height, width, free } = this.volume;
    const n = height * width;
    this.grid = new Grid(height, width, free.slice(this.z * n, (this.z + 1) * n));
  }

  slicePlan() {
    const plan = this.plan3;
    if (!plan) return null;
    const path = (plan.path || []).filter((c) => c[0] === this.z).map((c) => [c[1], c[2]]);
    const stops = (plan.early_stops || []).filter((c) => c[0] === this.z).map((c) => [c[1], c[2]]);
    return { ...plan, path, early_stops: stops };
  }

  sliceLta() {
    const { height, width } = this.volume;
    const lta = this.lta3 ? parseLta({ lta: this.lta3[this.z] }, height, width) : null;
    this.lta = lta;
  }

  // Show slice z of a 3-D session.
  setSlice(z) {
    if (!this.volume) return;
    this.z = Math.max(0, Math.min(this.volume.depth - 1, Math.round(z)));
    this.sliceGrid();
    this.projectMarkers();
    this.sta = this.frame3 ? sliceFrame(this.frame3, this.z) : null;
    this.sliceLta();
    this.plan = this.slicePlan();
    for (const what of ["volume", "grid", "markers", "sta", "lta", "plan"]) this.emit(what);
  }

  setVolumeLta(nested) {
    const { depth, height, width, free } = this.volume;
    if (!Array.isArray(nested) || nested.length !== depth) return false;
    let max = 0;
    for (let z = 0; z < depth; z++) {
      for (let r = 0; r < height; r++) {
        const row = nested[z]?.[r] || [];
        for (let c = 0; c < width; c++) {
          if (row[c] > max && free[(z * height + r) * width + c]) max = row[c];
        }
      }
    }
    this.lta3 = nested;
    this.ltaMax = max;
    this.sliceLta();
    return true;
  }

  emit(what) {
    this.dispatchEvent(new CustomEvent("change", { detail: what }));
  }

  // The box of the cells painted since the renderer last looked (so a stroke on a big map
  // recomposes those cells only); takeCells() hands it over and forgets it. Whatever
  // changes the grid or the cost layer in place marks its cells here.
  markCells(cells) {
    let box = this.cellBox;
    for (const [r, c] of cells) {
      if (!box) box = this.cellBox = { r0: r, c0: c, r1: r + 1, c1: c + 1 };
      box.r0 = Math.min(box.r0, r);
      box.c0 = Math.min(box.c0, c);
      box.r1 = Math.max(box.r1, r + 1);
      box.c1 = Math.max(box.c1, c + 1);
    }
  }

  takeCells() {
    const box = this.cellBox || null;
    this.cellBox = null;
    return box;
  }

  // ---- lifecycle ----
  async open(id) {
    const summary = await api.getSession(id);
    this.attach(summary);
    return summary;
  }

  async create(body) {
    const summary = await api.createSession(body);
    this.attach(summary);
    return summary;
  }

  attach(summary) {
    this.stream?.close();
    this.paintSync.clear();
    this.streamOpened = false;
    this.id = summary.id;
    this.volume = null;
    this.z = null; // set from the summary: the start's slice, else 0
    this.clearDerived(); // the last session's waves, LTA and plan are not this one's
    this.applySummary(summary, { full: true });
    this.stream = new Stream(this.id, {
      onFrame: (f) => this.onFrame(f),
      onEvent: (e) => this.onEvent(e),
      onState: (s) => {
        // After a dropped connection the page may have missed edits: fetch the session again.
        if (s === "open" && this.streamOpened) this.refresh().catch(() => {});
        if (s === "open") this.streamOpened = true;
        this.emit(`stream-${s}`);
      },
    });
  }

  applySummary(s, { full = false } = {}) {
    const shape = s.grid?.shape;
    if (s.grid && s.grid.packed && Array.isArray(shape) && shape.length === 3) {
      const [depth, height, width] = shape;
      this.volume = { depth, height, width, free: unpackBits(s.grid.packed, depth * height * width) };
      if (this.z == null) this.z = Array.isArray(s.start) ? s.start[0] : 0;
      this.z = Math.max(0, Math.min(depth - 1, this.z));
      this.sliceGrid();
      this.emit("volume");
      this.emit("grid");
    } else if (s.grid && s.grid.rows) {
      this.volume = null;
      this.grid = Grid.fromRows(s.grid.rows);
      this.emit("volume");
      this.emit("grid");
    }
    if (this.volume) {
      if ("start" in s) this.start3 = s.start;
      if ("goal" in s) this.goal3 = s.goal;
      if (Array.isArray(s.goals)) this.goals3 = s.goals;
      else if ("goal" in s) this.goals3 = s.goal ? [s.goal] : [];
      this.projectMarkers();
    } else {
      if ("start" in s) this.start = s.start;
      if ("goal" in s) this.goal = s.goal;
      if (Array.isArray(s.goals)) this.goals = s.goals;
      else if ("goal" in s) this.goals = s.goal ? [s.goal] : [];
    }
    if ("cost" in s && this.grid && !this.volume) {
      this.cost = decodeCost(s.cost, this.grid.height, this.grid.width);
      this.emit("cost");
    } else if ((s.has_cost === false || this.volume) && this.cost) {
      this.cost = null;
      this.emit("cost");
    }
    if (s.params && !this.patchesPending) {
      const defaults = config().defaults;
      this.params = { ...clone(defaults), ...s.params,
        noise: { ...defaults.noise, ...s.params.noise } };
    }
    if (typeof s.tick === "number") this.tick = s.tick;
    if (typeof s.active_count === "number") this.activeCount = s.active_count;
    if ("start_active" in s) this.startActive = !!s.start_active;
    if ("reached_tick" in s) this.reachedTick = s.reached_tick;
    if ("settled" in s) this.settled = !!s.settled; // false while the field follows an edit
    if ("playing" in s) this.playing = !!s.playing;
    if (typeof s.fps === "number") this.fps = s.fps;
    if ("viewers" in s) this.viewers = s.viewers;
    if (Array.isArray(s.movers)) {
      this.movers = s.movers;
      this.emit("movers");
    }
    if ("robot" in s) {
      this.robot = s.robot ? { cell: s.robot.cell, state: s.robot.state, step: s.robot.steps } : null;
      this.emit("robot");
    }
    if (Array.isArray(s.warnings)) {
      this.warnings = s.warnings;
      this.emit("warnings");
    }
    // "params" only when they changed (every paint's edit event carries them: showing them
    // again rewrites the controls, which the browser lays out and repaints)
    const params = JSON.stringify(this.params);
    if (full || params !== this.shownParams) this.emit("params");
    this.shownParams = params;
    this.emit("markers");
    this.emit("status");
  }

  async refresh() {
    const seq = this.eventSeq;
    const s = await api.getSession(this.id);
    // Frames that came in while the GET was under way are newer than its tick.
    if (this.eventSeq !== seq) {
      delete s.tick;
      delete s.active_count;
      delete s.start_active;
    }
    this.applySummary(s, { full: true });
  }

  clearDerived() {
    this.sta = null;
    this.lta = null;
    this.frame3 = null;
    this.lta3 = null;
    this.plan3 = null;
    this.ltaMax = 0;
    this.ltaTick = -1;
    this.plan = null;
    this.reachedTick = null;
    this.emit("sta");
    this.emit("lta");
    this.emit("plan");
  }

  // ---- websocket ----
  onFrame(frame) {
    this.eventSeq++;
    if (frame.depth !== undefined) {
      this.onFrame3(frame);
      return;
    }
    if (this.volume) return;
    if (!this.grid || frame.height !== this.grid.height || frame.width !== this.grid.width) return;
    this.sta = frame;
    this.tick = frame.tick;
    frame.count ??= countActive(frame.bits, frame.height * frame.width); // deltas: from the words
    this.activeCount = frame.count;
    if (this.start) {
      const k = this.start[0] * frame.width + this.start[1];
      this.startActive = ((frame.bits[k >> 3] >> (k & 7)) & 1) === 1;
      if (this.startActive && this.reachedTick == null) this.reachedTick = frame.tick;
    }
    this.emit("sta");
    this.emit("status");
    if (this.tick === 0) return;
    this.scheduleLta(this.playing ? 500 : 60);
  }

  onFrame3(frame) {
    const v = this.volume;
    if (!v || frame.depth !== v.depth || frame.height !== v.height || frame.width !== v.width) return;
    this.frame3 = frame;
    this.sta = sliceFrame(frame, this.z);
    this.tick = frame.tick;
    frame.count ??= countActive(frame.bits, v.depth * v.height * v.width);
    this.activeCount = frame.count;
    if (this.start3) {
      const [z, r, c] = this.start3;
      const k = (z * v.height + r) * v.width + c;
      this.startActive = ((frame.bits[k >> 3] >> (k & 7)) & 1) === 1;
      if (this.startActive && this.reachedTick == null) this.reachedTick = frame.tick;
    }
    this.emit("sta");
    this.emit("status");
    if (this.tick === 0) return;
    this.scheduleLta(this.playing ? 500 : 60);
  }

  onEvent(e) {
    this.eventSeq++;
    switch (e.type) {
      case "status":
        if (typeof e.tick === "number") this.tick = e.tick;
        if (typeof e.active_count === "number") this.activeCount = e.active_count;
        if ("playing" in e) {
          const stopped = this.playing && !e.playing;
          this.playing = !!e.playing;
          if (stopped) this.scheduleLta(0);
        }
        if (typeof e.fps === "number") this.fps = e.fps;
        if ("viewers" in e) this.viewers = e.viewers;
        if ("start_active" in e) this.startActive = !!e.start_active;
        this.emit("status");
        break;
      case "reset":
        this.onReset(e);
        break;
      case "edit": // a paint or goal move the running field follows: the tick goes on
        this.onEdit(e);
        break;
      case "robot":
        this.robot = { cell: e.cell, state: e.state, step: e.step };
        this.emit("robot");
        break;
      case "movers":
        this.movers = Array.isArray(e.movers) ? e.movers : [];
        this.emit("movers");
        break;
      case "reached":
        if (this.reachedTick == null) this.reachedTick = e.tick;
        if (this.playing && this.stopAtStart) this.pause();
        this.emit("status");
        this.scheduleLta(0);
        break;
      case "path":
        if (!this.planInFlight) this.setPlan(e);
        break;
      case "error":
        this.onError(e.detail || "the server reported an error");
        break;
      case "closed": // deleted, evicted after being idle, or the server stopping (contract C3)
        this.stream?.close();
        this.closedReason = e.reason || "closed";
        this.emit("closed");
        break;
      default:
        break;
    }
  }

  onEdit(e) {
    this.plan = null;
    this.applyPaintEvent(e);
    if (e.session) this.applySummary({ ...e.session, grid: undefined });
    // a big paint, or a new cost layer (PATCH cost, inflate) from elsewhere, comes with the
    // full session only
    const needsGrid = (e.reason === "paint" && !Array.isArray(e.cells)) ||
      (e.reason === "cost" && this.costPatches === 0);
    if (needsGrid) this.refresh().catch((err) => this.onError(err.message));
    this.emit("plan");
    this.emit("status");
    if (this.tick > 0) this.scheduleLta(60); // at tick 0 there is no LTA yet (as onFrame)
  }

  applyPaintEvent(e) {
    const costPaint = typeof e.cost === "number";
    if (e.reason === "paint" && Array.isArray(e.cells) && this.grid) {
      if (!this.paintSync.takeEcho(e.cells, costPaint ? e.cost : e.obstacle)) {
        if (this.volume) {
          if (costPaint) return; // the page shows no cost layer in 3-D
          const { height, width, free } = this.volume;
          for (const [z, r, c] of e.cells) {
            free[(z * height + r) * width + c] = e.obstacle ? 0 : 1;
            if (z === this.z) this.grid.set(r, c, !e.obstacle);
          }
          this.markCells([[0, 0], [this.grid.height - 1, this.grid.width - 1]]); // all of it
          this.emit("grid");
        } else if (costPaint) {
          this.cost ??= new Float32Array(this.grid.height * this.grid.width).fill(1);
          for (const [r, c] of e.cells) this.cost[r * this.grid.width + c] = e.cost;
          this.markCells(e.cells);
          this.emit("cost");
        } else {
          for (const [r, c] of e.cells) this.grid.set(r, c, !e.obstacle);
          this.markCells(e.cells);
          this.emit("grid");
        }
      }
    }
  }

  onReset(e) {
    this.clearDerived();
    this.tick = 0;
    this.activeCount = 0;
    this.startActive = false;
    this.applyPaintEvent(e);
    if (e.session) this.applySummary({ ...e.session, grid: undefined });
    // a new layer (PATCH cost, inflate) or grid comes with the full session only
    const needsGrid = (e.reason === "grid" && this.gridPatches === 0) ||
      (e.reason === "cost" && this.costPatches === 0) ||
      (e.reason === "paint" && !Array.isArray(e.cells));
    if (needsGrid) this.refresh().catch((err) => this.onError(err.message));
    this.emit("status");
  }

  // ---- LTA ----
  scheduleLta(delay) {
    if (this.ltaTimer || !this.grid) return;
    // The LTA travels as JSON; past ~1 M cells fetching it on every pause costs more than
    // it shows, so big maps show the waves only.
    const cells = this.volume
      ? this.volume.depth * this.volume.height * this.volume.width
      : this.grid.height * this.grid.width;
    if (cells > MAX_LTA_CELLS) {
      if (!this.ltaSkippedNoted) {
        this.onError(`the LTA heat map is shown for maps up to ${MAX_LTA_CELLS.toLocaleString("en")} cells; ` +
          "this one shows the waves only", "info");
      }
      this.ltaSkippedNoted = true;
      return;
    }
    this.ltaTimer = setTimeout(() => {
      this.ltaTimer = null;
      this.fetchLta().catch(() => {});
    }, delay);
  }

  async fetchLta() {
    if (!this.id || !this.grid) return;
    const id = this.id;
    const { height, width } = this.grid;
    const body = await api.lta(id);
    if (id !== this.id || !this.grid || this.grid.height !== height || this.grid.width !== width) return;
    if (this.volume) {
      if (!this.setVolumeLta(body?.lta)) return;
      this.ltaTick = typeof body?.tick === "number" ? body.tick : this.tick;
      this.emit("lta");
      return;
    }
    const lta = parseLta(body, height, width);
    if (!lta) return;
    let max = 0;
    for (let k = 0; k < lta.length; k++) if (lta[k] > max && this.grid.free[k]) max = lta[k];
    this.lta = lta;
    this.ltaMax = max;
    this.ltaTick = typeof body?.tick === "number" ? body.tick : this.tick;
    this.emit("lta");
  }

  setLtaFromPlan(result) {
    if (!result.lta || !this.grid) return;
    if (this.volume) {
      if (this.setVolumeLta(result.lta)) this.emit("lta");
      return;
    }
    const lta = parseLta({ lta: result.lta }, this.grid.height, this.grid.width);
    if (!lta) return;
    let max = 0;
    for (let k = 0; k < lta.length; k++) if (lta[k] > max && this.grid.free[k]) max = lta[k];
    this.lta = lta;
    this.ltaMax = max;
    this.emit("lta");
  }

  // ---- editing ----
  paint(cells, obstacle) {
    if (!this.grid) return;
    const marked = (cell) => sameCell(cell, this.start) || this.goals.some((g) => sameCell(cell, g));
    const keep = cells.filter(([r, c]) => !(obstacle && marked([r, c])));
    const changed = keep.filter(([r, c]) => this.grid.isFree(r, c) === obstacle);
    if (!changed.length) return;
    for (const [r, c] of changed) this.grid.set(r, c, !obstacle);
    this.markCells(changed);
    this.emit("grid");
    if (this.volume) {
      const { height, width, free } = this.volume;
      const z = this.z;
      for (const [r, c] of changed) free[(z * height + r) * width + c] = obstacle ? 0 : 1;
      this.paintSync.push(changed.map(([r, c]) => [z, r, c]), obstacle);
      return;
    }
    this.paintSync.push(changed, obstacle);
  }

  // The Cost brush: ``value`` (>= 1; 1 = plain ground) into the cost layer; walls stay walls.
  paintCost(cells, value) {
    if (!this.grid) return;
    if (this.volume) {
      this.onError("the Cost brush paints 2-D sessions; a 3-D session's costs go through the API", "info");
      return;
    }
    const w = this.grid.width;
    const layer = this.cost || new Float32Array(this.grid.height * w).fill(1);
    const changed = cells.filter(([r, c]) => this.grid.inside(r, c) && layer[r * w + c] !== value);
    if (!changed.length) return;
    for (const [r, c] of changed) layer[r * w + c] = value;
    this.cost = layer;
    this.markCells(changed);
    this.emit("cost");
    this.paintSync.push(changed, value);
  }

  // The obstacles' inflation as the cost layer (server: core.maps.inflate, nav2's formula).
  async inflate(body) {
    await this.flushPaint();
    this.costPatches++;
    try {
      const s = await api.inflate(this.id, body);
      this.applySummary(s, { full: true });
      return s;
    } finally {
      this.costPatches--;
    }
  }

  async clearCost() {
    this.costPatches++;
    try {
      return await this.patch({ cost: null });
    } finally {
      this.costPatches--;
    }
  }

  async setMovers(movers) {
    await this.flushPaint();
    const s = await api.movers(this.id, { movers, period: 4 });
    this.applySummary({ ...s, grid: undefined });
    return s;
  }

  flushPaint() {
    return this.paintSync.flush();
  }

  // Changes go to the server one after another (two PATCHes in flight could be applied in
  // either order). While changes wait, the page keeps showing its own newest params: an older
  // change's answer, or the viewers' event it caused, would flash the older choice over them.
  patch(body) {
    const seq = (this.patchSeq = (this.patchSeq ?? 0) + 1);
    this.patchesPending = (this.patchesPending ?? 0) + 1;
    const run = async () => {
      let s = null;
      let failed = null;
      try {
        await this.flushPaint();
        s = await api.patchSession(this.id, body);
      } catch (err) {
        failed = err;
      }
      this.patchesPending--;
      if (failed) {
        this.onError(failed.message);
        // The server keeps its old state; make the page show it again.
        if (seq === this.patchSeq) await this.refresh().catch(() => {});
        return null;
      }
      if (s && typeof s === "object" && seq === this.patchSeq) this.applySummary(s, { full: true });
      return s;
    };
    const done = (this.patchChain ?? Promise.resolve()).then(run);
    this.patchChain = done.catch(() => {});
    return done;
  }

  setStart(cell) {
    return this.patch({ start: this.volume && cell ? [this.z, ...cell] : cell });
  }

  setGoal(cell) {
    return this.patch({ goal: this.volume && cell ? [this.z, ...cell] : cell });
  }

  // Several goals: one disturbance each, the robot goes to the cheapest.
  setGoals(goals) {
    if (this.volume) {
      // the goals on slice z as given, those on the other slices kept
      const z = this.z;
      goals = [...this.goals3.filter((g) => g[0] !== z), ...goals.map((g) => [z, ...g])];
    }
    if (!goals.length) return this.patch({ goal: null });
    return this.patch({ goal: goals.length === 1 ? goals[0] : goals });
  }

  // Shift-click with the Goal tool: a goal more (or one fewer, on an existing goal).
  toggleGoal(cell) {
    const at = this.goals.findIndex((g) => sameCell(g, cell));
    if (at < 0) return this.setGoals([...this.goals, cell]);
    if (this.goals.length === 1) return Promise.resolve(null);
    return this.setGoals(this.goals.filter((_, i) => i !== at));
  }

  // Only the changed keys travel (the server merges them, noise key by key), so two quick
  // edits never undo each other.
  setParams(partial) {
    for (const [k, v] of Object.entries(partial)) {
      if (k === "noise") this.params.noise = { ...this.params.noise, ...v };
      else this.params[k] = clone(v);
    }
    return this.patch({ params: partial });
  }

  async setGrid(grid, extra = {}) {
    this.grid = grid;
    this.clearDerived();
    this.emit("grid");
    this.gridPatches++;
    try {
      return await this.patch({ grid: { rows: grid.toRows() }, ...extra });
    } finally {
      this.gridPatches--;
    }
  }

  // ---- running ----
  play(fps) {
    this.playing = true;
    this.emit("status");
    this.stream?.send({ type: "play", fps });
  }

  pause() {
    this.playing = false;
    this.emit("status");
    this.stream?.send({ type: "pause" });
  }

  setFps(fps) {
    this.fps = fps;
    if (this.playing) this.stream?.send({ type: "play", fps });
  }

  async step(ticks = 1) {
    await this.flushPaint();
    const s = await api.step(this.id, ticks);
    if (s && typeof s === "object" && "tick" in s) this.applySummary(s);
    this.scheduleLta(30);
  }

  async reset() {
    await this.flushPaint();
    const s = await api.reset(this.id);
    this.clearDerived();
    if (s && typeof s === "object" && "tick" in s) this.applySummary(s);
  }

  async run() {
    await this.flushPaint();
    const s = await api.run(this.id);
    if (s && typeof s === "object" && "tick" in s) this.applySummary({ ...s, grid: undefined });
    this.scheduleLta(0);
    return s;
  }

  async planPath() {
    await this.flushPaint();
    this.planInFlight = true;
    try {
      const result = await api.path(this.id);
      this.setPlan(result);
      return result;
    } finally {
      this.planInFlight = false;
    }
  }

  setPlan(result) {
    const { type: _type, ...plan } = result;
    if (this.volume) {
      this.plan3 = plan;
      this.plan = this.slicePlan();
    } else {
      this.plan = plan;
    }
    this.planCount++;
    if (plan.lta) this.setLtaFromPlan(plan);
    else this.scheduleLta(0);
    this.emit("plan");
  }
}
