// A fleet run live on a server session of its own: the page's grid becomes a session, its
// agents the session's fleet (PUT /api/sessions/{id}/fleet), and the session plays; the
// websocket's `fleet` events move the agents (a step a tick) and bring the new plan after
// a paint (the fleet replans from where its agents stand). Stopping deletes the session.

import { api } from "./api.js";

export class LiveFleet {
  // onFleet(fleet, reason): the whole fleet (null when the server dropped it);
  // onStep(fleet): the agents moved one step.
  constructor({ onFleet, onStep }) {
    this.onFleet = onFleet;
    this.onStep = onStep;
    this.id = null;
    this.ws = null;
    this.fleet = null;
  }

  async start(rows, agents, solver, fps) {
    const session = await api.createSession({ grid: { rows } });
    this.id = session.id;
    try {
      const out = await api.putFleet(this.id, { agents, solver });
      this.fleet = out.fleet;
    } catch (err) {
      await this.stop();
      throw err;
    }
    const scheme = location.protocol === "https:" ? "wss" : "ws";
    const ws = new WebSocket(`${scheme}://${location.host}/api/sessions/${this.id}/stream`);
    ws.binaryType = "arraybuffer";
    ws.addEventListener("message", (message) => {
      if (ws !== this.ws || typeof message.data !== "string") return; // frames: no field shown
      const event = JSON.parse(message.data);
      if (event.type === "fleet") this.event(event);
    });
    this.ws = ws;
    await new Promise((resolve, reject) => {
      ws.addEventListener("open", resolve, { once: true });
      ws.addEventListener("error", () => reject(new Error("the session's stream did not open")), { once: true });
    });
    await api.play(this.id, fps);
    return this.fleet;
  }

  event(event) {
    if (event.reason === "step") {
      if (!this.fleet) return;
      this.fleet = { ...this.fleet, cells: event.cells, step: event.step, steps: event.steps, state: event.state };
      this.onStep(this.fleet);
      return;
    }
    this.fleet = event.fleet;
    this.onFleet(this.fleet, event.reason);
  }

  // Paint one cell on the session (a wall or free): the answer's fleet, replanned.
  async paint(cell, wall) {
    const out = await api.paint(this.id, { cells: [cell], obstacle: wall });
    return out.fleet;
  }

  async stop() {
    const id = this.id;
    this.id = null;
    if (this.ws) {
      const ws = this.ws;
      this.ws = null; // its messages are ignored from now on
      ws.close();
    }
    if (id) await api.deleteSession(id).catch(() => null);
  }
}
