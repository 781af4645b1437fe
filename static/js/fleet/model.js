// The fleet page's instance: a grid (free cells), agents as start/goal pairs, and the plan
// POST /api/mapf returned for them. Cells are [row, col] with (0, 0) top-left, like the API.

// A small seeded generator (mulberry32): the same seed gives the same random agents.
export function rng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

function shuffle(items, random) {
  for (let i = items.length - 1; i > 0; i--) {
    const j = Math.floor(random() * (i + 1));
    [items[i], items[j]] = [items[j], items[i]];
  }
  return items;
}

const same = (a, b) => a != null && b != null && a[0] === b[0] && a[1] === b[1];

export class FleetModel {
  constructor() {
    this.blank(24, 24);
  }

  // A blank grid to paint on (no library map behind it).
  blank(height, width) {
    this.setGrid(new Uint8Array(height * width).fill(1), height, width, null);
  }

  // `free[r * width + c]` is 1 on a free cell; `mapName` a library map while unedited.
  setGrid(free, height, width, mapName) {
    this.height = height;
    this.width = width;
    this.free = free;
    this.mapName = mapName;
    this.agents = [];
    this.pending = null; // a start waiting for its goal
    this.plan = null;
  }

  loadRows(rows, name) {
    const height = rows.length;
    const width = rows[0].length;
    const free = new Uint8Array(height * width);
    rows.forEach((row, r) => {
      for (let c = 0; c < width; c++) free[r * width + c] = row[c] === "." ? 1 : 0;
    });
    this.setGrid(free, height, width, name);
  }

  inside([r, c]) {
    return r >= 0 && c >= 0 && r < this.height && c < this.width;
  }

  isFree(cell) {
    return this.inside(cell) && this.free[cell[0] * this.width + cell[1]] === 1;
  }

  rows() {
    const out = [];
    for (let r = 0; r < this.height; r++) {
      let row = "";
      for (let c = 0; c < this.width; c++) row += this.free[r * this.width + c] ? "." : "#";
      out.push(row);
    }
    return out;
  }

  changed() {
    this.plan = null;
  }

  // Paint `cell` a wall (wall = true) or free; agents standing or heading there leave.
  paint(cell, wall) {
    if (!this.inside(cell)) return false;
    const k = cell[0] * this.width + cell[1];
    const value = wall ? 0 : 1;
    if (this.free[k] === value) return false;
    this.free[k] = value;
    this.mapName = null; // edited: the page sends its rows from now on
    if (wall) {
      this.agents = this.agents.filter((a) => !same(a.start, cell) && !same(a.goal, cell));
      if (same(this.pending, cell)) this.pending = null;
    }
    this.changed();
    return true;
  }

  // Set one cell free (or a wall) and keep the agents and the plan (a live run: the server
  // replans them).
  setFree(cell, free) {
    if (!this.inside(cell)) return;
    this.free[cell[0] * this.width + cell[1]] = free ? 1 : 0;
    this.mapName = null;
  }

  // Scatter walls on `fraction` of the free cells none of the agents uses.
  randomWalls(fraction, seed) {
    const random = rng(seed);
    const used = new Set(this.agents.flatMap((a) => [a.start, a.goal]).map(([r, c]) => r * this.width + c));
    if (this.pending) used.add(this.pending[0] * this.width + this.pending[1]);
    for (let k = 0; k < this.free.length; k++) {
      if (this.free[k] && !used.has(k) && random() < fraction) this.free[k] = 0;
    }
    this.mapName = null;
    this.changed();
  }

  // A click in "place agents" mode: a start, then its goal. Clicking an agent's start or
  // goal (with no start pending) removes that agent. Returns a sentence for the user.
  click(cell) {
    if (!this.isFree(cell)) return { ok: false, say: "that cell is a wall: agents need free cells" };
    if (this.pending == null) {
      const hit = this.agents.findIndex((a) => same(a.start, cell) || same(a.goal, cell));
      if (hit >= 0) {
        this.agents.splice(hit, 1);
        this.changed();
        return { ok: true, say: `agent ${hit} removed` };
      }
      this.pending = cell;
      return { ok: true, say: "now click its goal" };
    }
    if (same(this.pending, cell)) {
      this.pending = null;
      return { ok: true, say: "start dropped" };
    }
    if (this.agents.some((a) => same(a.goal, cell))) {
      return { ok: false, say: "another agent already has that goal: pick another cell" };
    }
    this.agents.push({ start: this.pending, goal: cell });
    this.pending = null;
    this.changed();
    return { ok: true, say: `agent ${this.agents.length - 1} placed` };
  }

  clearAgents() {
    this.agents = [];
    this.pending = null;
    this.changed();
  }

  // The connected part (4-neighbours) of every free cell: `label[k]`, -1 on walls.
  components() {
    const { height, width, free } = this;
    const label = new Int32Array(free.length).fill(-1);
    const queue = new Int32Array(free.length);
    let next = 0;
    for (let s = 0; s < free.length; s++) {
      if (!free[s] || label[s] >= 0) continue;
      label[s] = next;
      let head = 0;
      let tail = 0;
      queue[tail++] = s;
      while (head < tail) {
        const k = queue[head++];
        const r = Math.floor(k / width);
        const c = k % width;
        const around = [r > 0 ? k - width : -1, c < width - 1 ? k + 1 : -1, r < height - 1 ? k + width : -1, c > 0 ? k - 1 : -1];
        for (const u of around) {
          if (u >= 0 && free[u] && label[u] < 0) {
            label[u] = next;
            queue[tail++] = u;
          }
        }
      }
      next++;
    }
    return label;
  }

  // `n` agents with distinct random free starts and distinct random goals, each goal in
  // its start's connected part (so every goal is reachable); the same seed, the same agents.
  randomAgents(n, seed) {
    const random = rng(seed);
    const label = this.components();
    const cells = [];
    for (let k = 0; k < this.free.length; k++) if (this.free[k]) cells.push(k);
    if (n > cells.length) throw new Error(`N: at most ${cells.length} agents fit on the free cells, got ${n}`);
    const starts = shuffle(cells.slice(), random);
    const goals = shuffle(cells.slice(), random);
    const taken = new Uint8Array(this.free.length);
    const agents = [];
    for (const s of starts) {
      if (agents.length === n) break;
      const at = goals.findIndex((g) => !taken[g] && label[g] === label[s]);
      if (at < 0) continue; // its part has no goal left: this start is not used
      const g = goals[at];
      goals.splice(at, 1);
      taken[g] = 1;
      agents.push({ start: [Math.floor(s / this.width), s % this.width], goal: [Math.floor(g / this.width), g % this.width] });
    }
    if (agents.length < n) throw new Error(`N: only ${agents.length} agents fit with reachable goals`);
    this.agents = agents;
    this.pending = null;
    this.changed();
  }

  // The first `n` agents of a parsed scenario (scen.js), checked against this grid.
  scenarioAgents(scen, n) {
    if (scen.height !== this.height || scen.width !== this.width) {
      throw new Error(`the scenario is for a ${scen.height} × ${scen.width} map, this one is ${this.height} × ${this.width}`);
    }
    if (n > scen.agents.length) throw new Error(`N: the scenario has ${scen.agents.length} agents, ${n} were asked for`);
    const agents = scen.agents.slice(0, n);
    const bad = agents.findIndex((a) => !this.isFree(a.start) || !this.isFree(a.goal));
    if (bad >= 0) throw new Error(`agent ${bad} of the scenario starts or ends on a wall of this map`);
    this.agents = agents.map((a) => ({ start: [...a.start], goal: [...a.goal] }));
    this.pending = null;
    this.changed();
  }

  // The POST /api/mapf body for this instance.
  body(solver, timeLimit) {
    const grid = this.mapName != null ? { map: this.mapName } : { grid: { rows: this.rows() } };
    return {
      ...grid,
      agents: this.agents.map((a) => ({ start: a.start, goal: a.goal })),
      solver,
      time_limit: timeLimit,
    };
  }

  // Agent i's cell at tick t (integer or not: between two ticks, on the way between two
  // cells); after its path ends an agent stays on its goal.
  position(i, t) {
    const path = this.plan.paths[i];
    const last = path.length - 1;
    const a = Math.min(Math.floor(t), last);
    const b = Math.min(a + 1, last);
    const f = Math.min(Math.max(t - a, 0), 1);
    if (a === b || f === 0) return [path[a][0], path[a][1]];
    return [path[a][0] + (path[b][0] - path[a][0]) * f, path[a][1] + (path[b][1] - path[a][1]) * f];
  }
}
