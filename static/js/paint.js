// Mouse editing on the map canvas: brush painting and erasing, the Cost brush, placing and
// dragging the start and goals (shift-click with the Goal tool adds or removes a goal),
// moving obstacles (the Movers tool),
// wheel zoom and drag panning, and the hover read-out.

import { lineCells, sameCell } from "./grid.js";
import { markerSize } from "./overlays.js";

const moverAt = (movers, [r, c]) =>
  (movers || []).findIndex(
    (m) => m.cells[0][0] <= r && r <= m.cells[1][0] && m.cells[0][1] <= c && c <= m.cells[1][1],
  );

const mm = (v) => String(+v.toFixed(3));

// The centre of ``cell`` in metres on a map with a world frame (ROS map_server convention:
// x = ox + (col + 0.5) res, y = oy + (H - row - 0.5) res), to the millimetre; null on a
// map in cells.
export function cellXY(model, [r, c]) {
  const res = model.resolution;
  if (!res || !model.grid) return null;
  const [ox, oy] = model.origin || [0, 0];
  return [mm(ox + (c + 0.5) * res), mm(oy + (model.grid.height - r - 0.5) * res)];
}

export class Painter {
  constructor(canvas, renderer, model, { hover, onError }) {
    this.canvas = canvas;
    this.renderer = renderer;
    this.model = model;
    this.hover = hover;
    this.onError = onError;
    this.tool = "wall";
    this.brushSize = 1;
    this.costValue = 5; // what the Cost brush paints (1 = plain ground)
    this.drag = null; // {kind: "paint"|"marker"|"pan", ...}
    this.hoverCell = null; // the cell under the pointer (null: not over the map)
    canvas.addEventListener("pointerdown", (e) => this.down(e));
    canvas.addEventListener("pointermove", (e) => this.move(e));
    canvas.addEventListener("pointerup", (e) => this.up(e));
    canvas.addEventListener("pointercancel", (e) => this.up(e));
    canvas.addEventListener("pointerleave", () => this.showHover(null));
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("wheel", (e) => this.wheel(e), { passive: false });
    // The read-out follows what changes under a still pointer (a paint, a new LTA).
    model.addEventListener("change", (e) => {
      if (["grid", "cost", "lta", "markers"].includes(e.detail)) this.showHover(this.hoverCell);
    });
  }

  setTool(tool) {
    this.tool = tool;
    this.canvas.classList.toggle("pan-tool", tool === "pan");
  }

  point(e) {
    const rect = this.canvas.getBoundingClientRect();
    return [e.clientX - rect.left, e.clientY - rect.top];
  }

  cell(e) {
    const [x, y] = this.point(e);
    return this.renderer.cellAt(x, y);
  }

  down(e) {
    const m = this.model;
    if (!m.grid) return;
    // focused as a click focuses (no focus ring: that is for keyboard focus; a ring around
    // the map also made every later frame composite a map-sized layer more)
    this.canvas.focus({ preventScroll: true, focusVisible: false });
    const [x, y] = this.point(e);
    this.hoverCell = this.renderer.cellAt(x, y);
    if (e.button === 1 || e.button === 2 || this.tool === "pan") {
      this.drag = { kind: "pan", x, y };
      this.canvas.classList.add("panning");
    } else if (e.button === 0) {
      const cell = this.renderer.cellAt(x, y);
      const hit = this.markerAt(x, y); // anywhere a marker is drawn, also off its cell
      if (!m.grid.inside(cell[0], cell[1]) && !hit) return;
      const onStart = hit?.which === "start";
      const goalAt = hit?.which === "goal" ? hit.index : -1;
      const inside = m.grid.inside(cell[0], cell[1]);
      if (!inside && (this.tool === "movers" || this.tool === "start" || e.shiftKey)) return;
      if (this.tool === "movers") {
        const index = moverAt(m.movers, cell);
        if (index >= 0 && e.shiftKey) {
          m.setMovers(m.movers.filter((_, i) => i !== index)).catch((err) => this.onError(err.message));
        } else if (index >= 0) {
          this.drag = { kind: "velocity", index, from: cell };
          this.renderer.moverPreview = { velocity: { index, from: cell, to: cell } };
        } else {
          this.drag = { kind: "mover", from: cell };
          this.renderer.moverPreview = { rect: [cell, cell] };
        }
      } else if (this.tool === "goal" && e.shiftKey) {
        m.toggleGoal(cell); // the session answers with the new goals
      } else if (this.tool === "start" || (this.tool === "goal" && goalAt < 0)) {
        // the Start tool places the start where clicked; a plain click with the Goal tool
        // off every goal makes one goal there
        if (!inside) return;
        this.drag = { kind: "marker", which: this.tool, index: null };
        this.renderer.preview = { which: this.tool, cell, index: null };
      } else if (onStart || goalAt >= 0) {
        // a marker grabbed where it is drawn (its circle or square may cover neighbours):
        // it stays on its cell until dragged, so a near miss never paints a wall
        const which = onStart ? "start" : "goal";
        const index = onStart ? null : goalAt;
        this.drag = { kind: "marker", which, index };
        this.renderer.preview = { which, cell: onStart ? m.start : m.goals[goalAt], index };
      } else if (this.tool === "cost") {
        this.drag = { kind: "cost", last: cell };
        m.paintCost(m.grid.brush(cell[0], cell[1], this.brushSize), this.costValue);
      } else {
        const obstacle = this.tool === "wall";
        this.drag = { kind: "paint", obstacle, last: cell };
        m.paint(m.grid.brush(cell[0], cell[1], this.brushSize), obstacle);
      }
      this.renderer.request();
    }
    if (this.drag) this.canvas.setPointerCapture(e.pointerId);
    e.preventDefault();
  }

  move(e) {
    const m = this.model;
    const [x, y] = this.point(e);
    const cell = this.renderer.cellAt(x, y);
    this.showHover(cell);
    const d = this.drag;
    if (!d) return;
    if (d.kind === "pan") {
      this.renderer.panBy(x - d.x, y - d.y);
      d.x = x;
      d.y = y;
    } else if (d.kind === "paint") {
      if (sameCell(cell, d.last)) return;
      const cells = [];
      for (const [r, c] of lineCells(d.last, cell)) cells.push(...m.grid.brush(r, c, this.brushSize));
      d.last = cell;
      m.paint(cells, d.obstacle);
    } else if (d.kind === "cost") {
      if (sameCell(cell, d.last)) return;
      const cells = [];
      for (const [r, c] of lineCells(d.last, cell)) cells.push(...m.grid.brush(r, c, this.brushSize));
      d.last = cell;
      m.paintCost(cells, this.costValue);
    } else if (d.kind === "mover" || d.kind === "velocity") {
      const to = [
        Math.max(0, Math.min(m.grid.height - 1, cell[0])),
        Math.max(0, Math.min(m.grid.width - 1, cell[1])),
      ];
      this.renderer.moverPreview =
        d.kind === "mover" ? { rect: [d.from, to] } : { velocity: { index: d.index, from: d.from, to } };
      this.renderer.request();
    } else if (d.kind === "marker") {
      const r = Math.max(0, Math.min(m.grid.height - 1, cell[0]));
      const c = Math.max(0, Math.min(m.grid.width - 1, cell[1]));
      this.renderer.preview = { which: d.which, cell: [r, c], index: d.index };
      this.renderer.request();
    }
  }

  up(e) {
    const d = this.drag;
    this.drag = null;
    this.canvas.classList.remove("panning");
    if (this.canvas.hasPointerCapture?.(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
    if (d && (d.kind === "mover" || d.kind === "velocity")) {
      this.dropMover(d);
      return;
    }
    if (!d || d.kind !== "marker" || !this.renderer.preview) return;
    const preview = this.renderer.preview;
    const { which, cell, index } = preview;
    const settle = () => {
      if (this.renderer.preview === preview) this.renderer.preview = null;
      this.renderer.request();
    };
    const m = this.model;
    const goals = m.goals;
    const moved = index != null && goals.length > 1;
    let unchanged = sameCell(cell, m.start);
    if (which === "goal") {
      unchanged = moved ? sameCell(cell, goals[index]) : sameCell(cell, m.goal) && goals.length <= 1;
    }
    if (unchanged) {
      settle();
      return;
    }
    // Keep showing the marker where it was dropped until the server has answered.
    let done;
    if (which === "start") done = m.setStart(cell);
    else if (moved) done = m.setGoals(goals.map((g, i) => (i === index ? cell : g)));
    else done = m.setGoal(cell);
    done.finally(settle);
  }

  // A rectangle dragged out is a new mover moving right; a drag from inside a mover sets
  // its velocity to the drag's direction (one cell a move on each axis it points along).
  dropMover(d) {
    const m = this.model;
    const preview = this.renderer.moverPreview;
    this.renderer.moverPreview = null;
    this.renderer.request();
    if (!preview) return;
    const movers = (m.movers || []).map((x) => ({ cells: x.cells, velocity: x.velocity }));
    if (d.kind === "mover") {
      const [[r0, c0], [r1, c1]] = preview.rect;
      const cells = [[Math.min(r0, r1), Math.min(c0, c1)], [Math.max(r0, r1), Math.max(c0, c1)]];
      movers.push({ cells, velocity: [0, 1] });
    } else {
      const { index, from, to } = preview.velocity;
      movers[index].velocity = [Math.sign(to[0] - from[0]), Math.sign(to[1] - from[1])];
    }
    m.setMovers(movers).catch((err) => this.onError(err.message));
  }

  // The marker drawn under canvas point (x, y): the start's circle (drawn on top) or a
  // goal's square, as large as overlays.js draws them; null when none is there.
  markerAt(x, y) {
    const m = this.model;
    const half = markerSize(this.renderer.view.scale) / 2 + 1; // (its outline included)
    if (m.start) {
      const [sx, sy] = this.renderer.center(m.start);
      if (Math.hypot(x - sx, y - sy) <= half) return { which: "start", index: null };
    }
    const goals = m.goals || [];
    for (let i = goals.length - 1; i >= 0; i--) { // the last drawn is on top
      const [gx, gy] = this.renderer.center(goals[i]);
      if (Math.abs(x - gx) <= half && Math.abs(y - gy) <= half) return { which: "goal", index: i };
    }
    return null;
  }

  wheel(e) {
    e.preventDefault();
    const [x, y] = this.point(e);
    const factor = Math.exp(-e.deltaY * (e.deltaMode === 1 ? 0.05 : 0.0015));
    this.renderer.zoomAt(x, y, factor);
  }

  showHover(cell) {
    this.hoverCell = cell;
    const m = this.model;
    if (!cell || !m.grid || !m.grid.inside(cell[0], cell[1])) {
      this.setHover("");
      return;
    }
    const [r, c] = cell;
    const k = r * m.grid.width + c;
    let text = `(${r}, ${c})`;
    const xy = cellXY(m, cell);
    if (xy) text += ` x ${xy[0]} m, y ${xy[1]} m`;
    const free = m.grid.free[k];
    // a cell the imported map left unknown is free or blocked as the import chose
    if (m.unknown?.[k]) text += free ? " unknown, free" : " unknown, blocked";
    else text += free ? " free" : " obstacle";
    if (m.cost && m.grid.free[k]) {
      text += Number.isFinite(m.cost[k]) ? ` · cost ${+m.cost[k].toFixed(2)}` : " · blocked (cost)";
    }
    if (sameCell(cell, m.start)) text += " · start";
    if (m.goals.some((g) => sameCell(cell, g))) text += " · goal";
    if (m.lta && m.grid.free[k]) text += ` · LTA ${+m.lta[k].toFixed(3)}`;
    this.setHover(text);
  }

  // The read-out, written only when it changes (a move within a cell, or a paint's events,
  // would otherwise make the browser lay it out and repaint it again).
  setHover(text) {
    if (this.hover.textContent !== text) this.hover.textContent = text;
  }
}
