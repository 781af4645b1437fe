// The plan's walking robot on the page: where it is along its path at a time, at a number
// of cells a second.

export class Walk {
  constructor(path, cellsPerSecond) {
    this.path = path;
    this.t0 = performance.now();
    this.cellsPerSecond = cellsPerSecond;
  }

  // { cell: [r, c] (between cells as it moves), done }.
  position() {
    const t = ((performance.now() - this.t0) / 1000) * this.cellsPerSecond;
    const path = this.path;
    const last = path.length - 1;
    if (t >= last) return { cell: path[last], done: true };
    const i = Math.floor(t);
    const f = t - i;
    const [a, b] = [path[i], path[i + 1]];
    return { cell: [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])], done: false };
  }
}
