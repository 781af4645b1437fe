// The robot's controller: it climbs the LTA from the start to the goal (the paper's Eq. 7,
// docs/design.md §4.1), with neurofield.core's tie rule, so it walks the same cells as
// core's plan(engine="field") on the same map.
//
// From cell p every legal neighbour m scores w_m - 1 and waiting scores w_p - 1 (chebyshev:
// every move costs 1).  Among moves tied with the best score the robot takes the one whose
// cell is nearest the goal in a straight line (squared Euclidean), then the one that
// repeats its last move, then the first in move order.

import { MOVES } from "neurofield-demo/field.js";

// Scores within this (relative) of the best are tied (core's TIE_TOLERANCE).
const TIE_TOLERANCE = 1e-10;

function legalMoves(free, rows, cols, cell, cornerCutting) {
  const out = [];
  MOVES.forEach((d, j) => {
    const r = cell[0] + d[0];
    const c = cell[1] + d[1];
    if (r < 0 || r >= rows || c < 0 || c >= cols || !free[r * cols + c]) return;
    if (!cornerCutting && d[0] !== 0 && d[1] !== 0) {
      if (!free[r * cols + cell[1]] || !free[cell[0] * cols + c]) return;
    }
    out.push({ j, cell: [r, c] });
  });
  return out;
}

// Climb lta (Float64Array, row-major) from start; returns { path, status, steps } with
// status "reached", "spurious" (a non-goal cell no neighbour beats: not reached by the
// wave, or a false maximum), "stuck" (waiting beats every move) or "steps".
export function climb(lta, free, rows, cols, start, goal, cornerCutting, maxSteps = 10000) {
  let cell = [start[0], start[1]];
  const path = [cell];
  let steps = 0;
  let prev = -1;
  for (;;) {
    if (cell[0] === goal[0] && cell[1] === goal[1]) return { path, status: "reached", steps };
    const legal = legalMoves(free, rows, cols, cell, cornerCutting);
    const here = lta[cell[0] * cols + cell[1]];
    if (legal.every((m) => here >= lta[m.cell[0] * cols + m.cell[1]])) {
      return { path, status: "spurious", steps };
    }
    if (steps >= maxSteps) return { path, status: "steps", steps };
    const scores = legal.map((m) => lta[m.cell[0] * cols + m.cell[1]] - 1);
    const best = Math.max(...scores, here - 1);
    const tol = TIE_TOLERANCE * Math.max(1, Math.abs(best));
    let pick = -1;
    let pickKey = null;
    scores.forEach((s, i) => {
      if (s < best - tol) return;
      const dr = legal[i].cell[0] - goal[0];
      const dc = legal[i].cell[1] - goal[1];
      const key = [dr * dr + dc * dc, legal[i].j === prev ? 0 : 1];
      if (pick < 0 || key[0] < pickKey[0] || (key[0] === pickKey[0] && key[1] < pickKey[1])) {
        pick = i;
        pickKey = key;
      }
    });
    steps += 1;
    if (pick < 0) return { path, status: "stuck", steps };
    prev = legal[pick].j;
    cell = legal[pick].cell;
    path.push(cell);
  }
}
