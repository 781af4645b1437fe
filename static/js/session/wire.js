// One session's line to the server: its REST calls that change it, the websocket (frames
// and events, announced as "frame", "message" and "stream" events), the painted cells on
// their way (PaintSync) and the PATCHes, sent one after another. It holds no session
// state: the model decides what an answer or an event means.

import { api } from "../api.js";
import { PaintSync } from "../paintsync.js";
import { Stream } from "../stream.js";

const announce = (target, type, detail) => target.dispatchEvent(new CustomEvent(type, { detail }));

export class SessionWire extends EventTarget {
  // onPaintFailure(err): after the server refused painted cells.
  constructor(onPaintFailure) {
    super();
    this.id = null;
    this.stream = null;
    this.paintSync = new PaintSync(() => this.id, onPaintFailure);
    this.eventSeq = 0; // websocket messages received (to spot stale REST answers)
    this.patchesPending = 0;
    this.patchSeq = 0;
    this.patchChain = Promise.resolve();
  }

  // Follow session `id` (dropping the last one's stream and queued paint).
  attach(id) {
    this.stream?.close();
    this.paintSync.clear();
    this.id = id;
    let opened = false;
    this.stream = new Stream(id, {
      onFrame: (f) => {
        this.eventSeq++;
        announce(this, "frame", f);
      },
      onEvent: (e) => {
        this.eventSeq++;
        announce(this, "message", e);
      },
      onState: (s) => {
        // "reopened": after a dropped connection the page may have missed edits
        announce(this, "stream", s === "open" && opened ? "reopened" : s);
        if (s === "open") opened = true;
      },
    });
  }

  close() {
    this.stream?.close();
  }

  send(command) {
    this.stream?.send(command);
  }

  get frames() {
    return this.stream ? this.stream.frames : 0;
  }

  get frameBytes() {
    return this.stream ? this.stream.frameBytes : 0;
  }

  flushPaint() {
    return this.paintSync.flush();
  }

  // The session JSON; a frame or event that came in while the GET was under way is newer
  // than its tick, so the tick's fields are dropped then.
  async fetchFresh() {
    const seq = this.eventSeq;
    const s = await api.getSession(this.id);
    if (this.eventSeq !== seq) {
      delete s.tick;
      delete s.active_count;
      delete s.start_active;
    }
    return s;
  }

  // PATCH `body` after every change sent before it (two PATCHes in flight could be applied
  // in either order); `answer({ summary, error, latest })` runs in turn, `latest` telling
  // whether no newer change is queued. Resolves to what `answer` returns.
  patch(body, answer) {
    const seq = ++this.patchSeq;
    this.patchesPending++;
    const run = async () => {
      let summary = null;
      let error = null;
      try {
        await this.flushPaint();
        summary = await api.patchSession(this.id, body);
      } catch (err) {
        error = err;
      }
      this.patchesPending--;
      return answer({ summary, error, latest: seq === this.patchSeq });
    };
    const done = this.patchChain.then(run);
    this.patchChain = done.catch(() => {});
    return done;
  }

  // A REST action on the session once the painted cells are in: `call(id)`.
  async act(call) {
    await this.flushPaint();
    return call(this.id);
  }
}
