// The view transform (CSS pixels): `view` = { scale (pixels a cell), ox, oy (the map's
// top-left corner) } over a canvas of `size` = { w, h, dpr }. A fitted view stays fitted
// as the canvas resizes until the user zooms or pans; then it keeps the cell under its
// centre.

export class Camera {
  constructor() {
    this.view = { scale: 8, ox: 0, oy: 0 };
    this.size = { w: 1, h: 1, dpr: 1 };
    this.fitted = false;
    this.autoFit = true; // until the user zooms or pans, resizes re-fit the map
  }

  // A new canvas size; true when the view is to be fitted again (to a grid).
  resize(w, h, dpr) {
    const old = this.size;
    if (this.fitted && !this.autoFit) {
      this.view.ox += (w - old.w) / 2;
      this.view.oy += (h - old.h) / 2;
    }
    this.size = { w, h, dpr };
    return !this.fitted || this.autoFit;
  }

  // The whole grid in the canvas, centred; false when there is nothing to fit yet.
  fit(grid) {
    if (!grid || this.size.w < 2) return false;
    const pad = 16;
    const scale = Math.max(
      0.05,
      Math.min((this.size.w - 2 * pad) / grid.width, (this.size.h - 2 * pad) / grid.height),
    );
    this.view.scale = scale;
    this.view.ox = (this.size.w - grid.width * scale) / 2;
    this.view.oy = (this.size.h - grid.height * scale) / 2;
    this.fitted = true;
    this.autoFit = true;
    return true;
  }

  zoomAt(x, y, factor) {
    const v = this.view;
    const next = Math.max(0.05, Math.min(96, v.scale * factor));
    const f = next / v.scale;
    v.ox = x - (x - v.ox) * f;
    v.oy = y - (y - v.oy) * f;
    v.scale = next;
    this.autoFit = false;
  }

  panBy(dx, dy) {
    this.view.ox += dx;
    this.view.oy += dy;
    this.autoFit = false;
  }

  // Cell (row, col) under canvas point (x, y) in CSS pixels; may lie outside the grid.
  cellAt(x, y) {
    const v = this.view;
    return [Math.floor((y - v.oy) / v.scale), Math.floor((x - v.ox) / v.scale)];
  }

  // The canvas point at the centre of cell [r, c].
  center([r, c]) {
    const v = this.view;
    return [v.ox + (c + 0.5) * v.scale, v.oy + (r + 0.5) * v.scale];
  }
}
