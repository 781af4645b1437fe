// A fleet run live on a server session of its own (common/live.js): the page's grid becomes
// a session, its agents the session's fleet (PUT /api/sessions/{id}/fleet), and the session
// plays; the websocket's `fleet` events move the agents (a step a tick) and bring the new
// plan after a paint (the fleet replans from where its agents stand). Stopping deletes the
// session.

import { LiveSession } from "../common/live.js";
import { api } from "./api.js";

export class LiveFleet extends LiveSession {
  // onFleet(fleet, reason): the whole fleet (null when the server dropped it);
  // onStep(fleet): the agents moved one step.
  constructor({ onFleet, onStep }) {
    super("fleet", { onWhole: onFleet, onStep });
  }

  get fleet() {
    return this.current;
  }

  start(rows, agents, solver, fps) {
    return super.start({ grid: { rows } }, (id) => api.putFleet(id, { agents, solver }), fps);
  }
}
