// What the server's websocket events mean for the page's copy of the session: each event
// type's handler updates the state and announces what changed (see the model's "change"
// events). Frames go to SessionState.applyFrame.

export class EventFollower {
  constructor(model) {
    this.model = model;
    this.handlers = {
      status: (e) => this.onStatus(e),
      reset: (e) => this.onReset(e),
      edit: (e) => this.onEdit(e), // a paint or goal move the running field follows: the tick goes on
      robot: (e) => {
        model.state.robot = { cell: e.cell, state: e.state, step: e.step };
        model.emit("robot");
      },
      // the whole car (set, planning, replanned; null: cleared or dropped) or a tick's step
      car: (e) => {
        const s = model.state;
        if (e.reason !== "step") s.car = e.car ?? null;
        else if (s.car) {
          const { pose, index, reverse, state, steps } = e;
          s.car = { ...s.car, pose, index, reverse, state, steps };
        } else return;
        model.emit("car");
      },
      movers: (e) => {
        model.state.movers = Array.isArray(e.movers) ? e.movers : [];
        model.emit("movers");
      },
      reached: (e) => this.onReached(e),
      path: (e) => {
        if (!model.planInFlight) model.setPlan(e);
      },
      error: (e) => model.onError(e.detail || "the server reported an error"),
      closed: (e) => { // deleted, evicted after being idle, or the server stopping (contract C3)
        model.wire.close();
        model.state.closedReason = e.reason || "closed";
        model.emit("closed");
      },
    };
  }

  handle(e) {
    this.handlers[e.type]?.(e);
  }

  onStatus(e) {
    const s = this.model.state;
    if (typeof e.tick === "number") s.tick = e.tick;
    if (typeof e.active_count === "number") s.activeCount = e.active_count;
    if ("playing" in e) {
      const stopped = s.playing && !e.playing;
      s.playing = !!e.playing;
      if (stopped) this.model.scheduleLta(0);
    }
    if (typeof e.fps === "number") s.fps = e.fps;
    if ("viewers" in e) s.viewers = e.viewers;
    if ("start_active" in e) s.startActive = !!e.start_active;
    this.model.emit("status");
  }

  onReached(e) {
    const m = this.model;
    if (m.state.reachedTick == null) m.state.reachedTick = e.tick;
    m.state.settled = true; // the server notes the start only in a settled field
    if (m.state.playing && m.stopAtStart) m.pause();
    m.emit("status");
    m.scheduleLta(0);
  }

  // Cells painted elsewhere (not the echo of the page's own paint) into the state.
  applyPaint(e) {
    const m = this.model;
    if (e.reason !== "paint" || !Array.isArray(e.cells) || !m.state.grid) return;
    const kind = typeof e.cost === "number" ? e.cost : e.obstacle;
    if (!m.wire.paintSync.takeEcho(e.cells, kind)) m.publish(m.state.applyPaint(e.cells, kind));
  }

  // The rest of the session the event carries (its grid comes on its own: see below).
  applySession(e) {
    if (e.session) this.model.applySummary({ ...e.session, grid: undefined });
  }

  onEdit(e) {
    const m = this.model;
    m.state.plan = null;
    this.applyPaint(e);
    this.applySession(e);
    // a big paint, or a new cost layer (PATCH cost, inflate) from elsewhere, comes with the
    // full session only
    const needsGrid = (e.reason === "paint" && !Array.isArray(e.cells)) ||
      (e.reason === "cost" && m.costPatches === 0);
    if (needsGrid) m.refresh().catch((err) => m.onError(err.message));
    m.publish(["plan", "status"]);
    if (m.state.tick > 0) m.scheduleLta(60); // at tick 0 there is no LTA yet (as onFrame)
  }

  onReset(e) {
    const m = this.model;
    m.publish(m.state.restart());
    this.applyPaint(e);
    this.applySession(e);
    // a new layer (PATCH cost, inflate) or grid comes with the full session only
    const needsGrid = (e.reason === "grid" && m.gridPatches === 0) ||
      (e.reason === "cost" && m.costPatches === 0) ||
      (e.reason === "paint" && !Array.isArray(e.cells));
    if (needsGrid) m.refresh().catch((err) => m.onError(err.message));
    m.emit("status");
  }
}
