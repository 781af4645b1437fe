// MovingAI MAPF scenario files (.scen): after "version 1", one agent a line, tab-separated
// "bucket map width height start_x start_y goal_x goal_y optimal_length" (x the column, y the
// row); a k-agent instance is the first k lines (core.mapf.parse_scenario reads them alike).

export function parseScen(text, name = "scen") {
  const lines = text.split(/\r?\n/);
  let first = 0;
  if (lines.length && /^\s*version/i.test(lines[0])) {
    const version = lines[0].trim().split(/\s+/)[1];
    if (version !== "1" && version !== "1.0") throw new Error(`${name}: unsupported scenario version ${version} (expected 'version 1')`);
    first = 1;
  }
  const agents = [];
  let size = null;
  for (let i = first; i < lines.length; i++) {
    const line = lines[i];
    if (!line.trim()) continue;
    const fields = (line.includes("\t") ? line.split("\t") : line.trim().split(/\s+/)).map((f) => f.trim());
    if (fields.length !== 9) throw new Error(`${name}: line ${i + 1}: expected 9 tab-separated fields, got ${fields.length}`);
    const [width, height, sx, sy, gx, gy] = [2, 3, 4, 5, 6, 7].map((k) => Number(fields[k]));
    if (![width, height, sx, sy, gx, gy].every(Number.isInteger)) throw new Error(`${name}: line ${i + 1}: width, height and coordinates must be integers`);
    size ??= [height, width];
    agents.push({ start: [sy, sx], goal: [gy, gx] });
  }
  if (!agents.length) throw new Error(`${name}: no agents in the scenario`);
  return { agents, height: size[0], width: size[1] };
}
