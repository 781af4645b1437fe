// The LTA heat map's feed: fetches GET /api/sessions/{id}/lta a little after the field
// moved (at most one fetch waiting), into the session state, and announces "lta".

import { api } from "../api.js";

export const MAX_LTA_CELLS = 1024 * 1024;

export class LtaFeed {
  // state: the SessionState; wire: the SessionWire; publish(what): announce a change;
  // note(text, kind): tell the user something.
  constructor(state, wire, publish, note) {
    this.state = state;
    this.wire = wire;
    this.publish = publish;
    this.note = note;
    this.timer = null;
    this.skippedNoted = false;
  }

  // Fetch the LTA after `delay` ms (unless a fetch waits already).
  schedule(delay) {
    if (this.timer || !this.state.grid) return;
    // The LTA travels as JSON; past ~1 M cells fetching it on every pause costs more than
    // it shows, so big maps show the waves only.
    if (this.state.cellCount > MAX_LTA_CELLS) {
      if (!this.skippedNoted) {
        this.note(`the LTA heat map is shown for maps up to ${MAX_LTA_CELLS.toLocaleString("en")} cells; ` +
          "this one shows the waves only", "info");
      }
      this.skippedNoted = true;
      return;
    }
    this.timer = setTimeout(() => {
      this.timer = null;
      this.fetch().catch(() => {});
    }, delay);
  }

  async fetch() {
    const s = this.state;
    const id = this.wire.id;
    if (!id || !s.grid) return;
    const { height, width } = s.grid;
    const body = await api.lta(id);
    // a session or map that changed while the GET was under way: not this LTA's
    if (id !== this.wire.id || !s.grid || s.grid.height !== height || s.grid.width !== width) return;
    const data = body && typeof body === "object" && !Array.isArray(body) ? body.lta ?? body.values : body;
    const tick = typeof body?.tick === "number" ? body.tick : s.tick;
    if (s.setLta(data, tick)) this.publish("lta");
  }
}
