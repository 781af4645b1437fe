// What the car page and the main page draw of a car, in metres (ROS map_server's frame: x
// right, y up): its footprint at a pose (the rectangle centred on the pose, or the polygon
// `vehicle.footprint` in the vehicle's frame: x along the heading, y to its left), the
// path's runs of one gear, and the gears' colours.

export const FORWARD = [94, 200, 229];
export const REVERSE = [255, 138, 101];
// a session's car by its state (server.schemas.car.CAR_STATES)
export const CAR_STATE_COLOURS = {
  planning: "#c9d2e3",
  driving: "#5ad1ff",
  reached: "#4cd38a",
  blocked: "#ff5d73",
};

// The footprint's outline [m] at pose (x, y, theta): the polygon's vertices in order, or the
// rectangle's corners counter-clockwise from the rear right (core.vehicle.Vehicle.footprint).
export function footprint(vehicle, [x, y, theta]) {
  let local = vehicle.footprint;
  if (!local) {
    const hl = vehicle.length / 2;
    const hw = vehicle.width / 2;
    local = [
      [-hl, -hw],
      [hl, -hw],
      [hl, hw],
      [-hl, hw],
    ];
  }
  const c = Math.cos(theta);
  const s = Math.sin(theta);
  return local.map(([u, v]) => [x + c * u - s * v, y + s * u + c * v]);
}

// The vehicle's extent along its heading [m] (the polygon's, or the rectangle's length).
export function vehicleLength(vehicle) {
  if (!vehicle.footprint) return vehicle.length;
  const xs = vehicle.footprint.map((p) => p[0]);
  return Math.max(...xs) - Math.min(...xs);
}

// The path's runs of one gear: [{from, to, reverse}] over pose indices (a cusp's pose ends
// one run and starts the next); `reverse[i]` is the gear driven into pose i.
export function gearRuns(reverse) {
  const runs = [];
  let i = 0;
  while (i < reverse.length - 1) {
    const gear = reverse[i + 1];
    let j = i + 1;
    while (j < reverse.length && reverse[j] === gear) j++;
    runs.push({ from: i, to: j - 1, reverse: !!gear });
    i = j - 1;
  }
  return runs;
}

// Indices of the poses to draw the footprint at: the first, one every `spacing` metres of
// path, and the last.
export function footprintStops(poses, spacing) {
  if (poses.length === 0) return [];
  const stops = [0];
  let since = 0;
  for (let i = 1; i < poses.length; i++) {
    since += Math.hypot(poses[i][0] - poses[i - 1][0], poses[i][1] - poses[i - 1][1]);
    if (since >= spacing - 1e-12) {
      stops.push(i);
      since = 0;
    }
  }
  if (stops[stops.length - 1] !== poses.length - 1) stops.push(poses.length - 1);
  return stops;
}
