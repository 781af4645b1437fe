// The oscillatory neural field computed in the browser: Eq. 4 (STA) and Eq. 5 (LTA) of
// Lemmon (NIPS 1991), synchronous, on a 2-D grid (docs/design.md §1.2).  This is the
// literal update, written in the same float64 operations and in the same order as
// neurofield.core.reference_step, so its frames equal the core's NeuralField tick for tick
// (the browser tests compare them); it runs at any inhibition A, also below the period-2
// bound, where the LTA can go wrong.
//
// Cells are (row, col), (0, 0) at the top-left, stored row-major: index = row * cols + col.

// The 8 Moore moves in the core's order (lexicographic d_row, d_col): ties in the
// robot's ascent fall to the first of them, as in neurofield.core.
export const MOVES = [
  [-1, -1], [-1, 0], [-1, 1],
  [0, -1], [0, 1],
  [1, -1], [1, 0], [1, 1],
];

// The paper's default inhibition in 2-D, 2 * 3^2 (neurofield.core.default_inhibition(2)).
export const DEFAULT_INHIBITION = 18;

// The tight period-2 bound A >= K + 2y, K = 8 neighbours in 2-D (docs/design.md §1.4).
export function inhibitionBound(disturbance) {
  return 8 + 2 * disturbance;
}

// Whether the move d from (r, c) couples the two neurons: both free and, without corner
// cutting, a diagonal move needs both orthogonal cells free (docs/design.md §3).
function coupled(free, rows, cols, r, c, d, cornerCutting) {
  const rr = r + d[0];
  const cc = c + d[1];
  if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) return false;
  if (!free[r * cols + c] || !free[rr * cols + cc]) return false;
  if (!cornerCutting && d[0] !== 0 && d[1] !== 0) {
    return free[rr * cols + c] === 1 && free[r * cols + cc] === 1;
  }
  return true;
}

// Hop distances from the goal over coupled cells (-1 = unreachable): a neuron the wave can
// never reach, whatever A, since only the goal is driven and currents flow along couplings.
export function hops(free, rows, cols, goal, cornerCutting) {
  const n = rows * cols;
  const out = new Int32Array(n).fill(-1);
  const g = goal[0] * cols + goal[1];
  if (!free[g]) return out;
  out[g] = 0;
  const queue = [g];
  for (let head = 0; head < queue.length; head++) {
    const i = queue[head];
    const r = Math.floor(i / cols);
    const c = i - r * cols;
    for (const d of MOVES) {
      if (!coupled(free, rows, cols, r, c, d, cornerCutting)) continue;
      const k = (r + d[0]) * cols + c + d[1];
      if (out[k] < 0) {
        out[k] = out[i] + 1;
        queue.push(k);
      }
    }
  }
  return out;
}

export class Field {
  // free: Uint8Array(rows * cols), 1 = free (lambda = 1), 0 = obstacle (lambda = 0).
  constructor(free, rows, cols, goal, options = {}) {
    const { inhibition = DEFAULT_INHIBITION, disturbance = 1, cornerCutting = true } = options;
    if (!(inhibition > 0)) throw new RangeError(`inhibition: must be > 0, got ${inhibition}`);
    if (!(disturbance > 0 && disturbance <= 1)) {
      throw new RangeError(`disturbance: must be in (0, 1], got ${disturbance}`);
    }
    if (!free[goal[0] * cols + goal[1]]) throw new RangeError("goal: must be a free cell");
    this.free = free;
    this.rows = rows;
    this.cols = cols;
    this.goal = [goal[0], goal[1]];
    this.inhibition = inhibition;
    this.disturbance = disturbance;
    this.cornerCutting = cornerCutting;
    const n = rows * cols;
    // neighbour index per (move, neuron), -1 where the two are not coupled
    this.partner = new Int32Array(MOVES.length * n).fill(-1);
    for (let r = 0; r < rows; r++) {
      for (let c = 0; c < cols; c++) {
        MOVES.forEach((d, j) => {
          if (coupled(free, rows, cols, r, c, d, cornerCutting)) {
            this.partner[j * n + r * cols + c] = (r + d[0]) * cols + c + d[1];
          }
        });
      }
    }
    this.y = new Float64Array(n);
    this.y[goal[0] * cols + goal[1]] = disturbance;
    this.reset();
  }

  // Back to rest: x = w = 0 at tick 0.
  reset() {
    const n = this.rows * this.cols;
    this.tick = 0;
    this.sta = new Float64Array(n);
    this.lta = new Float64Array(n);
    this.firstActive = new Int32Array(n).fill(-1); // tick each neuron first fired
  }

  // Whether the period-2 theorem holds (then LTA = max(0, tick - hops)).
  get periodTwo() {
    return this.inhibition >= inhibitionBound(this.disturbance);
  }

  isActive(cell) {
    return this.sta[cell[0] * this.cols + cell[1]] > 0;
  }

  // One synchronous tick of Eq. 4 and Eq. 5.
  step() {
    const n = this.rows * this.cols;
    const f = new Float64Array(n);
    for (let i = 0; i < n; i++) f[i] = this.sta[i] > 0 ? 1 : 0;
    const next = new Float64Array(n);
    const moves = MOVES.length;
    const tick = this.tick + 1;
    for (let i = 0; i < n; i++) {
      if (!this.free[i]) continue; // lambda = 0: an obstacle never changes
      let lateral = 0;
      for (let j = 0; j < moves; j++) {
        const k = this.partner[j * n + i];
        if (k >= 0) lateral += f[k];
      }
      const drive = lateral - this.inhibition * f[i]; // sum over N_i of D_k f(x_k)
      const z = this.sta[i] + this.y[i] + drive;
      const x = Math.max(z, 0); // G
      next[i] = x;
      const on = x > 0 ? 1 : 0;
      this.lta[i] += Math.abs(on - f[i]); // Eq. 5: the LTA counts output toggles
      if (on && this.firstActive[i] < 0) this.firstActive[i] = tick;
    }
    this.sta = next;
    this.tick = tick;
  }

  // Tick until the neuron at cell is active (the paper's stop rule); false when it cannot
  // be reached or maxTicks pass first.  Like core's run_until_active: at once if active.
  runUntilActive(cell, maxTicks = 4 * this.rows * this.cols + 16) {
    if (this.isActive(cell)) return true;
    const h = hops(this.free, this.rows, this.cols, this.goal, this.cornerCutting);
    if (h[cell[0] * this.cols + cell[1]] < 0) return false;
    for (let t = 0; t < maxTicks; t++) {
      this.step();
      if (this.isActive(cell)) return true;
    }
    return false;
  }
}
