// What each side shows at one slider position, from the trace's per-cell arrays (flat, C
// order): the field's neurons fired and active at a tick, a search's closed and open cells
// after some expansions. The counts are the page's own, from the cells it draws; the
// answer's summaries (active_by_tick, open_sizes) are what the tests compare them with.

export const NONE = 0;
export const FIRED = 1; // fired before, silent at this tick
export const ACTIVE = 2; // active at this tick (period 2: fired at f, active at f, f + 2, ...)
export const OPEN = 1;
export const CLOSED = 2;
export const CURRENT = 3; // the cell closed last

// The tick (or expansion) shown at slider position p of P for a run of n.
export function share(p, P, n) {
  if (P <= 0) return n;
  return Math.floor((p * n) / P);
}

// The field at `tick`: a state per cell and the counts.
export function fieldFrame(fire, tick, out) {
  let active = 0;
  let fired = 0;
  for (let i = 0; i < fire.length; i++) {
    const f = fire[i];
    if (f <= 0 || f > tick) {
      out[i] = NONE;
    } else if ((tick - f) % 2 === 0) {
      out[i] = ACTIVE;
      active++;
      fired++;
    } else {
      out[i] = FIRED;
      fired++;
    }
  }
  return { active, fired };
}

// A search after `step` expansions: a state per cell and the counts. A cell is closed when
// its place in the order is below step, open when it entered the open set by then.
export function searchFrame(search, step, out) {
  const { opened, closed } = search;
  let open = 0;
  let done = 0;
  for (let i = 0; i < opened.length; i++) {
    const c = closed[i];
    if (c >= 0 && c < step) {
      out[i] = c === step - 1 ? CURRENT : CLOSED;
      done++;
    } else if (opened[i] >= 0 && opened[i] <= step) {
      out[i] = OPEN;
      open++;
    } else {
      out[i] = NONE;
    }
  }
  return { expanded: done, open };
}
