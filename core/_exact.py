"""Exact engines: BFS for equal move costs and Dijkstra for any kernel (docs/design.md §2).

Dijkstra runs on a bucket queue when the move costs are within a factor 64 of each other
(octile, diagonal, most custom kernels) and on an indexed binary heap otherwise.

All search backwards from the goals, so ``dist[k]`` is the cost of the cheapest path
from cell ``k`` *to* the nearest goal (moves may be anisotropic).  They run on the padded
flat layout of :class:`~core._lattice.Lattice`: a move ``k -> m = k + d`` is found from
``m`` as ``k = m - offset[d]`` (through ``canon`` on periodic grids), and without corner
cutting it needs every ``m - s`` free, ``s`` a move changing a non-empty proper subset of
the axes ``d`` changes (the cells ``k + s`` of docs/design.md §3, written from ``m``).
"""

from __future__ import annotations

import numba
import numpy as np

from ._lattice import Lattice, check_lattice_args
from ._metrics import metric_kernel, move_costs, uniform_cost
from ._validate import check_cost, check_free, check_goals, check_not_blocked

BUCKET_MAX_RATIO = 64.0


@numba.njit(cache=True, nogil=True)
def _sides_free(pfree, m, sign, j, side_start, side_off):
    """Whether ``pfree[m + sign * side_off[s]]`` for every side ``s`` of move ``j``."""
    for s in range(side_start[j], side_start[j + 1]):  # noqa: SIM110 - a loop numba compiles
        if not pfree[m + sign * side_off[s]]:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def bfs_hops(pfree, canon, wrap, off, side_start, side_off, sources, target):
    """Hop counts to the nearest source over the given moves (flat padded int32).

    ``-1`` = unreachable, ``-2`` = blocked (obstacle or a non-periodic ghost).  With a
    ``target >= 0`` the search stops once every cell up to the target's hop count is
    labelled (farther cells stay -1): all a field stopped at the target needs.
    """
    n = pfree.size
    dist = np.empty(n, dtype=np.int32)
    for p in range(n):
        dist[p] = -1 if pfree[p] else -2
    nm = off.size
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    queue = np.empty(n, dtype=np.int64)
    tail = 0
    limit = np.iinfo(np.int32).max
    for g in sources:
        if dist[g] != 0:
            dist[g] = 0
            queue[tail] = g
            tail += 1
        if g == target:
            limit = 0
    head = 0
    while head < tail:
        m = queue[head]
        head += 1
        if dist[m] >= limit:
            break
        dm = dist[m] + 1
        for j in range(nm):
            k = m - off[j]  # k moves to m
            if wrap:
                k = canon[k]
            if dist[k] != -1:
                continue
            if corner and not _sides_free(pfree, m, -1, j, side_start, side_off):
                continue
            dist[k] = dm
            queue[tail] = k
            tail += 1
            if k == target:
                limit = dm
    return dist


@numba.njit(cache=True, nogil=True)
def _sift_up(heap, pos, key, i):
    node = heap[i]
    k = key[node]
    while i > 0:
        parent = (i - 1) >> 1
        pn = heap[parent]
        if key[pn] <= k:
            break
        heap[i] = pn
        pos[pn] = i
        i = parent
    heap[i] = node
    pos[node] = i


@numba.njit(cache=True, nogil=True)
def _sift_down(heap, pos, key, i, size):
    node = heap[i]
    k = key[node]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        right = child + 1
        if right < size and key[heap[right]] < key[heap[child]]:
            child = right
        cn = heap[child]
        if key[cn] >= k:
            break
        heap[i] = cn
        pos[cn] = i
        i = child
    heap[i] = node
    pos[node] = i


@numba.njit(cache=True, nogil=True)
def _heap_pop(heap, pos, key, size, mark):
    """Take the smallest-key node off the heap of ``size`` nodes; its ``pos`` becomes
    ``mark``.  Returns ``(node, size - 1)``."""
    node = heap[0]
    pos[node] = mark
    size -= 1
    if size > 0:
        heap[0] = heap[size]
        pos[heap[0]] = 0
        _sift_down(heap, pos, key, 0, size)
    return node, size


@numba.njit(cache=True, nogil=True)
def _heap_push(heap, pos, key, size, node):
    """Queue ``node`` (``pos < 0``: not in the heap) or move it up after its key fell.
    Returns the new size."""
    if pos[node] < 0:
        heap[size] = node
        pos[node] = size
        size += 1
    _sift_up(heap, pos, key, pos[node])
    return size


@numba.njit(cache=True, nogil=True)
def dijkstra_heap(pfree, canon, wrap, off, side_start, side_off, cost, sources, pcost, percell):
    """Cheapest cost to the nearest source (flat padded float64, inf = unreachable).

    The move ``j`` from ``k`` into ``m`` costs ``cost[j]``, times ``pcost[m]`` when
    ``percell`` (docs/design.md §10.4).  An indexed binary heap with decrease-key keeps memory at
    O(cells).
    """
    n = pfree.size
    key = np.full(n, np.inf)
    heap = np.empty(n, dtype=np.int64)
    pos = np.full(n, -1, dtype=np.int64)  # -1 never queued, -2 settled
    for p in range(n):
        if not pfree[p]:
            pos[p] = -2
    size = 0
    for g in sources:
        if pos[g] == -1:
            key[g] = 0.0
            size = _heap_push(heap, pos, key, size, g)
    nm = off.size
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    while size > 0:
        m, size = _heap_pop(heap, pos, key, size, -2)
        km = key[m]
        cm = pcost[m] if percell else 1.0
        for j in range(nm):
            k = m - off[j]
            if wrap:
                k = canon[k]
            if pos[k] == -2:
                continue
            if corner and not _sides_free(pfree, m, -1, j, side_start, side_off):
                continue
            nk = km + cost[j] * cm
            if nk < key[k]:
                key[k] = nk
                size = _heap_push(heap, pos, key, size, k)
    return key


@numba.njit(cache=True, nogil=True)
def dijkstra_buckets(
    pfree, canon, wrap, off, side_start, side_off, cost, sources, pcost, percell, cell_lo, cell_hi
):
    """Dijkstra with a bucket queue of width just under the cheapest move (Dial-like).

    A node popped from bucket ``k`` is final: anything that could still improve it would
    sit at least one cheapest move lower, i.e. in an earlier, already emptied bucket.  So
    buckets need no ordering inside and each queue operation is O(1).  Used when the
    dearest allowed move costs at most 64 cheapest ones; results equal the heap version.
    Per-cell costs as :func:`dijkstra_heap`, all within ``[cell_lo, cell_hi]``.
    """
    n = pfree.size
    nm = off.size
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    # a move with exactly two cells on the way (every 2-D diagonal) is checked directly
    two = np.zeros(nm, dtype=np.bool_)
    side_a = np.zeros(nm, dtype=np.int64)
    side_b = np.zeros(nm, dtype=np.int64)
    for j in range(nm):
        if side_start[j + 1] - side_start[j] == 2:
            two[j] = True
            side_a[j] = side_off[side_start[j]]
            side_b[j] = side_off[side_start[j] + 1]
    cmin = np.inf
    cmax = 0.0
    for j in range(nm):
        cmin = min(cmin, cost[j])
        cmax = max(cmax, cost[j])
    if percell:
        cmin *= cell_lo
        cmax *= cell_hi
    width = cmin * (1.0 - 1e-6)  # margin against rounding at bucket edges
    inv_width = 1.0 / width
    nb = int(cmax * inv_width) + 2
    cap = 256
    buckets = np.empty((nb, cap), dtype=np.int64)
    counts = np.zeros(nb, dtype=np.int64)
    dist = np.full(n, np.inf)
    done = ~pfree  # obstacles and blocked ghosts count as done
    queued = 0
    for g in sources:
        if not done[g] and dist[g] != 0.0:
            dist[g] = 0.0
            if counts[0] == buckets.shape[1]:
                bigger = np.empty((nb, 2 * buckets.shape[1]), dtype=np.int64)
                bigger[:, : buckets.shape[1]] = buckets
                buckets = bigger
            buckets[0, counts[0]] = g
            counts[0] += 1
            queued += 1
    b = 0
    level = 0
    while queued > 0:
        while counts[b] > 0:
            counts[b] -= 1
            queued -= 1
            m = buckets[b, counts[b]]
            if done[m]:
                continue
            done[m] = True
            km = dist[m]
            cm = pcost[m] if percell else 1.0
            for j in range(nm):
                k = m - off[j]  # k moves to m
                if wrap:
                    k = canon[k]
                if done[k]:
                    continue
                if corner:
                    if two[j]:
                        if not (pfree[m - side_a[j]] and pfree[m - side_b[j]]):
                            continue
                    elif not _sides_free(pfree, m, -1, j, side_start, side_off):
                        continue
                nk = km + cost[j] * cm
                if nk < dist[k]:
                    dist[k] = nk
                    t = b + (int(nk * inv_width) - level)
                    if t >= nb:
                        t -= nb
                    if counts[t] == buckets.shape[1]:
                        bigger = np.empty((nb, 2 * buckets.shape[1]), dtype=np.int64)
                        for q in range(nb):
                            bigger[q, : counts[q]] = buckets[q, : counts[q]]
                        buckets = bigger
                    buckets[t, counts[t]] = k
                    counts[t] += 1
                    queued += 1
        b += 1
        if b == nb:
            b = 0
        level += 1
    return dist


def hops_field(lat: Lattice, sources: np.ndarray, allowed=None, target: int = -1) -> np.ndarray:
    """Hop counts (int32 of the grid's shape, -1 unreachable or obstacle) over allowed moves."""
    off, start, sides = lat.table(allowed)
    flat = bfs_hops(lat.pfree, lat.canon, lat.wrap, off, start, sides, sources, target)
    out = lat.unpad(flat)
    np.maximum(out, -1, out=out)
    return out


@numba.njit(cache=True, nogil=True)
def _hops_times(hops, unit):
    out = np.empty(hops.size)
    for i in range(hops.size):
        out[i] = hops[i] * unit if hops[i] >= 0 else np.inf
    return out


NO_CELL_COST = np.ones(1)  # the kernels' per-cell cost argument when there is none


def cost_field_padded(
    lat: Lattice, sources: np.ndarray, kernel: np.ndarray, pcost: np.ndarray | None = None
) -> np.ndarray:
    """Flat padded cost to the nearest source (inf unreachable or blocked): BFS when every
    allowed move costs the same, else the bucket queue, or the heap for very uneven costs.

    ``pcost`` (flat padded, finite on the lattice's free cells) multiplies the cost of
    every move into a cell (docs/design.md §10.4); ``None`` = 1 everywhere."""
    costs = move_costs(kernel)
    allowed = np.isfinite(costs)
    off, start, sides = lat.table(allowed)
    unit = uniform_cost(kernel)
    if unit is not None and pcost is None:
        hops = bfs_hops(lat.pfree, lat.canon, lat.wrap, off, start, sides, sources, -1)
        return _hops_times(hops, unit)
    cost = costs[allowed]
    args = (lat.pfree, lat.canon, lat.wrap, off, start, sides, cost, sources)
    if pcost is None:
        lo = hi = 1.0
        args += (NO_CELL_COST, False)
    else:
        on_free = pcost[lat.pfree]
        lo, hi = (float(on_free.min()), float(on_free.max())) if on_free.size else (1.0, 1.0)
        args += (pcost, True)
    if cost.max() * hi <= BUCKET_MAX_RATIO * cost.min() * lo:
        return dijkstra_buckets(*args, lo, hi)
    return dijkstra_heap(*args)


def exact_distance(
    free, goal, *, metric="chebyshev", corner_cutting=True, periodic=False, cost=None
) -> np.ndarray:
    """Exact cost from every cell to ``goal``: BFS for equal move costs, else Dijkstra.

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
        ``True`` = free space; 2-D grids are indexed ``(row, col)``.
    goal : tuple of ints, or a list of them
        The goal cell (one int per axis), or several (the cost to the nearest); free.
    metric : str or (3,) * ndim array_like
        See :func:`metric_kernel`.
    corner_cutting : bool
        When false a move changing several axes needs every cell on the way free.
    periodic : bool or sequence of bool
        Wrap every axis, or the axes flagged; a periodic axis needs >= 3 cells.
    cost : array_like of ``free``'s shape, or None
        Per-cell costs ``>= 1`` (``inf`` = blocked): a move from ``k`` into ``m`` costs
        the metric's move cost times ``cost[m]`` (docs/design.md §10.4).

    Returns
    -------
    dist : float64 ndarray of ``free.shape``
        Cost of the cheapest path to the goal; ``inf`` for obstacles and unreachable cells.

    Examples
    --------
    >>> free = np.array([[True, True], [False, True]])
    >>> exact_distance(free, (1, 1))
    array([[ 1.,  1.],
           [inf,  0.]])
    >>> exact_distance(free, (1, 1), metric="manhattan", corner_cutting=False)
    array([[ 2.,  1.],
           [inf,  0.]])
    >>> exact_distance(np.ones(5, dtype=bool), (0,), periodic=True)
    array([0., 1., 2., 2., 1.])
    >>> exact_distance(np.ones(4, dtype=bool), (0,), cost=[1, 3, 1, 1])
    array([0., 1., 4., 5.])
    """
    obstacles = check_free(free)
    cost = check_cost(cost, obstacles)
    free = obstacles if cost is None else obstacles & np.isfinite(cost)
    goals = check_goals(goal, obstacles)
    for i, g in enumerate(goals):
        check_not_blocked(g, free, "goal" if len(goals) == 1 else f"goal[{i}]")
    kernel = metric_kernel(metric, free.ndim)
    lat = check_lattice_args(free, periodic, corner_cutting)
    pcost = None if cost is None else lat.pad(np.where(free, cost, 1.0), fill=1.0)
    return lat.unpad(cost_field_padded(lat, lat.indices(goals), kernel, pcost))
