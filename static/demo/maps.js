// Starting maps for the demo: rows of "." (free) and "#" (wall), with a start and a goal.

// A seeded generator (mulberry32), so "Random" with the same seed gives the same map.
function mulberry32(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

// A wall across most of the map between the start (left) and the goal (right): the wave
// has to go round it, and so does the robot.
export function wallMap(rows, cols) {
  const grid = Array.from({ length: rows }, () => Array(cols).fill("."));
  const c = Math.floor(cols / 2);
  for (let r = Math.floor(rows / 6); r < rows; r++) grid[r][c] = "#";
  return {
    rows: grid.map((line) => line.join("")),
    start: [Math.floor(rows / 2), Math.floor(cols / 6)],
    goal: [Math.floor(rows / 2), cols - 1 - Math.floor(cols / 6)],
  };
}

export function blankMap(rows, cols, start, goal) {
  return { rows: Array(rows).fill(".".repeat(cols)), start, goal };
}

// Walls at random (density in [0, 1)), never on the start or the goal.
export function randomMap(rows, cols, density, seed, start, goal) {
  const next = mulberry32(seed);
  const lines = [];
  for (let r = 0; r < rows; r++) {
    let line = "";
    for (let c = 0; c < cols; c++) {
      const kept = (r === start[0] && c === start[1]) || (r === goal[0] && c === goal[1]);
      line += !kept && next() < density ? "#" : ".";
    }
    lines.push(line);
  }
  return { rows: lines, start, goal };
}
