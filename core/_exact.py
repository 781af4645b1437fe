"""Exact engines: BFS for equal move costs and Dijkstra for any kernel (DESIGN.md §2).

Dijkstra runs on a bucket queue when the move costs are within a factor 64 of each other
(octile, diagonal, most custom kernels) and on an indexed binary heap otherwise.

Both search backwards from the goal, so ``dist[k]`` is the cost of the cheapest path
from cell ``k`` *to* the goal (moves may be anisotropic).  A diagonal move
``k -> k + (dr, dc)`` with ``corner_cutting=False`` needs both ``k + (dr, 0)`` and
``k + (0, dc)`` free.
"""

from __future__ import annotations

import numba
import numpy as np

from ._metrics import MOVE_ARRAY, metric_kernel, move_costs, uniform_cost
from ._validate import check_bool, check_cell, check_free


@numba.njit(cache=True, nogil=True)
def bfs_hops(free, goal_r, goal_c, allowed, corner_cutting, target_r=-1, target_c=-1):
    """Hop counts to the goal over the allowed moves (int32, -1 = unreachable).

    With a target cell the search stops once every cell up to the target's hop count is
    labelled (farther cells stay -1): all a field stopped at the target needs.  Runs on a
    grid padded by one blocked ring, so neighbours need no bounds checks.
    """
    h, w = free.shape
    pw = w + 2
    n = (h + 2) * pw
    dist = np.full(n, -2, dtype=np.int32)  # -2 blocked (obstacle or padding), -1 unseen
    for r in range(h):
        for c in range(w):
            if free[r, c]:
                dist[(r + 1) * pw + c + 1] = -1
    off = np.empty(8, dtype=np.int64)
    side_a = np.empty(8, dtype=np.int64)
    side_b = np.empty(8, dtype=np.int64)
    check = np.zeros(8, dtype=np.bool_)
    nm = 0
    for i in range(8):
        if allowed[i]:
            dr = MOVE_ARRAY[i, 0]
            dc = MOVE_ARRAY[i, 1]
            off[nm] = dr * pw + dc
            side_a[nm] = dc
            side_b[nm] = dr * pw
            check[nm] = dr != 0 and dc != 0 and not corner_cutting
            nm += 1
    queue = np.empty(h * w, dtype=np.int64)
    g = (goal_r + 1) * pw + goal_c + 1
    t = (target_r + 1) * pw + target_c + 1 if target_r >= 0 else -1
    dist[g] = 0
    queue[0] = g
    limit = np.iinfo(np.int32).max
    if t == g:
        limit = 0
    head = 0
    tail = 1
    while head < tail:
        m = queue[head]
        head += 1
        if dist[m] >= limit:
            break
        dm = dist[m] + 1
        for j in range(nm):
            k = m - off[j]  # k moves to m
            if dist[k] != -1:
                continue
            if check[j] and not (dist[m - side_a[j]] != -2 and dist[m - side_b[j]] != -2):
                continue
            dist[k] = dm
            queue[tail] = k
            tail += 1
            if k == t:
                limit = dm
    out = np.empty((h, w), dtype=np.int32)
    for r in range(h):
        for c in range(w):
            d = dist[(r + 1) * pw + c + 1]
            out[r, c] = d if d >= 0 else -1
    return out


@numba.njit(cache=True, nogil=True)
def lta_from_hops(hops, n):
    """The field's LTA after ``n`` ticks from hop counts: ``max(0, n - hops)``, 0 unreached."""
    h, w = hops.shape
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if 0 <= hops[r, c] < n:
                out[r, c] = n - hops[r, c]
    return out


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
def dijkstra_costs(free, goal_r, goal_c, costs, corner_cutting):
    """Cheapest cost to the goal for each cell (float64, inf = unreachable).

    An indexed binary heap with decrease-key keeps memory at O(cells).
    """
    h, w = free.shape
    n = h * w
    key = np.full(n, np.inf)
    heap = np.empty(n, dtype=np.int32)
    pos = np.full(n, -1, dtype=np.int32)  # -1 never queued, -2 settled
    g = goal_r * w + goal_c
    key[g] = 0.0
    heap[0] = g
    pos[g] = 0
    size = 1
    while size > 0:
        m = heap[0]
        pos[m] = -2
        size -= 1
        if size > 0:
            heap[0] = heap[size]
            pos[heap[0]] = 0
            _sift_down(heap, pos, key, 0, size)
        mr = m // w
        mc = m - mr * w
        km = key[m]
        for i in range(8):
            c = costs[i]
            if not np.isfinite(c):
                continue
            dr = MOVE_ARRAY[i, 0]
            dc = MOVE_ARRAY[i, 1]
            kr = mr - dr
            kc = mc - dc
            if kr < 0 or kr >= h or kc < 0 or kc >= w or not free[kr, kc]:
                continue
            k = kr * w + kc
            if pos[k] == -2:
                continue
            if dr != 0 and dc != 0 and not corner_cutting and not (free[mr, kc] and free[kr, mc]):
                continue
            nk = km + c
            if nk < key[k]:
                key[k] = nk
                if pos[k] == -1:
                    heap[size] = k
                    pos[k] = size
                    size += 1
                _sift_up(heap, pos, key, pos[k])
    return key.reshape(h, w)


@numba.njit(cache=True, nogil=True)
def dijkstra_buckets(free, goal_r, goal_c, costs, corner_cutting):
    """Dijkstra with a bucket queue of width just under the cheapest move (Dial-like).

    A node popped from bucket ``k`` is final: anything that could still improve it would
    sit at least one cheapest move lower, i.e. in an earlier, already emptied bucket.  So
    buckets need no ordering inside and each queue operation is O(1).  Used when the
    dearest allowed move costs at most 64 cheapest ones; results equal the heap version.
    The grid is padded by one blocked ring so neighbours need no bounds checks.
    """
    h, w = free.shape
    pw = w + 2
    n = (h + 2) * pw
    pf = np.zeros(n, dtype=np.bool_)
    for r in range(h):
        for c in range(w):
            pf[(r + 1) * pw + c + 1] = free[r, c]
    # allowed moves: flat offset, cost, and (for corner checks) the two orthogonal offsets
    off = np.empty(8, dtype=np.int64)
    cost = np.empty(8)
    side_a = np.empty(8, dtype=np.int64)
    side_b = np.empty(8, dtype=np.int64)
    check = np.zeros(8, dtype=np.bool_)
    nm = 0
    cmin = np.inf
    cmax = 0.0
    for i in range(8):
        if not np.isfinite(costs[i]):
            continue
        dr = MOVE_ARRAY[i, 0]
        dc = MOVE_ARRAY[i, 1]
        off[nm] = dr * pw + dc
        cost[nm] = costs[i]
        side_a[nm] = dc  # m - dc = k + (dr, 0)
        side_b[nm] = dr * pw  # m - dr * pw = k + (0, dc)
        check[nm] = dr != 0 and dc != 0 and not corner_cutting
        cmin = min(cmin, costs[i])
        cmax = max(cmax, costs[i])
        nm += 1
    width = cmin * (1.0 - 1e-6)  # margin against rounding at bucket edges
    inv_width = 1.0 / width
    nb = int(cmax * inv_width) + 2
    cap = 256
    buckets = np.empty((nb, cap), dtype=np.int64)
    counts = np.zeros(nb, dtype=np.int64)
    dist = np.full(n, np.inf)
    done = ~pf  # obstacles and the padding count as done
    g = (goal_r + 1) * pw + goal_c + 1
    dist[g] = 0.0
    buckets[0, 0] = g
    counts[0] = 1
    queued = 1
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
            for j in range(nm):
                k = m - off[j]  # k moves to m
                if done[k]:
                    continue
                if check[j] and not (pf[m - side_a[j]] and pf[m - side_b[j]]):
                    continue
                nk = km + cost[j]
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
    out = np.empty((h, w))
    for r in range(h):
        for c in range(w):
            out[r, c] = dist[(r + 1) * pw + c + 1]
    return out


BUCKET_MAX_RATIO = 64.0


def distance_field(
    free: np.ndarray, goal: tuple[int, int], kernel: np.ndarray, corner_cutting: bool
) -> np.ndarray:
    """Cost-to-goal of every cell (float64, inf = unreachable or obstacle); inputs checked."""
    costs = move_costs(kernel)
    unit = uniform_cost(kernel)
    if unit is not None:
        hops = bfs_hops(free, goal[0], goal[1], np.isfinite(costs), corner_cutting)
        return np.where(hops >= 0, hops * unit, np.inf)
    finite = costs[np.isfinite(costs)]
    if finite.max() <= BUCKET_MAX_RATIO * finite.min():
        return dijkstra_buckets(free, goal[0], goal[1], costs, corner_cutting)
    return dijkstra_costs(free, goal[0], goal[1], costs, corner_cutting)


def exact_distance(free, goal, *, metric="chebyshev", corner_cutting=True) -> np.ndarray:
    """Exact cost from every cell to ``goal``: BFS for equal move costs, else Dijkstra.

    Parameters
    ----------
    free : (H, W) bool ndarray
        ``True`` = free space, indexed ``(row, col)``.
    goal : (int, int)
        The goal cell; must be free.
    metric : str or (3, 3) array_like
        See :func:`metric_kernel`.
    corner_cutting : bool
        When false a diagonal move needs both orthogonally adjacent cells free.

    Returns
    -------
    dist : (H, W) float64 ndarray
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
    """
    free = check_free(free)
    goal = check_cell(goal, free, "goal")
    kernel = metric_kernel(metric)
    corner_cutting = check_bool(corner_cutting, "corner_cutting")
    return distance_field(free, goal, kernel, corner_cutting)
