// A page's problem run live on a server session (the fleet page's fleet, the car page's
// car): the page's grid becomes a session of its own (start), or the thing goes on a session
// that exists (attach); the thing is put on it (`put(id)`: PUT /api/sessions/{id}/fleet or
// /car, answering the session's JSON), and the session plays; the websocket's events of that
// thing's type (`kind`: "fleet" or "car") bring it whole (set, replanned, dropped: null) or a
// tick's step, whose fields are merged into the whole one. Stopping deletes a session of its
// own, and takes the thing off a session it attached to (DELETE /api/sessions/{id}/kind).

import { request } from "../api.js";

const enc = encodeURIComponent;
const NOT_MERGED = new Set(["type", "reason", "tick"]);

export class LiveSession {
  // kind: the event type and the session JSON's key; onWhole(thing, reason): the whole
  // thing (null when the server dropped it); onStep(thing): it moved one step.
  constructor(kind, { onWhole, onStep }) {
    this.kind = kind;
    this.onWhole = onWhole;
    this.onStep = onStep;
    this.id = null;
    this.owned = false; // the session is this run's own (stop deletes it)
    this.ws = null;
    this.current = null;
  }

  // sessionBody: POST /api/sessions's body; put(id): the session JSON once the thing is on it.
  async start(sessionBody, put, fps) {
    const session = await request("POST", "/api/sessions", { json: sessionBody });
    this.id = session.id;
    this.owned = true;
    return this.run(put, fps);
  }

  // On session `id`, which exists (and stays when the run stops).
  attach(id, put, fps) {
    this.id = id;
    this.owned = false;
    return this.run(put, fps);
  }

  async run(put, fps) {
    try {
      const out = await put(this.id);
      this.current = out[this.kind];
    } catch (err) {
      await this.stop();
      throw err;
    }
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const ws = new WebSocket(`${scheme}://${location.host}/api/sessions/${enc(this.id)}/stream`);
    ws.binaryType = "arraybuffer";
    ws.addEventListener("message", (message) => {
      if (ws !== this.ws || typeof message.data !== "string") return; // frames: no field shown
      const event = JSON.parse(message.data);
      if (event.type === this.kind) this.event(event);
    });
    this.ws = ws;
    await new Promise((resolve, reject) => {
      ws.addEventListener("open", resolve, { once: true });
      ws.addEventListener("error", () => reject(new Error("the session's stream did not open")), { once: true });
    });
    await request("POST", `/api/sessions/${enc(this.id)}/play`, { json: { fps } });
    return this.current;
  }

  event(event) {
    if (event.reason === "step") {
      if (!this.current) return;
      const step = Object.fromEntries(Object.entries(event).filter(([k]) => !NOT_MERGED.has(k)));
      this.current = { ...this.current, ...step };
      this.onStep(this.current);
      return;
    }
    this.current = event[this.kind];
    this.onWhole(this.current, event.reason);
  }

  // Paint one cell on the session (a wall or free): the thing in the answer, replanned.
  async paint(cell, wall) {
    const out = await request("POST", `/api/sessions/${enc(this.id)}/paint`, {
      json: { cells: [cell], obstacle: wall },
    });
    return out[this.kind];
  }

  async stop() {
    const id = this.id;
    this.id = null;
    if (this.ws) {
      const ws = this.ws;
      this.ws = null; // its messages are ignored from now on
      ws.close();
    }
    if (!id) return;
    const path = this.owned ? `/api/sessions/${enc(id)}` : `/api/sessions/${enc(id)}/${this.kind}`;
    await request("DELETE", path).catch(() => null);
  }
}
