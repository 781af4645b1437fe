// The car page's problem: a 2-D grid in metres (ROS map_server's frame: x right, y up, row 0
// at the top, the lower-left corner at `origin`, (0, 0) but for a session's own frame), a
// start and a goal pose, the vehicle, and the answer of POST /api/car/plan with its field
// decoded.

// The most lattice states the server sends a field for (server.schemas.car.MAX_FIELD_STATES).
export const MAX_FIELD_STATES = 3_000_000;

export class CarModel {
  constructor() {
    this.resolution = 0.05;
    this.origin = [0, 0];
    this.blank(40, 60);
  }

  blank(height, width) {
    this.setGrid(new Uint8Array(height * width).fill(1), height, width, null);
  }

  // `free[r * width + c]` is 1 on a free cell; `mapName` the library map it came from.
  setGrid(free, height, width, mapName) {
    this.height = height;
    this.width = width;
    this.free = free;
    this.mapName = mapName;
    this.start = null;
    this.goal = null;
    this.clearPlan();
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

  clearPlan() {
    this.plan = null;
    this.field = null; // Float32Array (H * W * headings), C order
    this.fieldShape = null;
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

  isFree([r, c]) {
    return this.free[r * this.width + c] === 1;
  }

  paint([r, c], wall) {
    const i = r * this.width + c;
    const v = wall ? 0 : 1;
    if (this.free[i] === v) return false;
    this.free[i] = v;
    this.mapName = null;
    return true;
  }

  // The metres of a cell-unit point ([col, row] as fractions, row 0 at the top) and back.
  toWorld(col, row) {
    return [this.origin[0] + col * this.resolution, this.origin[1] + (this.height - row) * this.resolution];
  }

  toCells(x, y) {
    return [(x - this.origin[0]) / this.resolution, this.height - (y - this.origin[1]) / this.resolution];
  }

  // The origin as a body's field (none at (0, 0), the API's default).
  originField() {
    return this.origin[0] || this.origin[1] ? { origin: [...this.origin] } : {};
  }

  // The body of POST /api/car/plan for this problem (the field when it is small enough);
  // `goal`: the goal's tolerances ({position_tolerance, heading_tolerance}).
  body(vehicle, goal = {}) {
    const states = this.height * this.width * vehicle.headings;
    return {
      grid: { rows: this.rows() },
      resolution: this.resolution,
      ...this.originField(),
      vehicle: { ...vehicle },
      start: { ...this.start },
      goal: { ...this.goal },
      ...goal,
      include_field: states <= MAX_FIELD_STATES,
    };
  }

  // The body of POST /api/sessions for a session of this grid in this frame, and of PUT
  // /api/sessions/{id}/car for this problem on it.
  sessionBody() {
    return { grid: { rows: this.rows() }, resolution: this.resolution, ...this.originField() };
  }

  carBody(vehicle, goal = {}) {
    return { vehicle: { ...vehicle }, start: { ...this.start }, goal: { ...this.goal }, ...goal };
  }

  setPlan(answer) {
    const { field, ...rest } = answer;
    this.plan = rest;
    this.field = field ? decodeFloat32(field) : null;
    this.fieldShape = answer.field_shape || null;
  }

  // The field's value (cost to the goal [m], Infinity unreachable) at cell (r, c), bin b.
  fieldAt(r, c, b) {
    if (!this.field) return null;
    const [, w, bins] = this.fieldShape;
    return this.field[(r * w + c) * bins + b];
  }
}

export function decodeFloat32(text) {
  const bytes = Uint8Array.from(atob(text), (ch) => ch.charCodeAt(0));
  return new Float32Array(bytes.buffer, 0, bytes.length / 4); // little-endian, as every browser
}
