// What a partial redraw may cover: the canvas rectangle (device pixels) over a box of
// changed cells, or null for the whole canvas.

// The canvas rectangle {x, y, w, h} to redraw for damage `box` (cells), or null: the whole
// canvas (anything else changed since the last draw, or the box covers much of it).
// Everything is drawn again inside it, overlays too, so its pixels are those of a full
// redraw; a view zoomed out far draws a mip's pixel over 2**s cells: whole blocks.
// `r`: the renderer (its canvas, view, size, surface, last drawn view, layers, model).
export function clipOf(r, box) {
  const was = r.drawn;
  const v = r.view;
  const { w, h, dpr } = r.size;
  const canvas = r.canvas;
  if (!box || box === "all" || !was || !r.surface || r.surface.full) return null;
  if (was.surface !== r.surface || was.scale !== v.scale || was.ox !== v.ox || was.oy !== v.oy) return null;
  if (was.w !== w || was.h !== h || was.dpr !== dpr) return null;
  if (was.canvas[0] !== canvas.width || was.canvas[1] !== canvas.height) return null;
  const f = 2 ** Math.max(0, ...r.surface.levels.filter((s) => v.scale * dpr * 2 ** s <= 1));
  const r0 = Math.floor(box.r0 / f) * f;
  const c0 = Math.floor(box.c0 / f) * f;
  const r1 = Math.ceil(box.r1 / f) * f;
  const c1 = Math.ceil(box.c1 / f) * f;
  const pad = 2; // device pixels: rounding, and the 1-px border around the map
  const device = ([a, b, c, d]) => [
    Math.max(0, Math.floor(a * dpr) - pad),
    Math.max(0, Math.floor(b * dpr) - pad),
    Math.min(canvas.width, Math.ceil(c * dpr) + pad),
    Math.min(canvas.height, Math.ceil(d * dpr) + pad),
  ];
  const [x0, y0, x1, y1] = device([
    v.ox + c0 * v.scale, v.oy + r0 * v.scale, v.ox + c1 * v.scale, v.oy + r1 * v.scale,
  ]);
  if (x1 <= x0 || y1 <= y0) return { x: 0, y: 0, w: 0, h: 0 }; // off screen: nothing to draw
  const shapes = shapesOf(r);
  if (!shapes) return null;
  for (const shape of shapes) {
    const [a, b, c, e] = device(shape);
    if (a < x1 && c > x0 && b < y1 && e > y0) return null;
  }
  // a big part of the canvas: redraw it all (a whole opaque redraw spares the browser
  // keeping the old pixels)
  if ((x1 - x0) * (y1 - y0) * 4 > canvas.width * canvas.height) return null;
  return { x: x0, y: y0, w: x1 - x0, h: y1 - y0 };
}

// The antialiased shapes' boxes (CSS pixels): a marker, the path, the map's border drawn
// under a clip come out a shade different at their edges, so a part that touches one is
// redrawn whole. Null: a layer may draw anywhere.
function shapesOf(r) {
  const g = r.model?.grid;
  if (!g) return null;
  const v = r.view;
  const [mx0, my0] = [v.ox - 1, v.oy - 1];
  const [mx1, my1] = [v.ox + g.width * v.scale + 1, v.oy + g.height * v.scale + 1];
  const shapes = [
    [mx0, my0, mx1, my0 + 1], [mx0, my1 - 1, mx1, my1], // the border
    [mx0, my0, mx0 + 1, my1], [mx1 - 1, my0, mx1, my1],
  ];
  for (const layer of r.layers) {
    const boxes = layer.boxes ? layer.boxes(r) : null;
    if (!boxes) return null;
    shapes.push(...boxes);
  }
  return shapes;
}
