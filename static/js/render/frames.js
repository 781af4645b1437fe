// Where two STA frames differ, as boxes of cells (one 32-cell word at a time), and boxes'
// union: what a new frame leaves to recompose.

export function unionBox(a, b) {
  if (!a) return b ? { ...b } : a;
  if (!b) return { ...a };
  return { r0: Math.min(a.r0, b.r0), c0: Math.min(a.c0, b.c0), r1: Math.max(a.r1, b.r1), c1: Math.max(a.c1, b.c1) };
}

// Calls mark(r0, c0, r1, c1) for the cells k0 .. k1 (inclusive, at most 32 of them).
function wordBox(k0, k1, width, mark) {
  const ra = Math.floor(k0 / width);
  const rb = Math.floor(k1 / width);
  if (ra === rb) mark(ra, k0 - ra * width, ra + 1, k1 - ra * width + 1);
  else mark(ra, 0, rb + 1, width); // a word over a row's end: the rows whole
}

// Calls mark(r0, c0, r1, c1) for the cells (row r0 .. r1 - 1, col c0 .. c1 - 1) where two
// frames' bits differ, one 32-cell word at a time; false if they are equal, null if they
// cannot be compared (other sizes).
export function diffBoxes(a, b, width, mark) {
  if (a.length !== b.length) return null;
  const n = a.length * 8;
  let any = false;
  const box = (k0, k1) => {
    any = true;
    wordBox(k0, k1, width, mark);
  };
  const words = a.length >> 2;
  if (a.byteOffset % 4 === 0 && b.byteOffset % 4 === 0) {
    const wa = new Uint32Array(a.buffer, a.byteOffset, words);
    const wb = new Uint32Array(b.buffer, b.byteOffset, words);
    for (let i = 0; i < words; i++) if (wa[i] !== wb[i]) box(32 * i, Math.min(n, 32 * i + 32) - 1);
  } else {
    for (let i = 0; i < 4 * words; i++) if (a[i] !== b[i]) box(8 * i, 8 * i + 7);
  }
  for (let i = 4 * words; i < a.length; i++) if (a[i] !== b[i]) box(8 * i, 8 * i + 7);
  return any;
}

// diffBoxes for a delta frame whose base is `a`: its changed words are listed (stream.js),
// no pass over the frame.
export function changedBoxes(frame, width, mark) {
  const n = frame.bits.length * 8;
  for (const i of frame.changed.words) wordBox(32 * i, Math.min(n, 32 * i + 32) - 1, width, mark);
}

// Whether frame b differs from frame a in at most 1/16 of the cells (a wave whose reached
// cells, which flip every tick, are still few): then both parities share one copy.
export function fewChanges(a, b, g) {
  if (!a || !b || a.bits.length !== b.bits.length) return !a && !b;
  const limit = (g.width * g.height) / 16 / 32; // words
  if (b.changed && b.changed.base === a.seq) return b.changed.words.length <= limit;
  const words = a.bits.length >> 2;
  if (a.bits.byteOffset % 4 !== 0 || b.bits.byteOffset % 4 !== 0) return false;
  const wa = new Uint32Array(a.bits.buffer, a.bits.byteOffset, words);
  const wb = new Uint32Array(b.bits.buffer, b.bits.byteOffset, words);
  let n = 0;
  for (let i = 0; i < words; i++) if (wa[i] !== wb[i] && ++n > limit) return false;
  return true;
}
