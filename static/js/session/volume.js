// A 3-D session (a grid of shape [depth, height, width], axis 0 up) seen one slice at a
// time: the slice's grid, markers, plan and LTA from the whole volume's, as pure functions.

import { Grid } from "../grid.js";
import { parseLta } from "./codec.js";

// [r, c] of a 3-D cell on slice z, or null (another slice).
export const onSlice = (cell, z) => (cell && cell[0] === z ? [cell[1], cell[2]] : null);

// The volume {depth, height, width, free} of a packed 3-D grid (null: not one).
export function volumeOf(grid, unpack) {
  const shape = grid?.shape;
  if (!grid?.packed || !Array.isArray(shape) || shape.length !== 3) return null;
  const [depth, height, width] = shape;
  return { depth, height, width, free: unpack(grid.packed, depth * height * width) };
}

export function sliceGrid({ height, width, free }, z) {
  const n = height * width;
  return new Grid(height, width, free.slice(z * n, (z + 1) * n));
}

// A 3-D plan's path and early stops on slice z, as [r, c].
export function slicePlan(plan, z) {
  if (!plan) return null;
  const cut = (cells) => (cells || []).filter((c) => c[0] === z).map((c) => [c[1], c[2]]);
  return { ...plan, path: cut(plan.path), early_stops: cut(plan.early_stops) };
}

export function sliceLta(lta3, { height, width }, z) {
  return lta3 ? parseLta({ lta: lta3[z] }, height, width) : null;
}

// Whether an STA3 frame fits the volume.
export const fitsVolume = (frame, v) =>
  !!v && frame.depth === v.depth && frame.height === v.height && frame.width === v.width;
