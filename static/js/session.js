// The page's session: one server session seen through four parts with one job each, the
// state as a value (session/state.js), the line to the server (session/wire.js: REST, the
// websocket, paint and PATCH queues), the LTA feed (session/lta.js) and what the server's
// events mean (session/follow.js). The model runs the user's commands through them and
// announces every change with a "change" event whose detail says what changed ("grid",
// "cost", "markers", "params", "status", "sta", "lta", "plan", "volume", "movers", "robot",
// "car", "warnings", "session" (another session attached), "closed", "stream-open",
// "stream-closed"). The state's fields read through
// the model (model.grid, model.plan, ...) and are changed only by the model's parts.

import { api } from "./api.js";
import { sameCell } from "./grid.js";
import { EventFollower } from "./session/follow.js";
import { LtaFeed } from "./session/lta.js";
import { SessionState } from "./session/state.js";
import { SessionWire } from "./session/wire.js";

// The state's fields, read-only through the model.
const STATE_FIELDS = [
  "grid", "start", "goal", "goals", "cost", "params", "tick", "activeCount", "startActive",
  "reachedTick", "settled", "playing", "fps", "viewers", "sta", "lta", "ltaMin", "ltaMax", "ltaTick",
  "plan", "warnings", "planCount", "movers", "robot", "car", "volume", "z", "start3", "goal3",
  "goals3", "frame3", "lta3", "plan3", "closedReason", "startCell", "goalCell", "goalCells",
  "resolution", "origin", "unknown",
];

export class SessionModel extends EventTarget {
  constructor() {
    super();
    this.state = new SessionState();
    this.wire = new SessionWire(async (err) => {
      this.onError(err.message);
      await this.refresh().catch(() => {});
    });
    this.ltaFeed = new LtaFeed(this.state, this.wire, (what) => this.emit(what), (...a) => this.onError(...a));
    this.follower = new EventFollower(this);
    this.planInFlight = false;
    this.gridPatches = 0; // our own grid PATCHes in flight (their reset needs no re-fetch)
    this.costPatches = 0; // our own cost layer changes in flight (likewise)
    this.stopAtStart = true; // the paper's stop rule while playing
    this.onError = () => {};
    this.wire.addEventListener("frame", (e) => this.onFrame(e.detail));
    this.wire.addEventListener("message", (e) => this.follower.handle(e.detail));
    this.wire.addEventListener("stream", (e) => {
      if (e.detail === "reopened") this.refresh().catch(() => {});
      this.emit(`stream-${e.detail === "reopened" ? "open" : e.detail}`);
    });
  }

  get id() {
    return this.wire.id;
  }

  get paintSync() {
    return this.wire.paintSync;
  }

  get patchesPending() {
    return this.wire.patchesPending;
  }

  get stream() {
    return this.wire.stream;
  }

  emit(what) {
    this.dispatchEvent(new CustomEvent("change", { detail: what }));
  }

  publish(changes) {
    for (const what of changes) this.emit(what);
  }

  onSlice(cell) {
    return this.state.onSlice(cell);
  }

  // Show slice z of a 3-D session.
  setSlice(z) {
    this.publish(this.state.setSlice(z));
  }

  takeCells() {
    return this.state.cells.take();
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
    this.wire.close();
    this.publish(this.state.begin()); // the last session's waves, LTA and plan are not this one's
    this.wire.attach(summary.id);
    this.applySummary(summary, { full: true });
    this.emit("session");
  }

  applySummary(s, { full = false } = {}) {
    this.publish(this.state.applySummary(s, { full, keepParams: this.wire.patchesPending > 0 }));
  }

  async refresh() {
    this.applySummary(await this.wire.fetchFresh(), { full: true });
  }

  onFrame(frame) {
    const changed = this.state.applyFrame(frame);
    if (!changed.length) return;
    this.publish(changed);
    if (this.state.tick > 0) this.scheduleLta(this.state.playing ? 500 : 60);
  }

  scheduleLta(delay) {
    this.ltaFeed.schedule(delay);
  }

  // ---- editing ----
  paint(cells, obstacle) {
    if (!this.state.grid) return;
    const changed = this.state.paint(cells, obstacle);
    if (!changed.length) return;
    this.emit("grid");
    this.wire.paintSync.push(changed, obstacle);
  }

  // The Cost brush: ``value`` (>= 1; 1 = plain ground) into the cost layer; walls stay walls.
  paintCost(cells, value) {
    if (!this.state.grid) return;
    if (this.state.volume) {
      this.onError("the Cost brush paints 2-D sessions; a 3-D session's costs go through the API", "info");
      return;
    }
    const changed = this.state.paintCost(cells, value);
    if (!changed.length) return;
    this.emit("cost");
    this.wire.paintSync.push(changed, value);
  }

  // Our own cost layer change: its reset event needs no re-fetch.
  async changingCost(fn) {
    this.costPatches++;
    try {
      return await fn();
    } finally {
      this.costPatches--;
    }
  }

  // The obstacles' inflation as the cost layer (server: nav2's formula).
  inflate(body) {
    return this.changingCost(async () => {
      const s = await this.wire.act((id) => api.inflate(id, body));
      this.applySummary(s, { full: true });
      return s;
    });
  }

  clearCost() {
    return this.changingCost(() => this.patch({ cost: null }));
  }

  async setMovers(movers) {
    const s = await this.wire.act((id) => api.movers(id, { movers, period: 4 }));
    this.applySummary({ ...s, grid: undefined });
    return s;
  }

  flushPaint() {
    return this.wire.flushPaint();
  }

  // Changes go to the server one after another. While changes wait, the page keeps showing
  // its own newest params: an older change's answer, or the viewers' event it caused,
  // would flash the older choice over them.
  patch(body) {
    return this.wire.patch(body, async ({ summary, error, latest }) => {
      if (error) {
        this.onError(error.message);
        // The server keeps its old state; make the page show it again.
        if (latest) await this.refresh().catch(() => {});
        return null;
      }
      if (summary && typeof summary === "object" && latest) this.applySummary(summary, { full: true });
      return summary;
    });
  }

  setStart(cell) {
    return this.patch({ start: this.state.volume && cell ? [this.state.z, ...cell] : cell });
  }

  setGoal(cell) {
    return this.patch({ goal: this.state.volume && cell ? [this.state.z, ...cell] : cell });
  }

  // Several goals: one disturbance each, the robot goes to the cheapest.
  setGoals(goals) {
    const s = this.state;
    if (s.volume) {
      // the goals on slice z as given, those on the other slices kept
      goals = [...s.goals3.filter((g) => g[0] !== s.z), ...goals.map((g) => [s.z, ...g])];
    }
    if (!goals.length) return this.patch({ goal: null });
    return this.patch({ goal: goals.length === 1 ? goals[0] : goals });
  }

  // Shift-click with the Goal tool: a goal more (or one fewer, on an existing goal).
  toggleGoal(cell) {
    const goals = this.state.goals;
    const at = goals.findIndex((g) => sameCell(g, cell));
    if (at < 0) return this.setGoals([...goals, cell]);
    if (goals.length === 1) return Promise.resolve(null);
    return this.setGoals(goals.filter((_, i) => i !== at));
  }

  // Only the changed keys travel (the server merges them, noise key by key), so two quick
  // edits never undo each other.
  setParams(partial) {
    const p = this.state.params;
    for (const [k, v] of Object.entries(partial)) {
      if (k === "noise") p.noise = { ...p.noise, ...v };
      else p[k] = JSON.parse(JSON.stringify(v));
    }
    return this.patch({ params: partial });
  }

  // A library map in place of the session's (PATCH map: grid, markers, costs, frame and
  // unknown cells all come from the library).
  async loadMap(name) {
    this.state.plan = null;
    this.gridPatches++;
    try {
      return await this.patch({ map: name });
    } finally {
      this.gridPatches--;
    }
  }

  async setGrid(grid, extra = {}) {
    this.state.grid = grid;
    this.state.unknown = null; // a grid the user made knows every cell
    this.publish(this.state.clearDerived());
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
    this.state.playing = true;
    this.emit("status");
    this.wire.send({ type: "play", fps });
  }

  pause() {
    this.state.playing = false;
    this.emit("status");
    this.wire.send({ type: "pause" });
  }

  setFps(fps) {
    this.state.fps = fps;
    if (this.state.playing) this.wire.send({ type: "play", fps });
  }

  async step(ticks = 1) {
    const s = await this.wire.act((id) => api.step(id, ticks));
    if (s && typeof s === "object" && "tick" in s) this.applySummary(s);
    this.scheduleLta(30);
  }

  async reset() {
    const s = await this.wire.act((id) => api.reset(id));
    this.publish(this.state.clearDerived());
    if (s && typeof s === "object" && "tick" in s) this.applySummary(s);
  }

  async run() {
    const s = await this.wire.act((id) => api.run(id));
    if (s && typeof s === "object" && "tick" in s) this.applySummary({ ...s, grid: undefined });
    this.scheduleLta(0);
    return s;
  }

  async planPath() {
    await this.flushPaint();
    this.planInFlight = true; // (its own path event is not another plan)
    try {
      const result = await api.path(this.id);
      this.setPlan(result);
      return result;
    } finally {
      this.planInFlight = false;
    }
  }

  // The page forgets the plan it shows (Clear path); the session's own stays.
  clearPlan() {
    this.state.plan = null;
    this.state.plan3 = null;
    this.emit("plan");
  }

  setPlan(result) {
    const plan = this.state.setPlan(result);
    if (plan.lta) {
      if (this.state.setLta(plan.lta)) this.emit("lta");
    } else {
      this.scheduleLta(0);
    }
    this.emit("plan");
  }

  // The session's robot: walk it (from the start unless placed) or stop it.
  robotAction(body) {
    return this.wire.act((id) => api.robot(id, body));
  }
}

for (const key of STATE_FIELDS) {
  Object.defineProperty(SessionModel.prototype, key, {
    get() {
      return this.state[key];
    },
  });
}
