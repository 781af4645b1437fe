// The map's colours: cells, walls and waves, the LTA heat ramp (inferno, dark = small) and
// the cost layer's terrain ramp, as 32-bit RGBA pixels (little-endian, as ImageData holds
// them) looked up from tables.

export const rgba = (r, g, b, a = 255) => ((a << 24) | (b << 16) | (g << 8) | r) >>> 0;

export const COLORS = {
  free: rgba(21, 27, 38),
  wall: rgba(91, 101, 120),
  wave: rgba(124, 242, 255),
  unreached: rgba(12, 14, 20),
  // cells the imported map left unknown (ROS -1): blocked ones, and ones imported as free
  unknown: rgba(70, 52, 92),
  unknownFree: rgba(38, 31, 52),
};

// inferno, sampled at 9 stops; the LUT interpolates 256 entries (dark = small LTA).
const INFERNO = [
  [0, 0, 4], [31, 12, 72], [85, 15, 109], [136, 34, 106], [186, 54, 85],
  [227, 89, 51], [249, 140, 10], [249, 201, 50], [252, 255, 164],
];

// 256 colours interpolated between the stops, as [r, g, b].
function ramp(stops) {
  return Array.from({ length: 256 }, (_, i) => {
    const x = (i / 255) * (stops.length - 1);
    const j = Math.min(stops.length - 2, Math.floor(x));
    const f = x - j;
    const [a, b] = [stops[j], stops[j + 1]];
    return [0, 1, 2].map((ch) => Math.round(a[ch] + f * (b[ch] - a[ch])));
  });
}

export const HEAT = Uint32Array.from(ramp(INFERNO), (rgb) => rgba(...rgb));
// Active cells over the heat map: the heat colour lifted towards white, so the wavefronts
// read as a shimmer on the landscape instead of hiding it.
const lift = (v) => Math.round(v + 0.4 * (255 - v));
export const HEAT_ACTIVE = HEAT.map((c) => rgba(lift(c & 255), lift((c >> 8) & 255), lift((c >> 16) & 255)));

// Heat starts a little above black so reached-but-far cells stay distinguishable from walls.
export const heatIndex = (t) => Math.max(0, Math.min(255, Math.round(24 + t * 231)));

// The cost layer: cost 1 is plain ground; 2 ... 254 run from moss through ochre to rust on a
// log scale (so a 1-9 brush and a 1-254 costmap both spread over the ramp); blocked (inf)
// cells are dark maroon. Exported for the page's legend and the brush swatch.
export const COST_STOPS = [[44, 66, 46], [96, 112, 44], [158, 128, 40], [178, 84, 38], [150, 40, 48]];
export const COST_MAX = 254;
const COST_RGB = ramp(COST_STOPS);
export const COST_RAMP = Uint32Array.from(COST_RGB, (rgb) => rgba(...rgb));
export const COST_BLOCKED = rgba(70, 16, 26);
const rampIndex = (v) =>
  Math.max(0, Math.min(255, Math.round((255 * Math.log(Math.max(1, v))) / Math.log(COST_MAX))));
// Whole costs (what the brushes and costmaps give) from a table: no log per cell per frame.
const WHOLE_INDEX = Uint8Array.from({ length: COST_MAX + 1 }, (_, v) => rampIndex(v));
export const costIndex = (v) => (Number.isInteger(v) && v <= COST_MAX ? WHOLE_INDEX[v] : rampIndex(v));
// "rgb(...)" of a cost (the brush swatch).
export const costCss = (v) => `rgb(${COST_RGB[costIndex(v)].join(", ")})`;

// Heat over a cost cell: the heat colour mixed with the terrain colour, so the costs stay
// visible under the LTA landscape.
const blend = (x, y) => Math.round(0.6 * x + 0.4 * y);
export const mix = (c, t) =>
  rgba(
    blend(c & 255, t & 255),
    blend((c >> 8) & 255, (t >> 8) & 255),
    blend((c >> 16) & 255, (t >> 16) & 255),
  );
