// The composed map of one tick parity: one pixel per cell (ImageData) and its canvas
// tiles, each with its mips (1/2, 1/4, ... of the tile). A playing wave flips every reached
// cell each tick (period 2), but a frame differs from the one two ticks back only at the
// wavefront: with one surface per parity a frame recomposes the front, not the map.
// Composition paints each cell from the grid, the cost layer, the STA frame and the LTA
// heat map (palette.js); drawing copies the visible tiles onto the canvas.

import { isActive } from "../stream.js";
import { unionBox } from "./frames.js";
import { COLORS, COST_BLOCKED, COST_RAMP, costIndex, HEAT, HEAT_ACTIVE, heatIndex, mix } from "./palette.js";

// Side of one canvas tile [cells]. A paint uploads into the tiles it touches only: on one
// 4096 x 4096 canvas every change made the (software) GPU copy the whole 64 MB texture
// before drawing it again, ~100-500 ms a paint move.
export const TILE = 512;

// A tile's canvas (and its 2-D context, no smoothing) of cw x ch pixels.
function tileCanvas(cw, ch) {
  const canvas = document.createElement("canvas");
  canvas.width = cw;
  canvas.height = ch;
  const ctx = canvas.getContext("2d");
  ctx.imageSmoothingEnabled = false;
  return { canvas, ctx };
}

// Cells [r0, r1) x [c0, c1) of model m ({grid, cost, lta, ltaMin, ltaMax, mode}) into
// pixels px, with the STA frame's bits; the heat ramp spans ltaMin .. ltaMax.
export function composeCells(px, m, bits, { r0, c0, r1, c1 }) {
  const g = m.grid;
  const W = g.width;
  const free = g.free;
  const n = free.length;
  const lta = (m.mode === "both" || m.mode === "lta") && m.lta && m.lta.length === n ? m.lta : null;
  const lo = m.ltaMin ?? 0;
  const inv = lta && m.ltaMax > lo ? 1 / (m.ltaMax - lo) : 0;
  const cost = m.cost && m.cost.length === n ? m.cost : null;
  const unknown = m.unknown && m.unknown.length === n ? m.unknown : null;
  for (let r = r0; r < r1; r++) {
    for (let k = r * W + c0, end = r * W + c1; k < end; k++) {
      if (!free[k]) {
        px[k] = unknown && unknown[k] ? COLORS.unknown : COLORS.wall;
        continue;
      }
      const active = bits !== null && isActive(bits, k) === 1;
      const c = cost ? cost[k] : 1;
      const terrain = c > 1 ? (Number.isFinite(c) ? COST_RAMP[costIndex(c)] : COST_BLOCKED) : 0;
      if (lta && lta[k] > 0) {
        const i = heatIndex((lta[k] - lo) * inv);
        px[k] = active ? HEAT_ACTIVE[i] : terrain ? mix(HEAT[i], terrain) : HEAT[i];
      } else if (active) {
        px[k] = COLORS.wave;
      } else if (terrain) {
        px[k] = terrain;
      } else if (unknown && unknown[k]) {
        px[k] = COLORS.unknownFree;
      } else {
        px[k] = lta && m.mode === "lta" ? COLORS.unreached : COLORS.free;
      }
    }
  }
}

export class Surface {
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

  // Every cell again (onto the tiles and their mips); `count(all, box)` after each box.
  compose(model, count) {
    const all = { r0: 0, c0: 0, r1: this.height, c1: this.width };
    composeCells(this.pixels, model, this.sta ? this.sta.bits : null, all);
    count(true, all);
    this.upload(all);
    this.full = false;
    this.cells = [];
    this.boxes.clear();
  }

  // What is left to compose: the cells that changed, exactly; then each tile's box of them
  // onto the canvases.
  composeDirty(model, count) {
    if (this.full) {
      this.compose(model, count);
      return;
    }
    const bits = this.sta ? this.sta.bits : null;
    for (const [r0, c0, r1, c1] of this.cells) {
      composeCells(this.pixels, model, bits, { r0, c0, r1, c1 });
      count(false, { r0, c0, r1, c1 });
    }
    for (const part of this.boxes.values()) this.upload(part);
    this.cells = [];
    this.boxes.clear();
  }

  // Cells [r0, r1) x [c0, c1) of the pixels onto the mips and the tiles.
  upload({ r0, c0, r1, c1 }) {
    const W = this.width;
    const px = this.pixels;
    if (r1 <= r0 || c1 <= c0) return;
    this.images.forEach(({ image, pixels, shift }, level) => {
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
      for (const tile of this.tiles) {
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

  // The visible cells onto ctx (view v, canvas w x h CSS pixels), tile by tile, from the
  // smallest copy that still has a pixel per device pixel.
  drawVisible(ctx, v, w, h, dpr) {
    let level = -1; // index into each tile's mips (-1: the tile itself)
    let f = 1;
    for (let i = 0; i < this.levels.length; i++) {
      if (v.scale * dpr * 2 ** this.levels[i] > 1) break;
      level = i;
      f = 2 ** this.levels[i];
    }
    // visible cells
    const cx0 = Math.max(0, Math.floor(-v.ox / v.scale));
    const cy0 = Math.max(0, Math.floor(-v.oy / v.scale));
    const cx1 = Math.min(this.width, Math.ceil((w - v.ox) / v.scale));
    const cy1 = Math.min(this.height, Math.ceil((h - v.oy) / v.scale));
    if (cx1 <= cx0 || cy1 <= cy0) return;
    for (const tile of this.tiles) {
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
}
