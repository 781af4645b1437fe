"""Jump point search: A* for the 2-D octile metric without corner cutting (MovingAI's rule).

Harabor and Grastien's jump point search (AAAI 2011), with the pruning rules for the
movement model of their ICAPS 2014 paper, where a diagonal move needs both orthogonally
adjacent cells free.  Uniform costs (straight 1, diagonal sqrt 2), one goal, no periodic
axes.  It expands only *jump points*; the cells between two of them are scanned, not
queued, so open areas and corridors cost a few reads per cell instead of a heap operation.

The rules, for the move ``p -> x`` in direction ``d``:

* straight ``d``: the successors are the jump in ``d`` and, for each side ``s`` (the two
  perpendicular unit moves) whose cell ``x + s`` is free while ``p + s`` is blocked (a
  *forced* neighbour: with ``p + s`` free, ``p -> x + s`` is a diagonal move, shorter than
  through ``x``), the jumps in ``s`` and in ``d + s``.  A straight jump stops at the goal
  or at a cell with a forced neighbour;
* diagonal ``d = v + h``: the jumps in ``v``, ``h`` and ``d`` (a diagonal move has no
  forced neighbours when corners may not be cut).  A diagonal jump stops at the goal or at
  a cell from which a straight jump in ``v`` or ``h`` finds a jump point.

Two optional inputs prepared once per map (:class:`~core.PathFinder` builds them):

* **jump tables** (:func:`jump_tables`): for each cell and straight direction, how far
  the straight scan from that cell runs before it meets a forced neighbour or a wall.
  Whether a cell has a forced neighbour for a direction depends only on the cell and the
  direction, so a straight jump becomes one read plus a look whether the goal lies on the
  ray before that point, and a diagonal jump one read per diagonal step;
* **landmarks** (ALT, Goldberg and Harrison 2005): exact distances from a few cells
  ``L``.  The metric is symmetric, so ``|d(L, y) - d(L, goal)| <= d(y, goal)`` (triangle
  inequality) and the largest of these and the octile distance is a consistent heuristic;
  in mazes it is far closer to the truth than the octile distance alone.

Without them (``plan``'s one-off queries) the scans read the grid cell by cell and the
heuristic is the octile distance.  The tests compare every length with the independent
Dijkstra, with and without each input.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ._astar import HEURISTIC_SLACK, _drop_first, _key, _scratch, _sift_up, quantum
from ._lattice import Lattice

SQRT2 = math.sqrt(2.0)
OCTILE_COSTS = np.array([SQRT2, 1.0, SQRT2, 1.0, 1.0, SQRT2, 1.0, SQRT2])  # moves(2) order
NO_TABLES = np.zeros((0, 4), dtype=np.int32)  # jps_search's "scan the grid" argument
SCAN_FIRST = 8  # cells a straight jump reads one by one before it reads the jump table
NO_LANDMARKS = np.zeros((0, 0))  # (cells, landmarks) distances; none: the octile distance


@numba.njit(cache=True, nogil=True, inline="always")
def _octile(p, goal_r, goal_c, width):
    """Octile distance to the goal (without slack)."""
    r = p // width
    dr = abs(r - goal_r)
    dc = abs(p - r * width - goal_c)
    return dc + (SQRT2 - 1.0) * dr if dr < dc else dr + (SQRT2 - 1.0) * dc


@numba.njit(cache=True, nogil=True, inline="always")
def _heuristic(p, goal_r, goal_c, width, landmarks, at_goal, lm_slack):
    """The larger of the octile distance and the landmark bounds less ``lm_slack``, less
    ``HEURISTIC_SLACK`` (as in ``_astar``).  ``at_goal[k]`` is landmark ``k``'s distance
    to the goal; a landmark that cannot reach ``p`` or the goal (inf) bounds nothing.
    Each bound less a constant is still consistent, and so is the largest of them;
    ``lm_slack`` covers the rounding of the distances' long sums."""
    h = _octile(p, goal_r, goal_c, width)
    for k in range(at_goal.size):
        a = landmarks[p, k]
        b = at_goal[k]
        if a < np.inf and b < np.inf:
            d = abs(a - b) - lm_slack
            if d > h:
                h = d
    return h - HEURISTIC_SLACK


@numba.njit(cache=True, nogil=True, inline="always")
def _forced(pfree, x, d, s):
    """Whether the cell ``x``, entered by the straight move ``d``, has a forced neighbour
    (``s`` one perpendicular unit move, the other is ``-s``)."""
    back = x - d
    return (pfree[x + s] and not pfree[back + s]) or (pfree[x - s] and not pfree[back - s])


@numba.njit(cache=True, nogil=True, inline="always")
def _table_index(d, width):
    """Row of the jump tables for the straight move ``d``: up, left, right, down."""
    if d == -width:
        return 0
    if d == -1:
        return 1
    if d == 1:
        return 2
    return 3


@numba.njit(cache=True, nogil=True)
def jump_tables(pfree, rows, cols):
    """``(cells, 4)`` int32: for a free cell ``x`` and straight direction ``t`` (up, left,
    right, down), ``k >= 0`` when the scan from ``x`` meets its first forced neighbour at
    ``x + k d``, else ``-n`` with ``n`` the free cells from ``x`` on before the wall (the
    padded layout of a ``rows x cols`` grid; blocked cells hold 0, never read)."""
    width = cols + 2
    out = np.zeros((pfree.size, 4), dtype=np.int32)
    for t in range(4):
        d = (-width, -1, 1, width)[t]
        s = 1 if t == 0 or t == 3 else width
        # walk each line against d, so the cell ahead is done first
        if t == 1 or t == 2:
            for r in range(1, rows + 1):
                for i in range(cols):
                    c = cols - i if d == 1 else 1 + i
                    x = r * width + c
                    _table_cell(pfree, out, t, x, d, s)
        else:
            for i in range(rows):
                r = rows - i if d == width else 1 + i
                for c in range(1, cols + 1):
                    x = r * width + c
                    _table_cell(pfree, out, t, x, d, s)
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _table_cell(pfree, out, t, x, d, s):
    if not pfree[x] or _forced(pfree, x, d, s):
        out[x, t] = 0
    elif not pfree[x + d]:
        out[x, t] = -1
    else:
        ahead = out[x + d, t]
        out[x, t] = ahead + 1 if ahead >= 0 else ahead - 1


@numba.njit(cache=True, nogil=True, inline="always")
def _jump_straight(pfree, tables, x, d, s, goal, goal_r, goal_c, width):
    """Scan from ``x`` (just entered by the move ``d``) on in direction ``d``; ``s`` is
    one perpendicular unit move (the other is ``-s``).  Returns ``(jump point, steps from
    the cell before x)`` or ``(-1, 0)``."""
    steps = 1
    # cell by cell first: most scans end within a few cells, and pfree is small enough
    # to stay in cache where a table read is a miss
    while tables.shape[0] == 0 or steps <= SCAN_FIRST:
        if not pfree[x]:
            return -1, 0
        if x == goal:
            return x, steps
        if _forced(pfree, x, d, s):
            return x, steps
        x += d
        steps += 1
    if not pfree[x]:
        return -1, 0
    k = tables[x, _table_index(d, width)]
    last = x + (k if k >= 0 else -k - 1) * d  # the jump point, or the last free cell
    # the goal lies on the ray before that cell (a row's run ends at its ghost column, so
    # a horizontal span holds only cells of x's row; a vertical one needs the column)
    if (x <= goal <= last or last <= goal <= x) and (d == 1 or d == -1 or (goal - x) % width == 0):
        return goal, (goal - x) // d + steps
    if k >= 0:
        return last, k + steps
    return -1, 0


@numba.njit(cache=True, nogil=True, inline="always")
def _jump_diagonal(pfree, tables, x, v, h, goal, goal_r, goal_c, width):
    """Step diagonally by ``v + h`` from ``x`` (both orthogonal cells free each time) to
    the first jump point: ``(jump point, diagonal steps)`` or ``(-1, 0)``."""
    d = v + h
    steps = 0
    while True:
        if not (pfree[x + v] and pfree[x + h] and pfree[x + d]):
            return -1, 0
        x += d
        steps += 1
        if x == goal:
            return x, steps
        if _jump_straight(pfree, tables, x + v, v, h, goal, goal_r, goal_c, width)[0] >= 0:
            return x, steps
        if _jump_straight(pfree, tables, x + h, h, v, goal, goal_r, goal_c, width)[0] >= 0:
            return x, steps


@numba.njit(cache=True, nogil=True, inline="always")
def _jump(pfree, tables, x, v, h, goal, goal_r, goal_c, width):
    """The jump from ``x`` by the move ``v + h`` (``v`` its row offset, ``h`` its column
    offset): ``(jump point or -1, cost)``."""
    if v != 0 and h != 0:
        y, k = _jump_diagonal(pfree, tables, x, v, h, goal, goal_r, goal_c, width)
        return y, k * SQRT2
    d = v + h
    side = width if v == 0 else 1  # a perpendicular unit move
    y, k = _jump_straight(pfree, tables, x + d, d, side, goal, goal_r, goal_c, width)
    return y, float(k)


@numba.njit(cache=True, nogil=True, inline="always")
def _direction(v, h, width):
    """Index (0-7, ``moves(2)`` order) of the move with row offset ``v``, column ``h``."""
    dr = (v > 0) - (v < 0)
    dc = (h > 0) - (h < 0)
    j = (dr + 1) * 3 + (dc + 1)
    return j - 1 if j > 4 else j


@numba.njit(cache=True, nogil=True)
def jps_search(
    pfree, width, start, goal, stamp, gen, g, direction, parent, inv_quantum, tables,
    landmarks, lm_slack,
):  # fmt: skip
    """JPS from padded ``start`` to padded ``goal`` on a 2-D padded grid of row stride
    ``width`` (ghost cells blocked).  Scratch arrays as in ``astar_search``; ``direction``
    holds the move (0-7) that reached each jump point, ``parent`` its jump-point parent.
    ``tables``: :func:`jump_tables` or ``NO_TABLES``; ``landmarks``: ``(cells, k)``
    distances from ``k`` landmarks or ``NO_LANDMARKS``, ``lm_slack`` what each landmark
    bound is lowered by (see ``_heuristic``).  Returns ``(path cells (k, 2)
    start..goal, g along them, jump points expanded)``; empty when unreachable."""
    vert = np.array([-width, -width, -width, 0, 0, width, width, width], dtype=np.int64)
    horz = np.array([-1, 0, 1, -1, 1, -1, 0, 1], dtype=np.int64)
    closed = gen + 1
    goal_r = goal // width
    goal_c = goal - goal_r * width
    at_goal = np.empty(landmarks.shape[1])
    for k in range(at_goal.size):
        at_goal[k] = landmarks[goal, k]
    cap = 1024
    hf = np.empty(cap, dtype=np.int64)
    hg = np.empty(cap)
    hn = np.empty(cap, dtype=np.int64)
    try_v = np.empty(8, dtype=np.int64)  # the moves to jump along from this expansion
    try_h = np.empty(8, dtype=np.int64)
    g[start] = 0.0
    direction[start] = -1
    parent[start] = -1
    stamp[start] = gen
    h0 = _heuristic(start, goal_r, goal_c, width, landmarks, at_goal, lm_slack)
    _sift_up(hf, hg, hn, 0, _key(h0, inv_quantum), 0.0, start)
    size = 1
    expanded = 0
    reached = False
    while size > 0:
        x = hn[0]
        gx = hg[0]
        size = _drop_first(hf, hg, hn, size)
        if stamp[x] == closed:
            continue
        stamp[x] = closed
        expanded += 1
        if x == goal:
            reached = True
            break
        dx = direction[x]
        nt = 0
        if dx < 0:  # the start: every direction
            for j in range(8):
                try_v[nt] = vert[j]
                try_h[nt] = horz[j]
                nt += 1
        elif vert[dx] != 0 and horz[dx] != 0:  # diagonal: its two components and itself
            pv, ph = vert[dx], horz[dx]
            try_v[0], try_h[0] = pv, 0
            try_v[1], try_h[1] = 0, ph
            try_v[2], try_h[2] = pv, ph
            nt = 3
        else:  # straight: on, and turns towards forced neighbours
            pv, ph = vert[dx], horz[dx]
            d = pv + ph
            try_v[0], try_h[0] = pv, ph
            nt = 1
            side = width if pv == 0 else 1
            for s in (side, -side):
                if pfree[x + s] and not pfree[x - d + s]:
                    sv, sh = (s, 0) if pv == 0 else (0, s)
                    try_v[nt], try_h[nt] = sv, sh
                    try_v[nt + 1], try_h[nt + 1] = pv + sv, ph + sh
                    nt += 2
        for i in range(nt):
            y, c = _jump(pfree, tables, x, try_v[i], try_h[i], goal, goal_r, goal_c, width)
            if y < 0 or stamp[y] == closed:
                continue
            gy = gx + c
            if stamp[y] != gen or gy < g[y]:
                g[y] = gy
                direction[y] = _direction(try_v[i], try_h[i], width)
                parent[y] = x
                stamp[y] = gen
                if size == hf.size:
                    hf = np.concatenate((hf, np.empty(size, dtype=np.int64)))
                    hg = np.concatenate((hg, np.empty(size)))
                    hn = np.concatenate((hn, np.empty(size, dtype=np.int64)))
                f = gy + _heuristic(y, goal_r, goal_c, width, landmarks, at_goal, lm_slack)
                _sift_up(hf, hg, hn, size, _key(f, inv_quantum), gy, y)
                size += 1
    if not reached:
        return np.empty((0, 2), dtype=np.int64), np.empty(0), expanded
    k = 1
    y = goal
    while parent[y] >= 0:
        y = parent[y]
        k += 1
    points = np.empty(k, dtype=np.int64)
    y = goal
    for i in range(k - 1, -1, -1):
        points[i] = y
        y = parent[y]
    cells, along = _fill_segments(points, g, width)
    return cells, along, expanded


@numba.njit(cache=True, nogil=True)
def _fill_segments(points, g, width):
    """Every cell (row, col of the grid) of the straight or diagonal segments between
    jump points, with the cost of the path up to it (``g`` at the jump points)."""
    total = 1
    for i in range(1, points.size):
        a = points[i - 1]
        b = points[i]
        total += max(abs(b // width - a // width), abs(b % width - a % width))
    cells = np.empty((total, 2), dtype=np.int64)
    along = np.empty(total)
    cells[0, 0] = points[0] // width - 1
    cells[0, 1] = points[0] % width - 1
    along[0] = 0.0
    n = 1
    for i in range(1, points.size):
        a = points[i - 1]
        b = points[i]
        ar, ac = a // width, a % width
        br, bc = b // width, b % width
        sr = (br > ar) - (br < ar)
        sc = (bc > ac) - (bc < ac)
        k = max(abs(br - ar), abs(bc - ac))
        step = SQRT2 if sr != 0 and sc != 0 else 1.0
        for t in range(1, k + 1):
            cells[n, 0] = ar + t * sr - 1
            cells[n, 1] = ac + t * sc - 1
            along[n] = g[a] + t * step if t < k else g[b]
            n += 1
    return cells, along


def jps_applies(lat: Lattice, costs: np.ndarray, goals: int) -> bool:
    """Whether jump point search covers the case: 2-D, no periodic axis, no corner
    cutting, one goal, every move allowed at the octile costs (straight 1, diagonal
    sqrt 2, in ``moves(2)`` order)."""
    return (
        lat.ndim == 2
        and not lat.wrap
        and not lat.corner_cutting
        and goals == 1
        and bool(np.array_equal(costs, OCTILE_COSTS))
    )


def landmark_slack(landmarks: np.ndarray) -> float:
    """What each landmark bound is lowered by: a distance ``D`` is a sum of at most ``D``
    moves (each costs >= 1), so its rounding error is below ``D**2 * 2**-53``; twice that
    (two distances per bound), doubled, plus ``HEURISTIC_SLACK``."""
    finite = landmarks[np.isfinite(landmarks)]
    top = float(finite.max()) if finite.size else 0.0
    return 4.0 * top * top * 2.0**-53 + HEURISTIC_SLACK


def jps_run(
    lat: Lattice, start, goal, tables=NO_TABLES, landmarks=NO_LANDMARKS, lm_slack=0.0
) -> tuple[np.ndarray | None, np.ndarray | None, int]:
    """:func:`jps_path` with the optional per-map inputs; also returns the jump points
    expanded."""
    scratch = _scratch(lat.size)
    width = int(lat.strides[0])
    cells, along, expanded = jps_search(
        lat.pfree,
        width,
        lat.index(start),
        lat.index(goal),
        scratch.stamp,
        scratch.next_gen(),
        scratch.g,
        scratch.move,
        scratch.parent(),
        1.0 / quantum(1.0, lat.n_free, SQRT2),
        tables,
        landmarks,
        lm_slack,
    )
    if along.size == 0:
        return None, None, int(expanded)
    return cells, along, int(expanded)


def jps_path(lat: Lattice, start, goal) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Like :func:`~core._astar.astar_path` for one goal on a 2-D lattice without corner
    cutting or periodic axes, under the octile metric."""
    if lat.ndim != 2 or lat.wrap or lat.corner_cutting:
        raise ValueError("jps_path: needs a 2-D lattice without periodic axes or corner cutting")
    cells, along, _ = jps_run(lat, start, goal)
    return cells, along
