// Canvas rendering: the map as composed cells (render/surface.js: the grid, the cost layer,
// STA wavefronts and the LTA heat map, in render/palette.js's colours) with the overlays of
// overlays.js (start, goal, path, the walking robot) drawn on top as layers, through the
// view of render/camera.js. Cells are composed into one ImageData (1 pixel per cell) and
// drawn scaled with smoothing off, so cells stay crisp at every zoom. Big maps stay
// smooth: the canvas is cut in 512 x 512 tiles, a paint recomposes only the painted cells'
// box on the tiles it touches, a playing wave only its front (one composed copy per tick
// parity, render/frames.js), a view zoomed out far draws from half-, quarter-, ... size
// copies of the tiles (mips, nearest cell), only the visible tiles are drawn, and a small
// change redraws its part of the canvas only (render/clip.js).

import { LAYERS } from "./overlays.js";
import { Camera } from "./render/camera.js";
import { clipOf } from "./render/clip.js";
import { changedBoxes, diffBoxes, fewChanges, unionBox } from "./render/frames.js";
import { Surface } from "./render/surface.js";
import { Walk } from "./render/walk.js";

const sameCell = (a, b) => a === b || (!!a && !!b && a[0] === b[0] && a[1] === b[1]);
const sameCells = (a, b) =>
  a === b || (!!a && !!b && a.length === b.length && a.every((c, i) => sameCell(c, b[i])));

// Whether two models draw the same map and overlays (the surfaces' pixels aside).
function sameLook(a, b) {
  if (!a) return false;
  for (const k of ["grid", "cost", "unknown", "lta", "ltaMin", "ltaMax", "mode", "path"]) {
    if (a[k] !== b[k]) return false;
  }
  return sameCell(a.start, b.start) && sameCell(a.goal, b.goal) && sameCells(a.goals, b.goals) &&
    sameCells(a.stops, b.stops);
}

export class Renderer {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.camera = new Camera();
    this.surfaces = [null, null]; // by tick parity (see Surface; one shared while few differ)
    this.surface = null; // the one shown
    this.model = null; // set by main: { grid, cost, sta, lta, ltaMin, ltaMax, start, goal, goals, path, stops, mode }
    this.walk = null; // the plan's walking robot (render/walk.js)
    this.preview = null; // { which: "start" | "goal", cell, index } while the painter drags a marker
    this.layers = [...LAYERS];
    this.composed = { full: 0, partial: 0, cells: 0 }; // compositions so far (tests, benchmarks)
    this.draws = { full: 0, partial: 0 }; // canvas redraws so far: whole, or a painted box only
    this.damage = null; // what the next draw redraws: null, "all" or a box of cells
    this.drawn = null; // the view the canvas shows
    this.pending = false;
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  get view() {
    return this.camera.view;
  }

  get size() {
    return this.camera.size;
  }

  // The pixels shown (one per cell, the map's row-major order).
  get pixels() {
    return this.surface?.pixels || null;
  }

  resize() {
    const rect = this.canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, rect.width);
    const h = Math.max(1, rect.height);
    const refit = this.camera.resize(w, h, dpr);
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    if (refit && this.model?.grid) this.fit();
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
      this.camera.fitted = false;
      this.fit();
      this.surfaces = [null, null];
    }
    const sta = this.wavesOf(model);
    const before = this.surface;
    const surface = (this.surface = this.surfaceFor(sta, g));
    const live = [...new Set(this.surfaces.filter(Boolean))];
    const keep = old && ["grid", "cost", "unknown", "lta", "ltaMin", "ltaMax", "mode"].every((k) => old[k] === model[k]);
    if (!keep) {
      for (const s of live) s.invalidate();
    } else if (cells) {
      for (const s of live) s.mark(cells);
    }
    this.showFrame(surface, sta, g);
    // A model that shows what is shown already (the echo of the page's own paint, a frame
    // equal to the one before) draws nothing again: each redraw of the map canvas costs the
    // (software) GPU a full copy and composite of it. A paint (or a frame) that changed
    // some cells and nothing else redraws their part of the canvas only.
    if (surface !== before || surface.full || !sameLook(old, model)) this.request();
    else if (surface.dirty) this.requestCells(surface.bounds());
  }

  // The surface of the frame's tick parity (shared by both while a young wave changes few
  // cells a tick).
  surfaceFor(sta, g) {
    const parity = sta ? sta.tick & 1 : 0;
    let shown = this.surfaces[parity];
    const other = this.surfaces[1 - parity];
    if (!shown && other && fewChanges(other.sta, sta, g)) {
      shown = this.surfaces[parity] = other; // a young wave: one copy for both parities
    } else if (!shown || (shown === other && !fewChanges(shown.sta, sta, g))) {
      shown = this.surfaces[parity] = new Surface(this.ctx, g); // (again) one per parity
    }
    return shown;
  }

  // The frame onto the surface: recompose the cells whose bits differ from what it shows
  // (the frame two ticks back while a wave plays: its front only).
  showFrame(surface, sta, g) {
    if (surface.sta === sta) return;
    if (!surface.full) {
      const mark = (r0, c0, r1, c1) => surface.mark({ r0, c0, r1, c1 });
      let same = null;
      if (sta && surface.sta && sta.changed && sta.changed.base === surface.sta.seq) same = changedBoxes(sta, g.width, mark);
      else if (sta && surface.sta) same = diffBoxes(surface.sta.bits, sta.bits, g.width, mark);
      if (same === null) surface.invalidate();
    }
    surface.sta = sta;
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
    if (this.camera.fit(this.model?.grid)) this.request();
  }

  zoomAt(x, y, factor) {
    this.camera.zoomAt(x, y, factor);
    this.request();
  }

  panBy(dx, dy) {
    this.camera.panBy(dx, dy);
    this.request();
  }

  cellAt(x, y) {
    return this.camera.cellAt(x, y);
  }

  center(cell) {
    return this.camera.center(cell);
  }

  // ---- composition and drawing ----
  count = (all, { r0, c0, r1, c1 }) => {
    this.composed[all ? "full" : "partial"] += 1;
    this.composed.cells += Math.max(0, r1 - r0) * Math.max(0, c1 - c0);
  };

  // Every cell of the shown surface again (onto its tiles and their mips).
  compose() {
    this.surface?.compose(this.model, this.count);
  }

  draw() {
    const m = this.model;
    const ctx = this.ctx;
    const { w, h, dpr } = this.size;
    const clip = clipOf(this, this.damage);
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
      if (this.surface.dirty) this.surface.composeDirty(m, this.count);
      const g = m.grid;
      const v = this.view;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.imageSmoothingEnabled = false;
      this.surface.drawVisible(ctx, v, w, h, dpr);
      ctx.strokeStyle = "#2a3345";
      ctx.lineWidth = 1;
      ctx.strokeRect(v.ox - 0.5, v.oy - 0.5, g.width * v.scale + 1, g.height * v.scale + 1);
      for (const layer of this.layers) layer.draw(ctx, this, { w, h });
    }
    if (clip) ctx.restore();
    this.drawn = { ...this.view, ...this.size, surface: this.surface, canvas: [this.canvas.width, this.canvas.height] };
    this.draws[clip ? "partial" : "full"] += 1;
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

  // ---- the walking robot ----
  startWalk(path, cellsPerSecond) {
    const was = this.walk;
    this.walk = path && path.length ? new Walk(path, cellsPerSecond) : null;
    if (this.walk || was) this.animate(); // (no walk before nor after: nothing to draw again)
  }

  walkPosition() {
    return this.walk ? this.walk.position() : null;
  }

  animate() {
    const pos = this.walkPosition();
    this.request();
    if (pos && !pos.done) requestAnimationFrame(() => this.animate());
  }
}
