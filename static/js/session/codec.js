// The session's wire encodings, as pure functions: the packed grid (np.packbits, bitorder
// little), the packed float32 cost layer, STA3 frame slices and the LTA endpoint's body.

// A session's cost layer as docs/design.md §10.2 packs it ({"shape", "dtype": "float32",
// "data": base64}): a Float32Array in row-major order (Infinity = blocked), or null.
export function decodeCost(packed, height, width) {
  if (!packed || packed.dtype !== "float32" || typeof packed.data !== "string") return null;
  const bytes = Uint8Array.from(atob(packed.data), (ch) => ch.charCodeAt(0));
  if (bytes.length !== height * width * 4) return null;
  return new Float32Array(bytes.buffer);
}

// n cells (1 = free) from a packed grid's base64 (np.packbits, bitorder little).
export function unpackBits(b64, n) {
  const bin = atob(b64);
  const out = new Uint8Array(n);
  for (let k = 0; k < n; k++) out[k] = (bin.charCodeAt(k >> 3) >> (k & 7)) & 1;
  return out;
}

// The packed grid text of n cells (1 = free): base64 of np.packbits(free, bitorder little).
export function packBits(free) {
  const bytes = new Uint8Array(Math.ceil(free.length / 8));
  for (let k = 0; k < free.length; k++) if (free[k]) bytes[k >> 3] |= 1 << (k & 7);
  return base64(bytes);
}

function base64(bytes) {
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) {
    bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  }
  return btoa(bin);
}

// A cost layer (Float32Array, Infinity = blocked) as the API's packed float32 cost.
export function packCost(cost, shape) {
  const le = new Float32Array(cost); // a copy; typed arrays are little-endian on every browser host we target
  return { shape, dtype: "float32", data: base64(new Uint8Array(le.buffer)) };
}

// The 2-D frame of slice z of an STA3 frame.
export function sliceFrame(frame, z) {
  const { height, width } = frame;
  const n = height * width;
  const bits = new Uint8Array(Math.ceil(n / 8));
  const base = z * n;
  for (let k = 0; k < n; k++) {
    const j = base + k;
    if ((frame.bits[j >> 3] >> (j & 7)) & 1) bits[k >> 3] |= 1 << (k & 7);
  }
  return { tick: frame.tick, height, width, bits };
}

// The LTA endpoint's body: accept {"lta": [[...]]}, {"lta": [...], "height", "width"} or a bare
// 2-D list; return a Float32Array in row-major order.
export function parseLta(body, height, width) {
  let data = body && typeof body === "object" && !Array.isArray(body) ? body.lta ?? body.values : body;
  if (data && typeof data === "object" && !Array.isArray(data) && "rows" in data) data = data.rows;
  if (!Array.isArray(data)) return null;
  const out = new Float32Array(height * width);
  if (data.length && Array.isArray(data[0])) {
    for (let r = 0; r < Math.min(height, data.length); r++) {
      const row = data[r];
      for (let c = 0; c < Math.min(width, row.length); c++) out[r * width + c] = row[c] ?? 0;
    }
  } else {
    for (let k = 0; k < Math.min(out.length, data.length); k++) out[k] = data[k] ?? 0;
  }
  return out;
}
