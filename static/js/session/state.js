// The page's copy of one server session as a value: grid, cost layer, start, goals,
// params, the field's tick and activity, the latest STA frame, the LTA and the plan. It
// does no I/O and announces nothing itself: every method that changes it returns the
// names of what changed ("volume", "grid", "cost", "markers", "params", "status", "sta",
// "lta", "plan", "movers", "robot", "car", "warnings"), in the order they are to be announced.
//
// A 3-D session (a grid of shape [depth, height, width], axis 0 up) is shown one slice at a
// time: `z` picks the slice; `grid`, `start`, `goal`, `goals`, `sta`, `lta` and `plan.path`
// are that slice's (start / goal null when they lie on another slice), the whole volume is
// in `volume`, `start3` / `goal3` / `goals3`, `frame3`, `lta3` and `plan3`. Painting and
// setting start or goals act on slice z (obstacles only: no cost layer in 3-D on the page).

import { config } from "../config.js";
import { Grid, sameCell } from "../grid.js";
import { countActive } from "../stream.js";
import { decodeCost, parseLta, sliceFrame, unpackBits } from "./codec.js";
import { fitsVolume, onSlice, sliceGrid, sliceLta, slicePlan, volumeOf } from "./volume.js";

const clone = (x) => JSON.parse(JSON.stringify(x));

// The smallest and the largest LTA over the free cells the wave reached (LTA > 0): the
// heat map's ramp spans them, so it shows the distances at every tick (every reached
// cell's LTA grows by one every other tick: from 0 to the maximum, a field that ran long
// is near-uniform). [0, 0] when none is reached.
function ltaRange(lta, free) {
  let lo = Infinity;
  let hi = 0;
  for (let k = 0; k < lta.length; k++) {
    const v = lta[k];
    if (v > 0 && free[k]) {
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  return hi > 0 ? [lo, hi] : [0, 0];
}

// The box of the cells painted since the renderer last looked (so a stroke on a big map
// recomposes those cells only); take() hands it over and forgets it. Whatever changes the
// grid or the cost layer in place marks its cells here.
export class CellBox {
  constructor() {
    this.box = null;
  }

  mark(cells) {
    let box = this.box;
    for (const [r, c] of cells) {
      if (!box) box = this.box = { r0: r, c0: c, r1: r + 1, c1: c + 1 };
      box.r0 = Math.min(box.r0, r);
      box.c0 = Math.min(box.c0, c);
      box.r1 = Math.max(box.r1, r + 1);
      box.c1 = Math.max(box.c1, c + 1);
    }
  }

  take() {
    const box = this.box;
    this.box = null;
    return box;
  }
}

export class SessionState {
  constructor() {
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
    this.movers = null;
    this.robot = null;
    this.car = null; // the session's car (its JSON: pose, state, path, ...; null: none)
    this.closedReason = null; // why the server closed the session (its "closed" event)
    this.warnings = []; // the server's warnings about the session's field (contract C2)
    this.planCount = 0; // plans received so far (tests and the walk animation key on it)
    this.volume = null; // 3-D sessions: {depth, height, width, free} (see the top)
    this.z = 0;
    this.start3 = null;
    this.goal3 = null;
    this.goals3 = [];
    this.cells = new CellBox(); // what the renderer is to recompose
    this.shownParams = null;
    this.clearDerived();
  }

  // The session's start and goals, whatever slice is shown.
  get startCell() {
    return this.volume ? this.start3 : this.start;
  }

  get goalCell() {
    return this.volume ? this.goal3 : this.goal;
  }

  get goalCells() {
    return this.volume ? this.goals3 : this.goals;
  }

  // The number of cells of the whole map (every slice of a volume).
  get cellCount() {
    const v = this.volume;
    if (v) return v.depth * v.height * v.width;
    return this.grid ? this.grid.height * this.grid.width : 0;
  }

  onSlice(cell) {
    return onSlice(cell, this.z);
  }

  // A new session: nothing of the last one's shown.
  begin() {
    this.volume = null;
    this.z = null; // set from the summary: the start's slice, else 0
    return this.clearDerived();
  }

  // The waves, LTA and plan (derived from the field, gone when it restarts).
  clearDerived() {
    this.sta = null;
    this.lta = null;
    this.frame3 = null;
    this.lta3 = null;
    this.plan3 = null;
    this.ltaMin = 0; // the LTA's range over the reached cells shown (see ltaRange)
    this.ltaMax = 0;
    this.ltaTick = -1;
    this.plan = null;
    this.reachedTick = null;
    return ["sta", "lta", "plan"];
  }

  // The field back at tick 0 (a reset, a new grid or cost layer).
  restart() {
    const changed = this.clearDerived();
    this.tick = 0;
    this.activeCount = 0;
    this.startActive = false;
    return changed;
  }

  // ---- the server's session JSON ----
  // `full`: announce the params even when they look unchanged; `keepParams`: the page's own
  // newer params are on their way (the summary's would flash an older choice).
  applySummary(s, { full = false, keepParams = false } = {}) {
    const changed = [...this.applyGrid(s), ...this.applyMarkers(s), ...this.applyCost(s)];
    if (s.params && !keepParams) {
      const { defaults } = config();
      this.params = { ...clone(defaults), ...s.params, noise: { ...defaults.noise, ...s.params.noise } };
    }
    // metres a cell on a map with a frame (a ROS map), else null (the page speaks cells)
    if ("resolution" in s) this.resolution = s.resolution ?? null;
    if ("origin" in s) this.origin = s.origin ?? null; // [x, y] of the lower-left corner [m]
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
      changed.push("movers");
    }
    if ("robot" in s) {
      this.robot = s.robot ? { cell: s.robot.cell, state: s.robot.state, step: s.robot.steps } : null;
      changed.push("robot");
    }
    if ("car" in s && (s.car || this.car)) { // no car before nor now: nothing to redraw
      this.car = s.car ?? null;
      changed.push("car");
    }
    if (Array.isArray(s.warnings)) {
      this.warnings = s.warnings;
      changed.push("warnings");
    }
    // "params" only when they changed (every paint's edit event carries them: showing them
    // again rewrites the controls, which the browser lays out and repaints)
    const params = JSON.stringify(this.params);
    if (full || params !== this.shownParams) changed.push("params");
    this.shownParams = params;
    changed.push("markers", "status");
    return changed;
  }

  applyGrid(s) {
    const volume = volumeOf(s.grid, unpackBits);
    if (volume) {
      this.volume = volume;
      this.unknown = null; // (imported unknown cells are 2-D maps')
      if (this.z == null) this.z = Array.isArray(s.start) ? s.start[0] : 0;
      this.z = Math.max(0, Math.min(volume.depth - 1, this.z));
      this.grid = sliceGrid(volume, this.z);
      return ["volume", "grid"];
    }
    if (s.grid && s.grid.rows) {
      this.volume = null;
      this.grid = Grid.fromRows(s.grid.rows);
      // the cells the imported map left unknown (1 = unknown), drawn apart from walls
      const u = s.unknown;
      const n = this.grid.height * this.grid.width;
      this.unknown = u && typeof u.packed === "string" ? unpackBits(u.packed, n) : null;
      return ["volume", "grid"];
    }
    return [];
  }

  applyMarkers(s) {
    const goals = Array.isArray(s.goals) ? s.goals : "goal" in s ? (s.goal ? [s.goal] : []) : null;
    if (this.volume) {
      if ("start" in s) this.start3 = s.start;
      if ("goal" in s) this.goal3 = s.goal;
      if (goals) this.goals3 = goals;
      this.projectMarkers();
    } else {
      if ("start" in s) this.start = s.start;
      if ("goal" in s) this.goal = s.goal;
      if (goals) this.goals = goals;
    }
    return [];
  }

  applyCost(s) {
    if ("cost" in s && this.grid && !this.volume) {
      this.cost = decodeCost(s.cost, this.grid.height, this.grid.width);
      return ["cost"];
    }
    if ((s.has_cost === false || this.volume) && this.cost) {
      this.cost = null;
      return ["cost"];
    }
    return [];
  }

  // ---- 3-D sessions: the slice shown ----
  projectMarkers() {
    this.start = this.onSlice(this.start3);
    this.goal = this.onSlice(this.goal3);
    this.goals = this.goals3.map((g) => this.onSlice(g)).filter(Boolean);
  }

  setSlice(z) {
    if (!this.volume) return [];
    this.z = Math.max(0, Math.min(this.volume.depth - 1, Math.round(z)));
    this.grid = sliceGrid(this.volume, this.z);
    this.projectMarkers();
    this.sta = this.frame3 ? sliceFrame(this.frame3, this.z) : null;
    this.showLta(sliceLta(this.lta3, this.volume, this.z));
    this.plan = slicePlan(this.plan3, this.z);
    return ["volume", "grid", "markers", "sta", "lta", "plan"];
  }

  // ---- the field ----
  // A frame from the websocket (STA1 or STA3); [] when it is not this map's.
  applyFrame(frame) {
    const v = this.volume;
    let k = null;
    if (frame.depth !== undefined) {
      if (!fitsVolume(frame, v)) return [];
      this.frame3 = frame;
      this.sta = sliceFrame(frame, this.z);
      frame.count ??= countActive(frame.bits, v.depth * v.height * v.width);
      if (this.start3) k = (this.start3[0] * v.height + this.start3[1]) * v.width + this.start3[2];
    } else {
      const g = this.grid;
      if (v || !g || frame.height !== g.height || frame.width !== g.width) return [];
      this.sta = frame;
      frame.count ??= countActive(frame.bits, frame.height * frame.width); // deltas: from the words
      if (this.start) k = this.start[0] * frame.width + this.start[1];
    }
    this.tick = frame.tick;
    this.activeCount = frame.count;
    if (k !== null) {
      this.startActive = ((frame.bits[k >> 3] >> (k & 7)) & 1) === 1;
      // after an edit the start counts once the field is the new map's again (the
      // server's `reached` event says when): an old wave passing it is not the new one
      if (this.startActive && this.reachedTick == null && this.settled !== false) {
        this.reachedTick = frame.tick;
      }
    }
    return ["sta", "status"];
  }

  // The LTA (the endpoint's body, or a plan's `lta`): false when it is not this map's.
  setLta(data, tick = undefined) {
    if (!this.grid) return false;
    if (this.volume) {
      if (!Array.isArray(data) || data.length !== this.volume.depth) return false;
      this.lta3 = data;
      this.showLta(sliceLta(data, this.volume, this.z));
    } else {
      const lta = parseLta({ lta: data }, this.grid.height, this.grid.width);
      if (!lta) return false;
      this.showLta(lta);
    }
    if (tick !== undefined) this.ltaTick = tick;
    return true;
  }

  // The LTA of the map shown (a 3-D session: its slice), and its range there.
  showLta(lta) {
    this.lta = lta;
    [this.ltaMin, this.ltaMax] = lta ? ltaRange(lta, this.grid.free) : [0, 0];
  }

  setPlan(result) {
    const { type: _type, ...plan } = result;
    if (this.volume) {
      this.plan3 = plan;
      this.plan = slicePlan(plan, this.z);
    } else {
      this.plan = plan;
    }
    this.planCount++;
    return plan;
  }

  // ---- edits ----
  // Cells painted elsewhere (a websocket paint event): walls, free or a cost (a number).
  applyPaint(cells, kind) {
    const costPaint = typeof kind === "number";
    if (this.volume) {
      if (costPaint) return []; // the page shows no cost layer in 3-D
      const { height, width, free } = this.volume;
      for (const [z, r, c] of cells) {
        free[(z * height + r) * width + c] = kind ? 0 : 1;
        if (z === this.z) this.grid.set(r, c, !kind);
      }
      this.cells.mark([[0, 0], [this.grid.height - 1, this.grid.width - 1]]); // all of it
      return ["grid"];
    }
    if (costPaint) {
      this.cost ??= new Float32Array(this.grid.height * this.grid.width).fill(1);
      for (const [r, c] of cells) this.cost[r * this.grid.width + c] = kind;
      this.cells.mark(cells);
      return ["cost"];
    }
    for (const [r, c] of cells) this.grid.set(r, c, !kind);
    if (this.unknown) for (const [r, c] of cells) this.unknown[r * this.grid.width + c] = 0; // known now
    this.cells.mark(cells);
    return ["grid"];
  }

  // The page's own wall / erase stroke on the slice shown: the cells it changed (the
  // start and goals stay free), as the server takes them ([z, r, c] in 3-D).
  paint(cells, obstacle) {
    const marked = (cell) => sameCell(cell, this.start) || this.goals.some((g) => sameCell(cell, g));
    const changed = cells.filter(([r, c]) => !(obstacle && marked([r, c])) && this.grid.isFree(r, c) === obstacle);
    for (const [r, c] of changed) this.grid.set(r, c, !obstacle);
    this.cells.mark(changed);
    if (!this.volume) return changed;
    const { height, width, free } = this.volume;
    const z = this.z;
    for (const [r, c] of changed) free[(z * height + r) * width + c] = obstacle ? 0 : 1;
    return changed.map(([r, c]) => [z, r, c]);
  }

  // The page's own Cost brush stroke (2-D): the cells it changed.
  paintCost(cells, value) {
    const w = this.grid.width;
    const layer = this.cost || new Float32Array(this.grid.height * w).fill(1);
    const changed = cells.filter(([r, c]) => this.grid.inside(r, c) && layer[r * w + c] !== value);
    for (const [r, c] of changed) layer[r * w + c] = value;
    if (changed.length) this.cost = layer;
    this.cells.mark(changed);
    return changed;
  }
}
