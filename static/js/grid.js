// The occupancy grid on the page: (row, col), (0, 0) top-left, 1 = free, 0 = obstacle.
// Wire format (docs/design.md §7.1): {"rows": ["..#.", ...]}, '.' free, '#' or '@' obstacle.

export class Grid {
  constructor(height, width, free = null) {
    this.height = height;
    this.width = width;
    this.free = free || new Uint8Array(height * width).fill(1);
  }

  static fromRows(rows) {
    const height = rows.length;
    const width = height ? rows[0].length : 0;
    const free = new Uint8Array(height * width);
    for (let r = 0; r < height; r++) {
      const row = rows[r];
      const base = r * width;
      for (let c = 0; c < width; c++) free[base + c] = row.charCodeAt(c) === 46 ? 1 : 0; // '.'
    }
    return new Grid(height, width, free);
  }

  toRows() {
    const rows = Array.from({ length: this.height });
    const chars = Array.from({ length: this.width });
    for (let r = 0; r < this.height; r++) {
      const base = r * this.width;
      for (let c = 0; c < this.width; c++) chars[c] = this.free[base + c] ? "." : "#";
      rows[r] = chars.join("");
    }
    return rows;
  }

  inside(r, c) {
    return r >= 0 && c >= 0 && r < this.height && c < this.width;
  }

  isFree(r, c) {
    return this.inside(r, c) && this.free[r * this.width + c] === 1;
  }

  set(r, c, free) {
    if (this.inside(r, c)) this.free[r * this.width + c] = free ? 1 : 0;
  }

  // Cells of a square brush of `size` cells centred on (r, c), clipped to the grid.
  brush(r, c, size) {
    const lo = -Math.floor((size - 1) / 2);
    const out = [];
    for (let dr = lo; dr < lo + size; dr++) {
      for (let dc = lo; dc < lo + size; dc++) {
        if (this.inside(r + dr, c + dc)) out.push([r + dr, c + dc]);
      }
    }
    return out;
  }
}

// Cells on the straight segment a -> b (Bresenham), so a fast drag paints a gap-free wall.
export function lineCells([r0, c0], [r1, c1]) {
  const out = [];
  const dr = Math.abs(r1 - r0);
  const dc = Math.abs(c1 - c0);
  const sr = r0 < r1 ? 1 : -1;
  const sc = c0 < c1 ? 1 : -1;
  let err = dc - dr;
  let r = r0;
  let c = c0;
  for (;;) {
    out.push([r, c]);
    if (r === r1 && c === c1) break;
    const e2 = 2 * err;
    if (e2 > -dr) { err -= dr; c += sc; }
    if (e2 < dc) { err += dc; r += sr; }
  }
  return out;
}

// Seeded random obstacles (mulberry32), so "density 0.25, seed 1" is the same map every time.
export function randomGrid(height, width, density, seed, keepFree = []) {
  let a = seed >>> 0;
  const rand = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const grid = new Grid(height, width);
  for (let i = 0; i < grid.free.length; i++) grid.free[i] = rand() < density ? 0 : 1;
  for (const cell of keepFree) if (cell) grid.set(cell[0], cell[1], true);
  return grid;
}

export const sameCell = (a, b) => !!a && !!b && a[0] === b[0] && a[1] === b[1];
