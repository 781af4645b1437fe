// Canvas rendering: the grid, the cost layer (a terrain ramp under everything else), STA
// wavefronts (paper fig 1) and the LTA heat map (fig 2, light = large), with the overlays of overlays.js (start, goal, path, the walking robot)
// drawn on top as layers. Cells are composed into one ImageData
// (1 pixel per cell) on an offscreen canvas and drawn scaled with smoothing off, so cells
// stay crisp at every zoom. Big maps stay smooth: the canvas is cut in 512 x 512 tiles, a
// paint recomposes only the painted cells' box on the tiles it touches, a playing wave
// only its front (one composed copy per tick parity), a view zoomed out far draws from
// half-, quarter-, ... size copies of the tiles (mips, nearest cell), and only the
// visible tiles are drawn.

import { LAYERS } from "./overlays.js";
import { isActive } from "./stream.js";

const rgba = (r, g, b, a = 255) => ((a << 24) | (b << 16) | (g << 8) | r) >>> 0; // little-endian

const COLORS = {
  free: rgba(21, 27, 38),
  wall: rgba(91, 101, 120),
  wave: rgba(124, 242, 255),
  unreached: rgba(12, 14, 20),
};

// inferno, sampled at 9 stops; the LUT interpolates 256 entries (dark = small LTA).
const INFERNO = [
  [0, 0, 4], [31, 12, 72], [85, 15, 109], [136, 34, 106], [186, 54, 85],
  [227, 89, 51], [249, 140, 10], [249, 201, 50], [252, 255, 164],
];
const HEAT = new Uint32Array(256);
for (let i = 0; i < 256; i++) {
  const x = (i / 255) * (INFERNO.length - 1);
  const j = Math.min(INFERNO.length - 2, Math.floor(x));
  const f = x - j;
  const [a, b] = [INFERNO[j], INFERNO[j + 1]];
  HEAT[i] = rgba(
    Math.round(a[0] + f * (b[0] - a[0])),
    Math.round(a[1] + f * (b[1] - a[1])),
    Math.round(a[2] + f * (b[2] - a[2])),
  );
}
// Active cells over the heat map: the heat colour lifted towards white, so the wavefronts
// read as a shimmer on the landscape instead of hiding it.
const lift = (v) => Math.round(v + 0.4 * (255 - v));
const HEAT_ACTIVE = HEAT.map((c) => rgba(lift(c & 255), lift((c >> 8) & 255), lift((c >> 16) & 255)));
// The cost layer: cost 1 is plain ground; 2 ... 254 run from moss through ochre to rust on a
// log scale (so a 1-9 brush and a 1-254 costmap both spread over the ramp); blocked (inf)
// cells are dark maroon. Exported for the page's legend and the brush swatch.
export const COST_STOPS = [[44, 66, 46], [96, 112, 44], [158, 128, 40], [178, 84, 38], [150, 40, 48]];
export const COST_MAX = 254;
const COST_RAMP = new Uint32Array(256);
const COST_RGB = [];
for (let i = 0; i < 256; i++) {
  const x = (i / 255) * (COST_STOPS.length - 1);
  const j = Math.min(COST_STOPS.length - 2, Math.floor(x));
  const f = x - j;
  const [a, b] = [COST_STOPS[j], COST_STOPS[j + 1]];
  const rgb = [0, 1, 2].map((ch) => Math.round(a[ch] + f * (b[ch] - a[ch])));
  COST_RGB.push(rgb);
  COST_RAMP[i] = rgba(...rgb);
}
const COST_BLOCKED = rgba(70, 16, 26);
const rampIndex = (v) =>
  Math.max(0, Math.min(255, Math.round((255 * Math.log(Math.max(1, v))) / Math.log(COST_MAX))));
// Whole costs (what the brushes and costmaps give) from a table: no log per cell per frame.
const WHOLE_INDEX = Uint8Array.from({ length: COST_MAX + 1 }, (_, v) => rampIndex(v));
export const costIndex = (v) => (Number.isInteger(v) && v <= COST_MAX ? WHOLE_INDEX[v] : rampIndex(v));
// "rgb(...)" of a cost (the brush swatch).
export const costCss = (v) => `rgb(${COST_RGB[costIndex(v)].join(", ")})`;
// Heat over a cost cell: the heat colour mixed with the terrain colour, so the costs stay
// visible under the LTA landscape.
const blend = (x, y) => Math.round(0.6 * x + 0.4 * y);
const mix = (c, t) =>
  rgba(
    blend(c & 255, t & 255),
    blend((c >> 8) & 255, (t >> 8) & 255),
    blend((c >> 16) & 255, (t >> 16) & 255),
  );

// Heat starts a little above black so reached-but-far cells stay distinguishable from walls.
const heatIndex = (t) => Math.max(0, Math.min(255, Math.round(24 + t * 231)));

function unionBox(a, b) {
  if (!a) return b ? { ...b } : a;
  if (!b) return { ...a };
  return { r0: Math.min(a.r0, b.r0), c0: Math.min(a.c0, b.c0), r1: Math.max(a.r1, b.r1), c1: Math.max(a.c1, b.c1) };
}

const sameCell = (a, b) => a === b || (!!a && !!b && a[0] === b[0] && a[1] === b[1]);
const sameCells = (a, b) =>
  a === b || (!!a && !!b && a.length === b.length && a.every((c, i) => sameCell(c, b[i])));

// Whether two models draw the same map and overlays (the surfaces' pixels aside).
function sameLook(a, b) {
  if (!a) return false;
  for (const k of ["grid", "cost", "lta", "ltaMax", "mode", "path"]) if (a[k] !== b[k]) return false;
  return sameCell(a.start, b.start) && sameCell(a.goal, b.goal) && sameCells(a.goals, b.goals) &&
    sameCells(a.stops, b.stops);
}

// Side of one canvas tile [cells]. A paint uploads into the tiles it touches only: on one
// 4096 x 4096 canvas every change made the (software) GPU copy the whole 64 MB texture
// before drawing it again, ~100-500 ms a paint move.
export const TILE = 512;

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
function changedBoxes(frame, width, mark) {
  const n = frame.bits.length * 8;
  for (const i of frame.changed.words) wordBox(32 * i, Math.min(n, 32 * i + 32) - 1, width, mark);
}

// A tile's canvas (and its 2-D context, no smoothing) of cw x ch pixels.
function tileCanvas(cw, ch) {
  const canvas = document.createElement("canvas");
  canvas.width = cw;
  canvas.height = ch;
  const ctx = canvas.getContext("2d");
  ctx.imageSmoothingEnabled = false;
  return { canvas, ctx };
}

// Whether frame b differs from frame a in at most 1/16 of the cells (a wave whose reached
// cells, which flip every tick, are still few): then both parities share one copy.
function fewChanges(a, b, g) {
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

// The composed map of one tick parity: one pixel per cell (ImageData) and its canvas
// tiles, each with its mips (1/2, 1/4, ... of the tile). A playing wave flips every reached
// cell each tick (period 2), but a frame differs from the one two ticks back only at the
// wavefront: with one surface per parity a frame recomposes the front, not the map.
class Surface {
  constructor(ctx, g) {
    this.width = g.width;
    this.height = g.height;
    const levels = [];
    for (let s = 1; Math.max(g.width, g.height) >> (s - 1) > 1024; s++) levels.push(s);
    this.levels = levels;
    // the map and its mips as pixels: level 0 one per cell, level s one per 2**s x 2**s
    // cells (the cell at their top-left corner), computed here, not drawn between canvases
    this.images = [0, ...levels].map((shift) => {
      const image = ctx.createImageData(Math.ceil(g.width / 2 ** shift), Math.ceil(g.height / 2 ** shift));
      return { image, pixels: new Uint32Array(image.data.buffer), shift };
    });
    this.image = this.images[0].image;
    this.pixels = this.images[0].pixels;
    this.sta = null; // the frame these pixels show
    this.full = true; // everything to compose
    this.cells = []; // [r0, c0, r1, c1] boxes of cells to compose
    this.boxes = new Map(); // tile index -> { r0, c0, r1, c1 } (cells) to upload
    this.cols = Math.ceil(g.width / TILE);
    this.tiles = [];
    for (let r0 = 0; r0 < g.height; r0 += TILE) {
      for (let c0 = 0; c0 < g.width; c0 += TILE) {
        const w = Math.min(TILE, g.width - c0);
        const h = Math.min(TILE, g.height - r0);
        const mips = levels.map((shift) => ({
          ...tileCanvas(Math.ceil(w / 2 ** shift), Math.ceil(h / 2 ** shift)),
          shift,
        }));
        this.tiles.push({ r0, c0, ...tileCanvas(w, h), mips });
      }
    }
  }

  // Cells of `box` to compose, split over the tiles it covers.
  mark(box) {
    if (this.full) return;
    const r0 = Math.max(0, box.r0);
    const c0 = Math.max(0, box.c0);
    const r1 = Math.min(this.height, box.r1);
    const c1 = Math.min(this.width, box.c1);
    if (r1 <= r0 || c1 <= c0) return;
    this.cells.push([r0, c0, r1, c1]);
    for (let ti = Math.floor(r0 / TILE); ti <= Math.floor((r1 - 1) / TILE); ti++) {
      for (let tj = Math.floor(c0 / TILE); tj <= Math.floor((c1 - 1) / TILE); tj++) {
        const k = ti * this.cols + tj;
        const part = {
          r0: Math.max(r0, ti * TILE),
          c0: Math.max(c0, tj * TILE),
          r1: Math.min(r1, (ti + 1) * TILE),
          c1: Math.min(c1, (tj + 1) * TILE),
        };
        this.boxes.set(k, unionBox(this.boxes.get(k), part));
      }
    }
  }

  invalidate() {
    this.full = true;
    this.cells = [];
    this.boxes.clear();
  }

  get dirty() {
    return this.full || this.boxes.size > 0;
  }

  // The box of the cells left to upload (null: none).
  bounds() {
    let box = null;
    for (const part of this.boxes.values()) box = unionBox(box, part);
    return box;
  }
}

export class Renderer {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.surfaces = [null, null]; // by tick parity (see Surface; one shared while few differ)
    this.surface = null; // the one shown
    this.view = { scale: 8, ox: 0, oy: 0 };
    this.size = { w: 1, h: 1, dpr: 1 };
    this.model = null; // set by main: { grid, cost, sta, lta, ltaMax, start, goal, goals, path, stops, mode }
    this.walk = null; // { path, t0, cellsPerSecond }
    this.preview = null; // { which: "start" | "goal", cell, index } while the painter drags a marker
    this.layers = [...LAYERS];
    this.composed = { full: 0, partial: 0, cells: 0 }; // compositions so far (tests, benchmarks)
    this.draws = { full: 0, partial: 0 }; // canvas redraws so far: whole, or a painted box only
    this.damage = null; // what the next draw redraws: null, "all" or a box of cells
    this.drawn = null; // the view the canvas shows
    this.pending = false;
    this.fitted = false;
    this.autoFit = true; // until the user zooms or pans, resizes re-fit the map
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  // The pixels shown (one per cell, the map's row-major order).
  get pixels() {
    return this.surface?.pixels || null;
  }

  resize() {
    const rect = this.canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const old = this.size;
    const w = Math.max(1, rect.width);
    const h = Math.max(1, rect.height);
    // A fitted view stays fitted; a zoomed or panned one keeps the cell under its centre.
    if (this.fitted && !this.autoFit) {
      this.view.ox += (w - old.w) / 2;
      this.view.oy += (h - old.h) / 2;
    }
    this.size = { w, h, dpr };
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    if ((!this.fitted || this.autoFit) && this.model?.grid) this.fit();
    this.request();
  }

  // The frame shown, if the mode shows waves (else null).
  wavesOf(model) {
    const g = model.grid;
    const sta = (model.mode === "both" || model.mode === "sta") && model.sta;
    return sta && sta.height === g.height && sta.width === g.width ? sta : null;
  }

  // `cells`: the box of the only cells that changed since the last model (a paint), or
  // null (anything may have changed).
  setModel(model, { cells = null } = {}) {
    const old = this.model;
    const prev = old?.grid;
    this.model = model;
    const g = model.grid;
    if (!prev || prev.height !== g.height || prev.width !== g.width) {
      this.fitted = false;
      this.fit();
      this.surfaces = [null, null];
    }
    const keep = (keys) => old && keys.every((k) => old[k] === model[k]);
    const sta = this.wavesOf(model);
    const parity = sta ? sta.tick & 1 : 0;
    const before = this.surface;
    let shown = this.surfaces[parity];
    const other = this.surfaces[1 - parity];
    if (!shown && other && fewChanges(other.sta, sta, g)) {
      shown = this.surfaces[parity] = other; // a young wave: one copy for both parities
    } else if (!shown || (shown === other && !fewChanges(shown.sta, sta, g))) {
      shown = this.surfaces[parity] = new Surface(this.ctx, g); // (again) one per parity
    }
    this.surface = shown;
    const live = [...new Set(this.surfaces.filter(Boolean))];
    if (!keep(["grid", "cost", "lta", "ltaMax", "mode"])) {
      for (const s of live) s.invalidate();
    } else if (cells) {
      for (const s of live) s.mark(cells);
    }
    // the frame: recompose the cells whose bits differ from what this surface shows (the
    // frame two ticks back while a wave plays: its front only)
    const surface = this.surface;
    if (surface.sta !== sta) {
      if (!surface.full) {
        const mark = (r0, c0, r1, c1) => surface.mark({ r0, c0, r1, c1 });
        let same = null;
        if (sta && surface.sta && sta.changed && sta.changed.base === surface.sta.seq) same = changedBoxes(sta, g.width, mark);
        else if (sta && surface.sta) same = diffBoxes(surface.sta.bits, sta.bits, g.width, mark);
        if (same === null) surface.invalidate();
      }
      surface.sta = sta;
    }
    // A model that shows what is shown already (the echo of the page's own paint, a frame
    // equal to the one before) draws nothing again: each redraw of the map canvas costs the
    // (software) GPU a full copy and composite of it.
    // A paint (or a frame) that changed some cells and nothing else redraws their part of the
    // canvas only.
    if (surface !== before || surface.full || !sameLook(old, model)) this.request();
    else if (surface.dirty) this.requestCells(surface.bounds());
  }

  invalidateBox(box) {
    for (const s of new Set(this.surfaces)) s?.mark(box);
    this.request();
  }

  invalidate() {
    for (const s of this.surfaces) s?.invalidate();
    this.request();
  }

  // Redraw the whole canvas on the next animation frame.
  request() {
    this.damage = "all";
    this.schedule();
  }

  // Redraw the canvas over cells box { r0, c0, r1, c1 } only (unless more is asked for).
  requestCells(box) {
    if (this.damage !== "all") this.damage = unionBox(this.damage, box);
    this.schedule();
  }

  schedule() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.draw();
    });
  }

  // ---- view transform (CSS pixels) ----
  fit() {
    const g = this.model?.grid;
    if (!g || this.size.w < 2) return;
    const pad = 16;
    const scale = Math.max(
      0.05,
      Math.min((this.size.w - 2 * pad) / g.width, (this.size.h - 2 * pad) / g.height),
    );
    this.view.scale = scale;
    this.view.ox = (this.size.w - g.width * scale) / 2;
    this.view.oy = (this.size.h - g.height * scale) / 2;
    this.fitted = true;
    this.autoFit = true;
    this.request();
  }

  zoomAt(x, y, factor) {
    const v = this.view;
    const next = Math.max(0.05, Math.min(96, v.scale * factor));
    const f = next / v.scale;
    v.ox = x - (x - v.ox) * f;
    v.oy = y - (y - v.oy) * f;
    v.scale = next;
    this.autoFit = false;
    this.request();
  }

  panBy(dx, dy) {
    this.view.ox += dx;
    this.view.oy += dy;
    this.autoFit = false;
    this.request();
  }

  // Cell (row, col) under canvas point (x, y) in CSS pixels; may lie outside the grid.
  cellAt(x, y) {
    const v = this.view;
    return [Math.floor((y - v.oy) / v.scale), Math.floor((x - v.ox) / v.scale)];
  }

  // ---- composition ----
  // Every cell of the shown surface again (onto its tiles and their mips).
  compose() {
    const s = this.surface;
    if (!s) return;
    const all = { r0: 0, c0: 0, r1: s.height, c1: s.width };
    this.composeBox(s, all, true);
    this.upload(s, all);
    s.full = false;
    s.cells = [];
    s.boxes.clear();
  }

  // What is left to compose on the shown surface.
  composeDirty() {
    const s = this.surface;
    if (s.full) {
      this.compose();
      return;
    }
    // the cells that changed, exactly; then each tile's box of them onto the canvases
    for (const [r0, c0, r1, c1] of s.cells) this.composeBox(s, { r0, c0, r1, c1 }, false);
    for (const part of s.boxes.values()) this.upload(s, part);
    s.cells = [];
    s.boxes.clear();
  }

  // Cells [r0, r1) x [c0, c1) into the surface's pixels.
  composeBox(s, box, all) {
    const m = this.model;
    const g = m.grid;
    const W = g.width;
    const { r0, c0, r1, c1 } = box;
    const px = s.pixels;
    const free = g.free;
    const n = free.length;
    const lta = (m.mode === "both" || m.mode === "lta") && m.lta && m.lta.length === n ? m.lta : null;
    const bits = s.sta ? s.sta.bits : null;
    const inv = lta && m.ltaMax > 0 ? 1 / m.ltaMax : 0;
    const cost = m.cost && m.cost.length === n ? m.cost : null;
    for (let r = r0; r < r1; r++) {
      for (let k = r * W + c0, end = r * W + c1; k < end; k++) {
        if (!free[k]) {
          px[k] = COLORS.wall;
          continue;
        }
        const active = bits !== null && isActive(bits, k) === 1;
        const c = cost ? cost[k] : 1;
        const terrain = c > 1 ? (Number.isFinite(c) ? COST_RAMP[costIndex(c)] : COST_BLOCKED) : 0;
        if (lta && lta[k] > 0) {
          const i = heatIndex(lta[k] * inv);
          px[k] = active ? HEAT_ACTIVE[i] : terrain ? mix(HEAT[i], terrain) : HEAT[i];
        } else if (active) {
          px[k] = COLORS.wave;
        } else if (terrain) {
          px[k] = terrain;
        } else {
          px[k] = lta && m.mode === "lta" ? COLORS.unreached : COLORS.free;
        }
      }
    }
    this.composed[all ? "full" : "partial"] += 1;
    this.composed.cells += Math.max(0, r1 - r0) * Math.max(0, c1 - c0);
  }

  // Cells [r0, r1) x [c0, c1) of the surface's pixels onto its mips and the tiles.
  upload(s, { r0, c0, r1, c1 }) {
    const W = s.width;
    const px = s.pixels;
    if (r1 <= r0 || c1 <= c0) return;
    s.images.forEach(({ image, pixels, shift }, level) => {
      const f = 2 ** shift;
      // the level's pixels whose top-left cell changed
      const y0 = Math.ceil(r0 / f);
      const x0 = Math.ceil(c0 / f);
      const y1 = Math.ceil(r1 / f);
      const x1 = Math.ceil(c1 / f);
      if (y1 <= y0 || x1 <= x0) return;
      if (level > 0) {
        const mw = image.width;
        for (let y = y0; y < y1; y++) {
          for (let x = x0, k = y * mw + x0, q = y * f * W + x0 * f; x < x1; x++, k++, q += f) pixels[k] = px[q];
        }
      }
      for (const tile of s.tiles) {
        const { canvas, ctx } = level === 0 ? tile : tile.mips[level - 1];
        const tx = tile.c0 / f;
        const ty = tile.r0 / f;
        const a = Math.max(x0, tx);
        const b = Math.max(y0, ty);
        const a1 = Math.min(x1, tx + canvas.width);
        const b1 = Math.min(y1, ty + canvas.height);
        if (a1 > a && b1 > b) ctx.putImageData(image, -tx, -ty, a, b, a1 - a, b1 - b);
      }
    });
  }

  draw() {
    const m = this.model;
    const ctx = this.ctx;
    const { w, h, dpr } = this.size;
    const clip = this.clipOf(this.damage);
    this.damage = null;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    if (clip) {
      ctx.save();
      ctx.beginPath();
      ctx.rect(clip.x, clip.y, clip.w, clip.h);
      ctx.clip();
    }
    ctx.fillStyle = "#090b10";
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    if (m?.grid && this.surface) {
      if (this.surface.dirty) this.composeDirty();
      const g = m.grid;
      const v = this.view;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.imageSmoothingEnabled = false;
      this.drawCells(ctx, v, g, w, h, dpr);
      ctx.strokeStyle = "#2a3345";
      ctx.lineWidth = 1;
      ctx.strokeRect(v.ox - 0.5, v.oy - 0.5, g.width * v.scale + 1, g.height * v.scale + 1);
      for (const layer of this.layers) layer.draw(ctx, this, { w, h });
    }
    if (clip) ctx.restore();
    this.drawn = { ...this.view, ...this.size, surface: this.surface, canvas: [this.canvas.width, this.canvas.height] };
    this.draws[clip ? "partial" : "full"] += 1;
  }

  // The canvas rectangle (device pixels) to redraw for damage `box` (cells), or null: the
  // whole canvas (anything else changed since the last draw, or the box covers much of it).
  // Everything is drawn again inside it, overlays too, so its pixels are those of a full
  // redraw; a view zoomed out far draws a mip's pixel over 2**s cells: whole blocks.
  clipOf(box) {
    const was = this.drawn;
    const v = this.view;
    const { w, h, dpr } = this.size;
    if (!box || box === "all" || !was || !this.surface || this.surface.full) return null;
    if (was.surface !== this.surface || was.scale !== v.scale || was.ox !== v.ox || was.oy !== v.oy) return null;
    if (was.w !== w || was.h !== h || was.dpr !== dpr) return null;
    if (was.canvas[0] !== this.canvas.width || was.canvas[1] !== this.canvas.height) return null;
    const f = 2 ** Math.max(0, ...this.surface.levels.filter((s) => v.scale * dpr * 2 ** s <= 1));
    const r0 = Math.floor(box.r0 / f) * f;
    const c0 = Math.floor(box.c0 / f) * f;
    const r1 = Math.ceil(box.r1 / f) * f;
    const c1 = Math.ceil(box.c1 / f) * f;
    const pad = 2; // device pixels: rounding, and the 1-px border around the map
    const device = ([a, b, c, d]) => [
      Math.max(0, Math.floor(a * dpr) - pad),
      Math.max(0, Math.floor(b * dpr) - pad),
      Math.min(this.canvas.width, Math.ceil(c * dpr) + pad),
      Math.min(this.canvas.height, Math.ceil(d * dpr) + pad),
    ];
    const [x0, y0, x1, y1] = device([
      v.ox + c0 * v.scale, v.oy + r0 * v.scale, v.ox + c1 * v.scale, v.oy + r1 * v.scale,
    ]);
    if (x1 <= x0 || y1 <= y0) return { x: 0, y: 0, w: 0, h: 0 }; // off screen: nothing to draw
    // An antialiased shape (a marker, the path, the map's border) drawn under a clip comes
    // out a shade different at its edges: a part that touches one is redrawn whole.
    const g = this.model?.grid;
    if (!g) return null;
    const [mx0, my0] = [v.ox - 1, v.oy - 1];
    const [mx1, my1] = [v.ox + g.width * v.scale + 1, v.oy + g.height * v.scale + 1];
    const shapes = [
      [mx0, my0, mx1, my0 + 1], [mx0, my1 - 1, mx1, my1], // the border
      [mx0, my0, mx0 + 1, my1], [mx1 - 1, my0, mx1, my1],
    ];
    for (const layer of this.layers) {
      const boxes = layer.boxes ? layer.boxes(this) : null;
      if (!boxes) return null;
      shapes.push(...boxes);
    }
    for (const shape of shapes) {
      const [a, b, c, e] = device(shape);
      if (a < x1 && c > x0 && b < y1 && e > y0) return null;
    }
    // a big part of the canvas: redraw it all (a whole opaque redraw spares the browser
    // keeping the old pixels)
    if ((x1 - x0) * (y1 - y0) * 4 > this.canvas.width * this.canvas.height) return null;
    return { x: x0, y: y0, w: x1 - x0, h: y1 - y0 };
  }

  // The visible cells only, tile by tile, from the smallest copy that still has a pixel per
  // device pixel.
  drawCells(ctx, v, g, w, h, dpr) {
    const s = this.surface;
    let level = -1; // index into each tile's mips (-1: the tile itself)
    let f = 1;
    for (let i = 0; i < s.levels.length; i++) {
      if (v.scale * dpr * 2 ** s.levels[i] > 1) break;
      level = i;
      f = 2 ** s.levels[i];
    }
    // visible cells
    const cx0 = Math.max(0, Math.floor(-v.ox / v.scale));
    const cy0 = Math.max(0, Math.floor(-v.oy / v.scale));
    const cx1 = Math.min(g.width, Math.ceil((w - v.ox) / v.scale));
    const cy1 = Math.min(g.height, Math.ceil((h - v.oy) / v.scale));
    if (cx1 <= cx0 || cy1 <= cy0) return;
    for (const tile of s.tiles) {
      const tw = tile.canvas.width;
      const th = tile.canvas.height;
      if (tile.c0 >= cx1 || tile.c0 + tw <= cx0 || tile.r0 >= cy1 || tile.r0 + th <= cy0) continue;
      const src = level < 0 ? tile.canvas : tile.mips[level].canvas;
      // the visible part of the tile, in the source's pixels (f cells each)
      const x0 = Math.floor(Math.max(0, cx0 - tile.c0) / f);
      const y0 = Math.floor(Math.max(0, cy0 - tile.r0) / f);
      const x1 = Math.min(src.width, Math.ceil((cx1 - tile.c0) / f));
      const y1 = Math.min(src.height, Math.ceil((cy1 - tile.r0) / f));
      if (x1 <= x0 || y1 <= y0) continue;
      // a last pixel of a mip may cover fewer than f cells: stretch it over those only
      const cw = Math.min(tw, x1 * f) - x0 * f;
      const ch = Math.min(th, y1 * f) - y0 * f;
      const dx = v.ox + (tile.c0 + x0 * f) * v.scale;
      const dy = v.oy + (tile.r0 + y0 * f) * v.scale;
      ctx.drawImage(src, x0, y0, x1 - x0, y1 - y0, dx, dy, cw * v.scale, ch * v.scale);
    }
  }

  // Overlays drawn over the cells, in order (grid lines, path, stops, markers, robot: see
  // overlays.js). A new view element is one more layer: `addLayer({ draw(ctx, r, size) })`.
  addLayer(layer, { before = null } = {}) {
    const at = before ? this.layers.indexOf(before) : -1;
    if (at < 0) this.layers.push(layer);
    else this.layers.splice(at, 0, layer);
    this.request();
    return layer;
  }

  center([r, c]) {
    const v = this.view;
    return [v.ox + (c + 0.5) * v.scale, v.oy + (r + 0.5) * v.scale];
  }

  // ---- the walking robot ----
  startWalk(path, cellsPerSecond) {
    const was = this.walk;
    this.walk = path && path.length ? { path, t0: performance.now(), cellsPerSecond } : null;
    if (this.walk || was) this.animate(); // (no walk before nor after: nothing to draw again)
  }

  walkPosition() {
    const wk = this.walk;
    if (!wk) return null;
    const t = ((performance.now() - wk.t0) / 1000) * wk.cellsPerSecond;
    const last = wk.path.length - 1;
    if (t >= last) return { cell: wk.path[last], done: true };
    const i = Math.floor(t);
    const f = t - i;
    const [a, b] = [wk.path[i], wk.path[i + 1]];
    return { cell: [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])], done: false };
  }

  animate() {
    const pos = this.walkPosition();
    this.request();
    if (pos && !pos.done) requestAnimationFrame(() => this.animate());
  }
}
