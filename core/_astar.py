"""A*: the cheapest path from one start to the nearest goal (docs/design.md §10.6).

It searches forward from the start on the padded flat layout of
:class:`~core._lattice.Lattice` (the moves, periodic ghosts and corner rule every engine
uses) and stops when it closes a goal, so it touches a small part of the grid where a
Dijkstra field touches all of it.  It gives a path and its cost, no LTA.

**The heuristic.**  For a cell whose wrapped distances to a goal along the axes, sorted
largest first, are ``d_1 >= d_2 >= ... >= d_N``, it is ``h = sum_k w_k d_k`` with weights
``w_1 >= w_2 >= ... >= 0`` built from the kernel: let ``m_k`` be the cheapest allowed move
changing ``k`` axes and ``M_k = min_{j >= k} m_j``; then ``w_k = min(w_{k-1}, M_k -
W_{k-1})``, ``W_k = w_1 + ... + w_k``.  So ``W_k <= m_j`` for every allowed move changing
``j >= k`` axes.  ``h`` is the largest of the linear forms ``sum_k w_k d_pi(k)`` over
permutations ``pi`` (rearrangement inequality); a move changing ``j`` axes changes each
``d`` by at most one and each form by at most ``W_j``, which is at most the move's cost.  So
``h`` is consistent (and admissible): A* with a closed set returns an optimal path.  The
presets give octile distance ``sum_k (sqrt(k) - sqrt(k - 1)) d_k`` (sqrt 2 - 1 on the
shorter axis in 2-D), chebyshev ``d_1``, manhattan ``d_1 + ... + d_N``, and for
``diagonal`` ``d_1``.  Restricting moves (corner rule, obstacles) only raises true costs;
with several goals ``h`` is the smallest over them (still consistent).  ``h`` is lowered by
``1e-9`` of the cheapest move everywhere, the goals included (a constant shift keeps it
consistent and changes no order of ``f``) so that rounding cannot make it overestimate.

Ties in ``f = g + h`` go to the larger ``g`` (the node nearer the goal), which on open
maps walks straight down a corridor of equal ``f`` instead of widening it.  ``f`` is
compared in quanta of 1e-9 of the cheapest step: the same moves summed in another order
differ in their last bits, and unrounded those bits, not ``g``, would break the ties (an
open 100 x 100 grid closed 2550 cells for a 100-cell path, now 100).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numba
import numpy as np

from ._exact import _sides_free
from ._lattice import Lattice, move_array

# h is lowered by this fraction of the cheapest move (additively, so ties in f stay ties and
# the tie-break toward larger g keeps working): float rounding cannot make it overestimate
HEURISTIC_SLACK = 1e-9


def heuristic_weights(costs: np.ndarray, ndim: int) -> np.ndarray:
    """The weights ``w_1 >= ... >= w_N >= 0`` of the module's heuristic (float64 (ndim,)).

    ``costs`` are the move costs in ``moves(ndim)`` order (inf = forbidden).

    >>> from neurofield.core._metrics import metric_kernel, move_costs
    >>> heuristic_weights(move_costs(metric_kernel("octile")), 2).round(4).tolist()
    [1.0, 0.4142]
    >>> heuristic_weights(move_costs(metric_kernel("manhattan", 3)), 3).tolist()
    [1.0, 1.0, 1.0]
    >>> heuristic_weights(move_costs(metric_kernel("chebyshev")), 2).tolist()
    [1.0, 0.0]
    """
    changed = np.abs(move_array(ndim)).sum(axis=1)
    cheapest = np.full(ndim + 1, np.inf)  # m_k, index k = axes changed
    for k, c in zip(changed, costs, strict=True):
        cheapest[k] = min(cheapest[k], c)
    weights = np.zeros(ndim)
    total = 0.0
    previous = np.inf  # w_0: no bound from concavity on w_1
    for k in range(1, ndim + 1):
        bound = cheapest[k:].min()  # M_k (inf: no allowed move changes k or more axes)
        weights[k - 1] = min(previous, bound - total)
        total += weights[k - 1]
        previous = weights[k - 1]
    return weights


@numba.njit(cache=True, nogil=True, inline="always")
def _before(ka, ga, kb, gb):
    """Heap order: smaller key (quantised f) first, then larger g."""
    return ka < kb or (ka == kb and ga > gb)


@numba.njit(cache=True, nogil=True, inline="always")
def _key(f, inv_quantum):
    """``f`` in whole quanta: sums of the same moves in another order differ in their last
    bits, and without rounding those bits, not ``g``, would order a plateau of equal ``f``."""
    return np.int64(f * inv_quantum + 0.5)


@numba.njit(cache=True, nogil=True, inline="always")
def _sift_up(hf, hg, hn, i, f, g, node):
    """Place ``(f, g, node)`` at slot ``i`` of the heap and move it up to its place."""
    while i > 0:
        parent = (i - 1) >> 1
        if not _before(f, g, hf[parent], hg[parent]):
            break
        hf[i] = hf[parent]
        hg[i] = hg[parent]
        hn[i] = hn[parent]
        i = parent
    hf[i] = f
    hg[i] = g
    hn[i] = node


@numba.njit(cache=True, nogil=True, inline="always")
def _drop_first(hf, hg, hn, size):
    """Remove the heap's first entry (read by the caller beforehand); returns the size."""
    size -= 1
    if size == 0:
        return 0
    f, g, node = hf[size], hg[size], hn[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and _before(hf[right], hg[right], hf[child], hg[child]):
            child = right
        if not _before(hf[child], hg[child], f, g):
            break
        hf[i] = hf[child]
        hg[i] = hg[child]
        hn[i] = hn[child]
        i = child
    hf[i] = f
    hg[i] = g
    hn[i] = node
    return size


@numba.njit(cache=True, nogil=True, inline="always")
def _plain_2d(pshape, periodic, goal_cells):
    """The common case ``_heuristic`` and the main loops shortcut: 2-D, one goal, no
    periodic axis."""
    return pshape.size == 2 and goal_cells.shape[0] == 1 and not (periodic[0] or periodic[1])


@numba.njit(cache=True, nogil=True, inline="always")
def _heuristic_2d(dr, dc, weights, scale, slack):
    """``_heuristic`` of the plain 2-D case from the absolute row and column gaps."""
    if dr < dc:
        dr, dc = dc, dr
    return (weights[0] * dr + weights[1] * dc) * scale - slack


@numba.njit(cache=True, nogil=True, inline="always")
def _heuristic(p, goal_cells, pshape, strides, periodic, weights, scale, slack, gaps):
    """``h`` of padded cell ``p`` (see the module docstring), times ``scale``, less
    ``slack`` (everywhere, the goal included: a constant shift changes no order)."""
    ndim = pshape.size
    if _plain_2d(pshape, periodic, goal_cells):
        r = p // strides[0]  # the common case, with one division
        dr = abs(r - 1 - goal_cells[0, 0])
        dc = abs(p - r * strides[0] - 1 - goal_cells[0, 1])
        return _heuristic_2d(dr, dc, weights, scale, slack)
    best = np.inf
    for g in range(goal_cells.shape[0]):
        rest = p
        for a in range(ndim):
            v = rest // strides[a]
            rest -= v * strides[a]
            d = abs(v - 1 - goal_cells[g, a])
            if periodic[a]:
                n = pshape[a] - 2
                if n - d < d:
                    d = n - d
            # insertion into gaps[:a], largest first
            i = a
            while i > 0 and gaps[i - 1] < d:
                gaps[i] = gaps[i - 1]
                i -= 1
            gaps[i] = d
        h = 0.0
        for a in range(ndim):
            h += weights[a] * gaps[a]
        if h < best:
            best = h
    return best * scale - slack


@numba.njit(cache=True, nogil=True)
def _expand(
    hf, hg, hn, size, pfree, canon, wrap, off, side_start, side_off, costs, cell_cost,
    pshape, strides, periodic, goals, goal_cells, weights, scale, slack, inv_quantum,
    stamp, gen, g, move, gaps, deltas, trace_open, trace_closed, trace_count,
):  # fmt: skip
    """A*'s main loop (see ``astar_search``) until a goal is closed (returns its index),
    the heap runs dry (-1) or may not hold one more expansion (-2; call again after
    growing it).  Returns ``(heap size, that code)``.  ``trace_*``: see ``astar_search``."""
    nm = off.size
    tracing = trace_closed.size > 0
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    has_cell_cost = cell_cost.size > 0
    closed = gen + 1
    # plain 2-D: a neighbour's heuristic from the expanded cell's row and column (one
    # division per expansion instead of one per neighbour)
    plain = _plain_2d(pshape, periodic, goal_cells)
    s0 = strides[0]
    gr = goal_cells[0, 0] + 1  # the goal's padded row and column
    gc = goal_cells[0, -1] + 1
    # a move with exactly two cells on the way (every 2-D diagonal) is checked directly
    side_a = np.zeros(nm, dtype=np.int64)
    side_b = np.zeros(nm, dtype=np.int64)
    sides = np.zeros(nm, dtype=np.int64)
    for j in range(nm):
        sides[j] = side_start[j + 1] - side_start[j]
        if sides[j] == 2:
            side_a[j] = side_off[side_start[j]]
            side_b[j] = side_off[side_start[j] + 1]
    while size > 0:
        if size + nm > hf.size:
            return size, -2
        p = hn[0]
        gp = hg[0]
        size = _drop_first(hf, hg, hn, size)
        if stamp[p] == closed:
            continue  # a stale entry: p was closed with a smaller g
        stamp[p] = closed
        if tracing:  # the expansion trace (astar_search): p is the trace_count-th closed
            trace_closed[p] = trace_count[0]
            trace_count[0] += 1
        for q in goals:
            if q == p:
                return size, p
        row = p // s0 if plain else 0
        col = p - row * s0
        for j in range(nm):
            q = p + off[j]
            if wrap:
                q = canon[q]
            if not pfree[q] or stamp[q] == closed:
                continue
            if corner and sides[j] > 0:
                if sides[j] == 2:
                    if not (pfree[p + side_a[j]] and pfree[p + side_b[j]]):
                        continue
                elif not _sides_free(pfree, p, 1, j, side_start, side_off):
                    continue
            c = costs[j] * cell_cost[q] if has_cell_cost else costs[j]
            gq = gp + c
            if stamp[q] != gen or gq < g[q]:
                if tracing and stamp[q] != gen:  # opened after trace_count expansions
                    trace_open[q] = trace_count[0]
                g[q] = gq
                move[q] = j
                stamp[q] = gen
                if plain:
                    dr = abs(row + deltas[j, 0] - gr)
                    dc = abs(col + deltas[j, 1] - gc)
                    h = _heuristic_2d(dr, dc, weights, scale, slack)
                else:
                    h = _heuristic(
                        q, goal_cells, pshape, strides, periodic, weights, scale, slack, gaps
                    )
                _sift_up(hf, hg, hn, size, _key(gq + h, inv_quantum), gq, q)
                size += 1
    return size, -1


@numba.njit(cache=True, nogil=True)
def _expand_buckets(
    head, enode, eg, enext, used, live, fcur, pfree, canon, wrap, off, side_start,
    side_off, costs, cell_cost, pshape, strides, periodic, goals, goal_cells, weights,
    scale, stamp, gen, g, move, gaps, deltas, trace_open, trace_closed, trace_count,
):  # fmt: skip
    """``_expand`` for whole-number costs and heuristic: f is an integer, so the open list
    is a ring of buckets, one per f (O(1) per step; a stack each, so the newest, deepest
    entry of a tie comes first).  A step's f grows by at most twice its cost (consistency),
    so ``head.size`` buckets past the current f suffice (a power of two: f's bucket is
    ``f & mask``).  Entries live in ``enode``/``eg``/``enext`` (``used`` of them so far).
    Returns ``(used, live, fcur, code)`` like ``_expand``'s code: a goal's index, -1 dry,
    -2 out of entries."""
    nm = off.size
    tracing = trace_closed.size > 0
    mask = head.size - 1
    corner = side_off.size > 0
    has_cell_cost = cell_cost.size > 0
    closed = gen + 1
    plain = _plain_2d(pshape, periodic, goal_cells)  # as in _expand
    s0 = strides[0]
    gr = goal_cells[0, 0] + 1
    gc = goal_cells[0, -1] + 1
    while live > 0:
        if used + nm > enode.size:
            return used, live, fcur, -2
        b = fcur & mask
        e = head[b]
        if e < 0:
            fcur += 1
            continue
        head[b] = enext[e]
        live -= 1
        p = enode[e]
        gp = eg[e]
        if stamp[p] == closed:
            continue
        stamp[p] = closed
        if tracing:  # the expansion trace (astar_search): p is the trace_count-th closed
            trace_closed[p] = trace_count[0]
            trace_count[0] += 1
        for q in goals:
            if q == p:
                return used, live, fcur, p
        row = p // s0 if plain else 0
        col = p - row * s0
        for j in range(nm):
            q = p + off[j]
            if wrap:
                q = canon[q]
            if not pfree[q] or stamp[q] == closed:
                continue
            if corner and not _sides_free(pfree, p, 1, j, side_start, side_off):
                continue
            c = costs[j] * cell_cost[q] if has_cell_cost else costs[j]
            gq = gp + c
            if stamp[q] != gen or gq < g[q]:
                if tracing and stamp[q] != gen:  # opened after trace_count expansions
                    trace_open[q] = trace_count[0]
                g[q] = gq
                move[q] = j
                stamp[q] = gen
                if plain:
                    dr = abs(row + deltas[j, 0] - gr)
                    dc = abs(col + deltas[j, 1] - gc)
                    h = _heuristic_2d(dr, dc, weights, scale, 0.0)
                else:
                    h = _heuristic(
                        q, goal_cells, pshape, strides, periodic, weights, scale, 0.0, gaps
                    )
                bq = np.int64(gq + h + 0.5) & mask
                enode[used] = q
                eg[used] = gq
                enext[used] = head[bq]
                head[bq] = used
                used += 1
                live += 1
    return used, live, fcur, -1


@numba.njit(cache=True, nogil=True)
def astar_search(
    pfree,
    canon,
    wrap,
    off,
    side_start,
    side_off,
    costs,
    cell_cost,
    pshape,
    strides,
    periodic,
    goals,
    goal_cells,
    weights,
    scale,
    slack,
    inv_quantum,
    start,
    stamp,
    gen,
    g,
    move,
    ring,
    deltas,
    trace_open,
    trace_closed,
    trace_count,
):
    """A* from padded ``start`` to the nearest of ``goals`` (padded indices).

    ``ring > 0``: every cost and heuristic weight is a whole number and no step costs more
    than ``(ring - 2) / 2``, so f is an integer and the bucket ring of ``_expand_buckets``
    (``ring`` buckets, a power of two) replaces the heap.  ``deltas``: the allowed moves
    as ``(len(off), ndim)`` int64 cells (``off`` is ``deltas @ strides``).

    ``costs`` are the allowed moves' costs (aligned with ``off``); ``cell_cost`` is empty
    or the flat padded cost of entering each cell (a move into ``m`` costs ``costs[j] *
    cell_cost[m]``).  ``stamp``, ``g`` and ``move`` are scratch arrays of the padded size
    that may hold an earlier search's values: a cell is open in this search when
    ``stamp == gen`` and closed when ``stamp == gen + 1`` (earlier searches used smaller
    stamps), so nothing needs clearing.  ``move[q]`` is the move that reached ``q``.
    Returns ``(path of padded indices start..goal, g along it)``; both empty when no goal
    is reachable.

    The expansion trace, off when ``trace_closed`` is empty (the default path: a test per
    expansion and per cell opened): ``trace_closed[p]`` becomes the number of cells
    closed before ``p`` (its place in the closing order) and ``trace_open[q]`` the number
    closed when ``q`` first entered the open set (padded size, int64, -1 beforehand; the
    caller sets the start's); ``trace_count[0]`` counts the cells closed.  The search is
    the same with or without it (tests/core/test_trace.py: the same path and cost).
    """
    gaps = np.empty(pshape.size, dtype=np.int64)
    cap = 4096
    hf = np.empty(cap, dtype=np.int64)
    hg = np.empty(cap)
    hn = np.empty(cap, dtype=np.int64)
    g[start] = 0.0
    move[start] = -1
    stamp[start] = gen
    if ring > 0:
        found = _search_buckets(
            pfree, canon, wrap, off, side_start, side_off, costs, cell_cost, pshape, strides,
            periodic, goals, goal_cells, weights, scale, start, stamp, gen, g, move, gaps, ring,
            deltas, trace_open, trace_closed, trace_count,
        )  # fmt: skip
        return _trace(found, off, wrap, canon, g, move)
    h0 = _heuristic(start, goal_cells, pshape, strides, periodic, weights, scale, slack, gaps)
    _sift_up(hf, hg, hn, 0, _key(h0, inv_quantum), 0.0, start)
    size = 1
    while True:
        # the loop runs in _expand on arrays it never replaces (a heap array reassigned
        # inside the loop made every step ~40 % slower); it returns when the heap is full
        size, found = _expand(
            hf, hg, hn, size, pfree, canon, wrap, off, side_start, side_off, costs,
            cell_cost, pshape, strides, periodic, goals, goal_cells, weights, scale, slack,
            inv_quantum, stamp, gen, g, move, gaps, deltas, trace_open, trace_closed, trace_count,
        )  # fmt: skip
        if found != -2:
            break
        hf = np.concatenate((hf, np.empty(hf.size, dtype=np.int64)))
        hg = np.concatenate((hg, np.empty(hg.size)))
        hn = np.concatenate((hn, np.empty(hn.size, dtype=np.int64)))
    return _trace(found, off, wrap, canon, g, move)


@numba.njit(cache=True, nogil=True)
def _search_buckets(
    pfree, canon, wrap, off, side_start, side_off, costs, cell_cost, pshape, strides,
    periodic, goals, goal_cells, weights, scale, start, stamp, gen, g, move, gaps, ring,
    deltas, trace_open, trace_closed, trace_count,
):  # fmt: skip
    """The bucket-ring search of ``astar_search``; returns the goal closed or -1."""
    head = np.full(ring, -1, dtype=np.int64)
    cap = 4096
    enode = np.empty(cap, dtype=np.int64)
    eg = np.empty(cap)
    enext = np.empty(cap, dtype=np.int64)
    g[start] = 0.0
    move[start] = -1
    stamp[start] = gen
    fcur = np.int64(
        _heuristic(start, goal_cells, pshape, strides, periodic, weights, scale, 0.0, gaps) + 0.5
    )
    enode[0] = start
    eg[0] = 0.0
    enext[0] = -1
    head[fcur & (ring - 1)] = 0
    used, live = 1, 1
    while True:
        used, live, fcur, found = _expand_buckets(
            head, enode, eg, enext, used, live, fcur, pfree, canon, wrap, off, side_start,
            side_off, costs, cell_cost, pshape, strides, periodic, goals, goal_cells, weights,
            scale, stamp, gen, g, move, gaps, deltas, trace_open, trace_closed, trace_count,
        )  # fmt: skip
        if found != -2:
            return found
        enode = np.concatenate((enode, np.empty(enode.size, dtype=np.int64)))
        eg = np.concatenate((eg, np.empty(eg.size)))
        enext = np.concatenate((enext, np.empty(enext.size, dtype=np.int64)))


@numba.njit(cache=True, nogil=True)
def _trace(found, off, wrap, canon, g, move):
    """The path to ``found`` (padded indices, start first) and g along it (empty if -1)."""
    if found < 0:
        return np.empty(0, dtype=np.int64), np.empty(0)
    # walk back: the cell before q is q - off[move[q]] (through canon on periodic grids)
    k = 1
    q = found
    while move[q] >= 0:
        q = q - off[move[q]]
        if wrap:
            q = canon[q]
        k += 1
    path = np.empty(k, dtype=np.int64)
    cost = np.empty(k)
    q = found
    for i in range(k - 1, -1, -1):
        path[i] = q
        cost[i] = g[q]
        if i > 0:
            q = q - off[move[q]]
            if wrap:
                q = canon[q]
    return path, cost


RING_MAX = 1 << 12  # buckets; dearer whole-number steps use the heap


def _ring(costs, weights, scale, top, cell_cost) -> int:
    """Buckets for ``_expand_buckets`` (0: use the heap): whole-number move costs, cell
    costs and heuristic weights, and no step dearer than ``(RING_MAX - 2) / 2``; the
    ``2 * dearest + 2`` buckets f can span, rounded up to a power of two (more buckets
    change no order: each still holds one f)."""
    whole = bool(np.all(costs == np.round(costs)) and np.all(weights == np.round(weights)))
    if cell_cost is not None:
        entered = cell_cost[np.isfinite(cell_cost)]
        whole = whole and bool(np.all(entered == np.round(entered)))
    dearest = float(costs.max()) * top
    if not whole or scale != round(scale) or 2 * dearest + 2 > RING_MAX:
        return 0
    return 1 << (int(2 * dearest) + 1).bit_length()


def quantum(unit: float, cells: int, dearest: float) -> float:
    """The resolution of ``f`` in the heap: 1e-9 of the cheapest step, coarser only where
    the largest possible ``f`` (every cell once at the dearest step) would pass 2**60."""
    return max(HEURISTIC_SLACK * unit, max(cells, 1) * dearest / 2.0**60)


_NO_COST = np.zeros(0)  # no cell costs (never written)
STAMP_MAX = int(np.iinfo(np.uint32).max)
SCRATCH_MAX_CELLS = 1 << 20  # padded cells; bigger grids get fresh scratch each search
_local = threading.local()


class _Scratch:
    """One thread's search arrays, kept between searches on grids up to
    ``SCRATCH_MAX_CELLS`` (their pages are then already mapped: a fresh 2 MB array costs
    a page fault per 4 KB touched, more than a short search itself)."""

    def __init__(self, n: int) -> None:
        self.stamp = np.zeros(n, dtype=np.uint32)
        self.g = np.empty(n)
        self.move = np.empty(n, dtype=np.int32)
        self.gen = 0
        self._parent = None

    def parent(self) -> np.ndarray:
        """An int64 array of the scratch's size (jump point search's parents), made once."""
        if self._parent is None:
            self._parent = np.empty(self.stamp.size, dtype=np.int64)
        return self._parent

    def next_gen(self) -> int:
        if self.gen + 3 >= STAMP_MAX:
            self.stamp[:] = 0
            self.gen = 0
        self.gen += 2
        return self.gen


def _scratch(n: int) -> _Scratch:
    if n > SCRATCH_MAX_CELLS:
        return _Scratch(n)
    kept = getattr(_local, "scratch", None)
    if kept is None or kept.stamp.size < n:
        kept = _local.scratch = _Scratch(max(n, 1 << 12))
    return kept


@dataclass(frozen=True)
class Setup:
    """What :func:`astar_run` needs beyond the lattice, prepared once per map and metric."""

    off: np.ndarray
    side_start: np.ndarray
    side_off: np.ndarray
    costs: np.ndarray  # the allowed moves' costs, aligned with off
    flat_cost: np.ndarray  # empty, or the padded cost of entering each cell
    weights: np.ndarray
    scale: float
    slack: float
    inv_quantum: float
    ring: int
    deltas: np.ndarray  # the allowed moves as (len(off), ndim) cells


@dataclass(frozen=True)
class _Moves:
    """The part of a :class:`Setup` that depends on the lattice's layout and the move
    costs only (kept per layout and metric: every plan on a 256 x 256 grid under one
    metric shares it; nothing here is ever written)."""

    off: np.ndarray
    side_start: np.ndarray
    side_off: np.ndarray
    costs: np.ndarray
    deltas: np.ndarray
    weights: np.ndarray
    cheapest: float  # the cheapest and the dearest allowed move
    dearest: float
    ring: int  # _ring without cell costs


_MOVES: dict[tuple, _Moves] = {}
MOVES_KEPT = 64  # layouts x metrics kept (a server sees a few)


def _moves(lat: Lattice, costs: np.ndarray) -> _Moves:
    key = (lat.pshape, lat.corner_cutting, costs.tobytes())
    kept = _MOVES.get(key)
    if kept is not None:
        return kept
    allowed = np.isfinite(costs)
    off, side_start, side_off = lat.table(allowed)
    weights = heuristic_weights(costs, lat.ndim)
    kept = _Moves(
        off=off.copy(),
        side_start=side_start.copy(),
        side_off=side_off.copy(),
        costs=costs[allowed],
        deltas=np.ascontiguousarray(move_array(lat.ndim)[allowed]),
        weights=weights,
        cheapest=float(costs[allowed].min()),
        dearest=float(costs[allowed].max()),
        ring=_ring(costs[allowed], weights, 1.0, 1.0, None),
    )
    if len(_MOVES) >= MOVES_KEPT:
        _MOVES.clear()
    _MOVES[key] = kept
    return kept


def astar_setup(lat: Lattice, costs: np.ndarray, cell_cost: np.ndarray | None = None) -> Setup:
    """The move tables, heuristic and queue choice of :func:`astar_path` (see there)."""
    moves = _moves(lat, costs)
    scale = 1.0
    top = 1.0  # the dearest cell to enter
    flat_cost = _NO_COST
    ring = moves.ring
    if cell_cost is not None:
        cell_cost = np.asarray(cell_cost, dtype=np.float64)
        entered = cell_cost[lat.view(lat.pfree) & np.isfinite(cell_cost)]
        if entered.size:
            scale *= float(entered.min())
            top = float(entered.max())
        flat_cost = lat.pad(cell_cost, fill=np.inf)
        if lat.wrap:
            flat_cost = flat_cost[lat.canon]
        ring = _ring(moves.costs, moves.weights, scale, top, cell_cost)
    unit = scale * moves.cheapest  # the cheapest step anywhere
    return Setup(
        off=moves.off,
        side_start=moves.side_start,
        side_off=moves.side_off,
        costs=moves.costs,
        flat_cost=flat_cost,
        weights=moves.weights,
        scale=scale,
        slack=HEURISTIC_SLACK * unit,
        inv_quantum=1.0 / quantum(unit, lat.n_free, moves.dearest * top),
        ring=ring,
        deltas=moves.deltas,
    )


_NO_TRACE = np.zeros(0, dtype=np.int64)  # the trace off (never written)
_NO_COUNT = np.zeros(1, dtype=np.int64)  # written only when tracing


def astar_run(
    lat: Lattice, setup: Setup, start: int, goals: np.ndarray, goal_cells: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """A* from padded ``start`` to the nearest of the padded ``goals`` (``goal_cells``:
    the same as ``(k, ndim)`` int64 cells): padded path indices and g along them, both
    empty when no goal is reachable."""
    return _run(lat, setup, start, goals, goal_cells, _scratch(lat.size), None)


@dataclass(frozen=True)
class Expansions:
    """What :func:`astar_traced` saw, on the padded flat layout: ``opened[q]`` the cells
    closed when ``q`` first entered the open set, ``closed[q]`` its place in the closing
    order (-1: never), ``order`` the padded indices closed, in order, and ``g`` their
    cost from the start when closed (final: a closed cell is never reopened)."""

    opened: np.ndarray
    closed: np.ndarray
    order: np.ndarray
    g: np.ndarray


def astar_traced(
    lat: Lattice, setup: Setup, start: int, goals: np.ndarray, goal_cells: np.ndarray
) -> tuple[np.ndarray, np.ndarray, Expansions]:
    """:func:`astar_run` with its expansion trace (the same search: the trace only
    records), for showing what A* did; slower by the trace's arrays of the padded size."""
    scratch = _scratch(lat.size)
    opened = np.full(lat.size, -1, dtype=np.int64)
    closed = np.full(lat.size, -1, dtype=np.int64)
    count = np.zeros(1, dtype=np.int64)
    opened[start] = 0
    path, cost = _run(lat, setup, start, goals, goal_cells, scratch, (opened, closed, count))
    done = closed >= 0
    order = np.empty(int(count[0]), dtype=np.int64)
    order[closed[done]] = np.flatnonzero(done)
    return path, cost, Expansions(opened, closed, order, scratch.g[order].copy())


def _run(lat, setup, start, goals, goal_cells, scratch, trace):
    t_open, t_closed, t_count = (_NO_TRACE, _NO_TRACE, _NO_COUNT) if trace is None else trace
    return astar_search(
        lat.pfree,
        lat.canon,
        lat.wrap,
        setup.off,
        setup.side_start,
        setup.side_off,
        setup.costs,
        setup.flat_cost,
        lat.pshape_array,
        lat.strides,
        lat.periodic_array,
        goals,
        goal_cells,
        setup.weights,
        setup.scale,
        setup.slack,
        setup.inv_quantum,
        start,
        scratch.stamp,
        scratch.next_gen(),
        scratch.g,
        scratch.move,
        setup.ring,
        setup.deltas,
        t_open,
        t_closed,
        t_count,
    )


def astar_path(
    lat: Lattice,
    start,
    goals,
    costs: np.ndarray,
    cell_cost: np.ndarray | None = None,
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The cheapest path from ``start`` to the nearest of ``goals`` on ``lat``.

    Parameters
    ----------
    lat : Lattice
    start : tuple of ints; goals : sequence of tuples of ints (free cells)
    costs : float64 (3**ndim - 1,)
        Move costs in ``moves(ndim)`` order, ``inf`` = forbidden.
    cell_cost : float64 ndarray of the grid's shape, optional
        Cost of entering each cell (values >= 1; a move into ``m`` costs its base cost
        times ``cell_cost[m]``); the heuristic is scaled by its smallest value on a free
        cell.

    Returns
    -------
    path : (k, ndim) int64 cells from start to the goal reached, or None if none is
        reachable
    cost : (k,) float64, the cost of the path up to each of its cells (None if none)

    Examples
    --------
    >>> from neurofield.core._lattice import Lattice
    >>> from neurofield.core._metrics import metric_kernel, move_costs
    >>> free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    >>> lat = Lattice(free, (False, False), corner_cutting=False)
    >>> path, cost = astar_path(lat, (0, 0), [(2, 0)], move_costs(metric_kernel("octile")))
    >>> path.tolist(), cost.tolist()
    ([[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]], [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    """
    goal_cells = np.asarray(goals, dtype=np.int64).reshape(-1, lat.ndim)
    setup = astar_setup(lat, costs, cell_cost)
    path, cost = astar_run(lat, setup, lat.index(start), lat.indices(goals), goal_cells)
    if path.size == 0:
        return None, None
    return lat.cells(path), cost
