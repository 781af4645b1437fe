// The server's configuration (GET /api/config, contract C1): the lists of metrics, engines,
// selections and LTA noise models, the session defaults, the slider ranges, the inhibition
// bound, the map-name pattern and the limits. The page reads every one of them from here
// and defines none itself.

import { api } from "./api.js";

let current = null;

export async function loadConfig() {
  current = await api.config();
  return current;
}

export function config() {
  if (!current) throw new Error("the page's configuration is not loaded yet");
  return current;
}

// The period-2 bound on the inhibition A for disturbance y on a sheet of `ndim` axes
// ("A >= 3^N - 1 + 2y"): the server serves it for its sessions' N and the default y; the
// bound grows by 2 per unit of y, and by the 3^N - 3^N0 neighbours a cell has more (a 3-D
// session's N = 3: 26 neighbours instead of 8).
export function inhibitionBound(y, ndim = config().inhibition_bound.ndim) {
  const c = config();
  const served = c.inhibition_bound;
  return served.value + 2 * (y - c.defaults.disturbance) + (3 ** ndim - 3 ** served.ndim);
}

// The inhibition slider's range on a sheet of `ndim` axes: the served range (for the
// served N) with its top scaled by the neighbour count, so it spans as many bounds (the
// 3-D default A = 2 * 3^3 = 54 fits).
export function inhibitionRange(ndim) {
  const c = config();
  const range = c.ranges.inhibition;
  const n0 = c.inhibition_bound.ndim;
  if (ndim === n0) return range;
  return { ...range, max: Math.ceil((range.max * (3 ** ndim - 1)) / (3 ** n0 - 1)) };
}

// Set a range input's min / max / step from a served range.
export function applyRange(input, range) {
  for (const key of ["min", "max", "step"]) {
    if (range[key] != null) input[key] = String(range[key]);
  }
}

// Fill a <select> with the served names (keeping any extra options, e.g. "custom").
export function fillSelect(select, names, describe = (n) => n) {
  const extra = [...select.options].filter((o) => o.dataset.extra === "true");
  select.replaceChildren(...names.map((name) => {
    const opt = document.createElement("option");
    opt.value = name;
    opt.textContent = describe(name);
    return opt;
  }), ...extra);
}
