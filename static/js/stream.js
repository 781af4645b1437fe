// Websocket client for /api/sessions/{id}/stream: binary STA frames and JSON events.
//
// Frame layout (docs/design.md §7.3): 12-byte little-endian header struct "<4sIHH" =
// b"STA1", tick (uint32), height (uint16), width (uint16); then the active cells as
// np.packbits(active.ravel(), bitorder="little"): cell k is bit (k & 7) of byte k >> 3.
// The page opens the stream with ?frames=delta: after the first full frame most arrive as
// STD1 deltas (server/wire.py): 16-byte header "<4sIBxxxI" = b"STD1", tick, base (1 = the
// previous frame received, 2 = the one before; its shape too), count; then count uint32
// word indices and count uint32 XOR masks over the base's bits as little-endian words.

// A 3-D session's frames (docs/design.md §7.3): 14-byte header "<4sIHHH" = b"STA3", tick, depth,
// height, width, then the (depth, height, width) cells packed the same way (deltas too).

const MAGIC = [0x53, 0x54, 0x41, 0x31]; // "STA1"
const MAGIC3 = [0x53, 0x54, 0x41, 0x33]; // "STA3"
const DELTA = [0x53, 0x54, 0x44, 0x31]; // "STD1"

function hasMagic(view, magic) {
  for (let i = 0; i < 4; i++) if (view.getUint8(i) !== magic[i]) return false;
  return true;
}

let serial = 0; // numbers every frame decoded (delta frames name their base by it)

// A delta frame on top of `recent` (the frames decoded so far, oldest first).
export function decodeDelta(buffer, recent) {
  const view = new DataView(buffer);
  if (buffer.byteLength < 16 || !hasMagic(view, DELTA)) throw new Error("not an STD1 frame");
  const tick = view.getUint32(4, true);
  const back = view.getUint8(8);
  const count = view.getUint32(12, true);
  if (buffer.byteLength !== 16 + 8 * count) {
    throw new Error(`STD1 frame of ${buffer.byteLength} bytes does not hold ${count} words`);
  }
  const base = recent[recent.length - back];
  if (!base || back < 1) throw new Error(`STD1 frame refers to frame -${back}, not received`);
  const words = Math.ceil(base.bits.length / 4);
  const out = new Uint8Array(words * 4);
  out.set(base.bits);
  const w = new Uint32Array(out.buffer);
  const index = new Uint32Array(buffer.slice(16, 16 + 4 * count));
  const mask = new Uint32Array(buffer.slice(16 + 4 * count));
  for (let i = 0; i < count; i++) {
    if (index[i] >= words) throw new Error("STD1 word index past the frame");
    w[index[i]] ^= mask[i];
  }
  const bits = out.subarray(0, base.bits.length);
  const shape = base.depth === undefined ? {} : { depth: base.depth }; // an STA3 base
  // changed: the words that differ from the base frame (by its serial number: the renderer
  // diffs no further; a reference would chain every frame to the ones before)
  const frame = { tick, ...shape, height: base.height, width: base.width, bits };
  frame.seq = ++serial;
  frame.changed = { base: base.seq, words: index };
  if (typeof base.count === "number") {
    // the active count from the changed words alone (no pass over a 2 MiB frame)
    let active = base.count;
    for (let i = 0; i < count; i++) active += pop32(w[index[i]]) - pop32(w[index[i]] ^ mask[i]);
    frame.count = active;
  }
  return frame;
}

// set bits of a 32-bit word
function pop32(v) {
  v -= (v >>> 1) & 0x55555555;
  v = (v & 0x33333333) + ((v >>> 2) & 0x33333333);
  return (((v + (v >>> 4)) & 0x0f0f0f0f) * 0x01010101) >>> 24;
}

function decodeFrame3(buffer, view) {
  if (buffer.byteLength < 14) throw new Error(`STA3 frame too short (${buffer.byteLength} bytes)`);
  const tick = view.getUint32(4, true);
  const depth = view.getUint16(8, true);
  const height = view.getUint16(10, true);
  const width = view.getUint16(12, true);
  const bits = new Uint8Array(buffer, 14);
  const need = Math.ceil((depth * height * width) / 8);
  if (bits.length < need) {
    throw new Error(`STA3 frame has ${bits.length} bytes of cells, ${depth}x${height}x${width} needs ${need}`);
  }
  return { tick, depth, height, width, bits, seq: ++serial };
}

export function decodeFrame(buffer) {
  const view = new DataView(buffer);
  if (buffer.byteLength < 12) throw new Error(`STA frame too short (${buffer.byteLength} bytes)`);
  if (hasMagic(view, MAGIC3)) return decodeFrame3(buffer, view);
  if (!hasMagic(view, MAGIC)) throw new Error("STA frame does not start with STA1");
  const tick = view.getUint32(4, true);
  const height = view.getUint16(8, true);
  const width = view.getUint16(10, true);
  const bits = new Uint8Array(buffer, 12);
  const need = Math.ceil((height * width) / 8);
  if (bits.length < need) {
    throw new Error(`STA frame has ${bits.length} bytes of cells, ${height}x${width} needs ${need}`);
  }
  return { tick, height, width, bits: bits.subarray(0, need), seq: ++serial };
}

export function isActive(bits, k) {
  return (bits[k >> 3] >> (k & 7)) & 1;
}

// set bits of every byte value
const POPCOUNT = new Uint8Array(256);
for (let i = 1; i < 256; i++) POPCOUNT[i] = (i & 1) + POPCOUNT[i >> 1];

export function countActive(bits, n) {
  let total = 0;
  const whole = n >> 3;
  for (let i = 0; i < whole; i++) total += POPCOUNT[bits[i]]; // a byte (8 cells) at a time
  for (let k = whole << 3; k < n; k++) total += (bits[k >> 3] >> (k & 7)) & 1;
  return total;
}

export class Stream {
  // handlers: onFrame(frame), onEvent(json), onState("open" | "closed")
  constructor(sessionId, handlers) {
    this.sessionId = sessionId;
    this.handlers = handlers;
    this.ws = null;
    this.closed = false;
    this.retry = 0;
    this.queue = [];
    this.recent = []; // the last two frames decoded: the bases of delta frames
    this.frameBytes = 0; // bytes of the frames received (as sent: deltas are small)
    this.frames = 0;
    this.connect();
  }

  url() {
    const proto = location.protocol === "https:" ? "wss:" : "ws:";
    const path = `/api/sessions/${encodeURIComponent(this.sessionId)}/stream?frames=delta`;
    return `${proto}//${location.host}${path}`;
  }

  connect() {
    const ws = new WebSocket(this.url());
    ws.binaryType = "arraybuffer";
    this.ws = ws;
    this.recent = []; // a new connection starts from a full frame
    ws.addEventListener("open", () => {
      this.retry = 0;
      for (const msg of this.queue.splice(0)) ws.send(msg);
      this.handlers.onState?.("open");
    });
    ws.addEventListener("message", (ev) => {
      if (typeof ev.data === "string") {
        let msg;
        try {
          msg = JSON.parse(ev.data);
        } catch {
          return;
        }
        this.handlers.onEvent?.(msg);
      } else {
        let frame;
        try {
          const delta = ev.data.byteLength >= 4 && hasMagic(new DataView(ev.data), DELTA);
          frame = delta ? decodeDelta(ev.data, this.recent) : decodeFrame(ev.data);
          this.recent = [...this.recent.slice(-1), frame];
          this.frames += 1;
          this.frameBytes += ev.data.byteLength;
        } catch (err) {
          this.handlers.onEvent?.({ type: "error", detail: err.message });
          return;
        }
        this.handlers.onFrame?.(frame);
      }
    });
    ws.addEventListener("close", (ev) => {
      this.handlers.onState?.("closed", ev);
      if (this.closed || ev.code === 4404 || ev.code === 1008) return;
      const delay = Math.min(5000, 250 * 2 ** this.retry++);
      setTimeout(() => !this.closed && this.connect(), delay);
    });
  }

  get open() {
    return this.ws && this.ws.readyState === WebSocket.OPEN;
  }

  send(command) {
    const msg = JSON.stringify(command);
    if (this.open) this.ws.send(msg);
    else this.queue.push(msg);
  }

  close() {
    this.closed = true;
    this.ws?.close();
  }
}
