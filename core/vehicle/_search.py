"""The compiled kernels of the heading lattice: free states, usable moves, and the three
searches (Dijkstra, A*, and the neural field's fast path).

A state is ``s = ((gear * H + row) * W + col) * B + bin`` (``B`` heading bins).  ``gear`` is
the direction of the move that reached the state and exists only when a direction change
costs something (``G = 2`` layers, 0 forward, 1 reverse; otherwise ``G = 1``).  Costs are
whole ticks: a primitive's ``delay`` (its length, times the reverse penalty, in ticks rounded
up), plus ``change`` ticks when the gear changes.  With a cost grid a move's ticks depend on
where it starts (:func:`move_ticks`): its centre's arc length weighted by the cells' costs.

Blocked cells are read through ``prefix``, the row-wise prefix sums of the blocked grid
padded by ``pad`` blocked cells on every side (off the map is blocked): a run ``(d_row, a,
b)`` of cells from ``(row, col)`` is clear iff ``prefix[i, col + b + 1 + pad] - prefix[i,
col + a + pad] == 0`` with ``i = row + d_row + pad``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .._delay_ring import _link, _unlink  # the field's bucket ring, one tick a bucket
from .._exact import _heap_pop, _heap_push
from ._dubins import dubins_length
from ._reeds_shepp import reeds_shepp_length

INF = np.iinfo(np.int64).max // 4


@numba.njit(cache=True, nogil=True)
def _clear(prefix, pad, ptr, runs, j, row, col):
    """Whether every cell of run set ``j`` placed at ``(row, col)`` is free."""
    for k in range(ptr[j], ptr[j + 1]):
        i = row + runs[k, 0] + pad
        if prefix[i, col + runs[k, 2] + 1 + pad] - prefix[i, col + runs[k, 1] + pad] != 0:
            return False
    return True


@numba.njit(cache=True, nogil=True)
def move_ticks(p, row, col, delay, pad, wcost, cptr, ccell, cw, qscale):
    """The ticks of primitive ``p`` from cell ``(row, col)`` (the gear change aside).

    Without a cost grid (``wcost`` empty) that is ``delay[p]``.  With one, ``wcost`` is the
    cost grid padded by ``pad`` cells of cost 1 (blocked cells hold 1 too: the centre of a
    footprint that holds its pose never crosses one), and primitive ``p`` charges ``cw[k]``
    cells of arc length at cell ``(row, col) + ccell[k]`` for ``k`` in ``cptr[p] ..
    cptr[p + 1]`` (``core.vehicle._space``): the ticks are ``ceil(qscale[p] * sum_k cw[k] *
    cost[cell_k] - 1e-9)``, at least 1, ``qscale[p]`` the ticks per cell times the reverse
    penalty of a reverse move.  Every kernel prices a move here, in the same order of
    sums, so every engine sees the same integer costs."""
    if wcost.shape[0] == 0:
        return delay[p]
    total = 0.0
    for k in range(cptr[p], cptr[p + 1]):
        total += cw[k] * wcost[row + ccell[k, 0] + pad, col + ccell[k, 1] + pad]
    t = math.ceil(total * qscale[p] - 1e-9)
    return max(t, 1)


def blocked_prefix(free: np.ndarray, pad: int) -> np.ndarray:
    """Row prefix sums of the blocked grid padded by ``pad`` blocked cells (int32)."""
    h, w = free.shape
    blocked = np.ones((h + 2 * pad, w + 2 * pad), dtype=np.int32)
    blocked[pad : pad + h, pad : pad + w] = ~free
    out = np.zeros((h + 2 * pad, w + 2 * pad + 1), dtype=np.int32)
    np.cumsum(blocked, axis=1, out=out[:, 1:])
    return out


@numba.njit(cache=True, nogil=True)
def free_states(prefix, pad, h, w, ptr, runs):
    """``free[row, col, bin]``: the grown footprint at the state touches no blocked cell
    (run set ``bin`` = that bin's footprint)."""
    bins = ptr.size - 1
    out = np.zeros((h, w, bins), dtype=np.bool_)
    for r in range(h):
        for c in range(w):
            for b in range(bins):
                out[r, c, b] = _clear(prefix, pad, ptr, runs, b, r, c)
    return out


@numba.njit(cache=True, nogil=True)
def _heuristic(mode, s, h, w, bins, h2d, kappa_q, goal, radius, q, bin_width):
    """A lower bound on the ticks from state ``s`` to the goal (module docstring of
    ``core.vehicle``): 0 (``mode`` 0), or the max of the 2-D bound and the obstacle-free one
    (``mode`` 1 Dubins, forward only; ``mode`` 2 Reeds-Shepp, with reverse (within four
    turning radii of the goal; farther, Euclid and turning: a Reeds-Shepp curve costs ~5 us,
    more than the states it saves there); ``mode`` 3
    the 2-D bound alone, for a goal region)."""
    if mode == 0:
        return 0.0
    cell = s // bins
    b = s - cell * bins
    rc = cell % (h * w)
    row = rc // w
    col = rc - row * w
    flat = h2d[row, col]
    if mode == 3 or not math.isfinite(flat):
        return flat * kappa_q
    x, y, th = float(col), float(-row), b * bin_width
    gx, gy, gth = goal[0], goal[1], goal[2]
    euclid = math.hypot(gx - x, gy - y)
    if mode == 1:
        # A Dubins curve (~1 us) knows which way the car faces, unlike the 2-D bound; it is
        # skipped only where it cannot win: no Dubins curve is longer than the straight
        # line plus (2 + 4 pi) r (an LSL curve: at most a full turn on each end's circle and
        # the straight between their centres, at most 2 r longer than the line), so a 2-D
        # bound above that wins anyway.
        if flat * kappa_q >= (euclid + (2.0 + 4.0 * math.pi) * radius) * q:
            return flat * kappa_q
        free_ = dubins_length(x, y, th, gx, gy, gth, radius)
    else:
        turn = abs((gth - th + math.pi) % (2.0 * math.pi) - math.pi)
        far = euclid > 4.0 * radius
        free_ = (
            max(euclid, radius * turn) if far else reeds_shepp_length(x, y, th, gx, gy, gth, radius)
        )
    return max(flat * kappa_q, free_ * q * (1.0 - 1e-12))


@numba.njit(cache=True, nogil=True)
def best_first(
    h,
    w,
    bins,
    gears,
    prefix,
    pad,
    free,
    by_start,
    drow,
    dcol,
    end,
    delay,
    rev,
    ptr,
    runs,
    change,
    wcost,
    cptr,
    ccell,
    cw,
    qscale,
    starts,
    goal_mask,
    mode,
    h2d,
    kappa_q,
    goal,
    radius,
    q,
    g,
    key,
    parent,
    via,
    heap,
    pos,
    touched,
):
    """Dijkstra (``mode`` 0) or A* (``mode`` > 0, :func:`_heuristic`) from ``starts`` to the
    first goal state popped (``goal_mask`` over the ``H * W * B`` states of one gear).

    Returns ``(goal_state, cost, primitives, expansions)``: ``goal_state = -1`` when no goal
    is reachable, else the primitives from the start to it.  A state whose cost falls after
    it was expanded is queued again, so the answer is optimal for any admissible bound (ours
    are consistent as well; see ``core.vehicle``).

    The work arrays (one entry per state: ``g`` INF, ``key`` inf, ``parent``, ``via`` and
    ``pos`` -1; ``heap`` and ``touched`` anything) come in clean and go out clean: only the
    states the search touched are reset, so a query costs what it explores, not the size of
    the lattice.
    """
    layer = h * w * bins
    bin_width = 2.0 * math.pi / bins
    size = 0
    nt = 0
    for s in starts:
        if g[s] == INF:
            touched[nt] = s
            nt += 1
        g[s] = 0
        key[s] = _heuristic(mode, s, h, w, bins, h2d, kappa_q, goal, radius, q, bin_width)
        size = _heap_push(heap, pos, key, size, s)
    expansions = 0
    found = -1
    while size > 0:
        s, size = _heap_pop(heap, pos, key, size, -2)
        if goal_mask[s % layer]:
            found = s
            break
        expansions += 1
        gear = s // layer
        cell = (s - gear * layer) // bins
        b = s % bins
        row = cell // w
        col = cell - row * w
        for p in range(by_start[b], by_start[b + 1]):
            nr, nc = row + drow[p], col + dcol[p]
            if nr < 0 or nr >= h or nc < 0 or nc >= w or not free[nr, nc, end[p]]:
                continue  # the end state is blocked: no need to sweep
            ng = rev[p] if gears == 2 else 0
            step = move_ticks(p, row, col, delay, pad, wcost, cptr, ccell, cw, qscale)
            cost = g[s] + step + (change if ng != gear else 0)
            t = ((ng * h + nr) * w + nc) * bins + end[p]
            if cost < g[t] and _clear(prefix, pad, ptr, runs, p, row, col):
                if g[t] != INF:
                    hv = key[t] - g[t]  # its bound, from its key (a Reeds-Shepp one is dear)
                else:
                    hv = _heuristic(mode, t, h, w, bins, h2d, kappa_q, goal, radius, q, bin_width)
                if not math.isfinite(hv):
                    continue  # the 2-D bound says no goal is reachable from there
                if g[t] == INF:
                    touched[nt] = t
                    nt += 1
                g[t] = cost
                parent[t] = s
                via[t] = p
                key[t] = cost + hv
                size = _heap_push(heap, pos, key, size, t)
    total = INF
    steps = 0
    if found >= 0:
        total = g[found]
        s = found
        while parent[s] >= 0:
            steps += 1
            s = parent[s]
    prims = np.empty(steps, dtype=np.int64)
    if found >= 0:
        s = found
        k = steps
        while parent[s] >= 0:
            k -= 1
            prims[k] = via[s]
            s = parent[s]
    for i in range(nt):
        s = touched[i]
        g[s] = INF
        key[s] = np.inf
        parent[s] = -1
        via[s] = -1
        pos[s] = -1
    return found, total, prims, expansions


@numba.njit(cache=True, nogil=True)
def field_wave(
    h,
    w,
    bins,
    gears,
    prefix,
    pad,
    free,
    start,
    by_end,
    by_end_ids,
    drow,
    dcol,
    delay,
    rev,
    ptr,
    runs,
    change,
    wcost,
    cptr,
    ccell,
    cw,
    qscale,
    goals,
    targets,
    max_ticks,
):
    """The neural field's wave over the lattice, tick by tick (the fast path of the delayed
    field, ``docs/cost_field.md``): returns ``(D, ticks)``, ``D[s]`` the tick before neuron
    ``s`` first fires (its cost to the goal) for the neurons that have fired, ``-1`` for the
    rest, and ``ticks`` the tick the first target fired (``-1``: none ever will, or not
    within ``max_ticks``).

    Neuron ``k`` hears neuron ``m`` through each primitive ``p`` usable from ``k`` that ends
    on ``m``, after the move's ticks from ``k`` (:func:`move_ticks`; plus ``change`` when the
    move changes gear); with a cost grid ``delay[p]`` bounds them from above (the ring's
    depth).  The
    goals fire at tick 1; a neuron that fires at ``t`` tells every neuron that hears it the
    latest tick it will fire, and the ring of buckets pops one tick at a time, so the
    state after each tick is the field's.  It stops once the bucket of the first target's
    tick is done (the paper's stop rule).
    """
    layer = h * w * bins
    n = gears * layer
    none = np.iinfo(np.int64).max
    depth = 1
    for p in range(delay.size):
        depth = max(depth, delay[p] + change + 1)
    d = np.full(n, -1, dtype=np.int64)
    tent = np.full(n, none, dtype=np.int64)
    head = np.full(depth, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    prv = np.full(n, -1, dtype=np.int64)
    is_target = np.zeros(n, dtype=np.bool_)
    for s in targets:
        is_target[s] = True
    queued = 0
    for s in goals:
        if tent[s] != 0:
            tent[s] = 0
            _link(s, 0, head, nxt, prv)
            queued += 1
    tick = 0
    while queued > 0 and tick <= max_ticks:
        b = tick % depth
        m = head[b]
        head[b] = -1
        hit = False
        while m >= 0:
            after = nxt[m]
            queued -= 1
            d[m] = tick
            tent[m] = none
            if is_target[m]:
                hit = True
            gear = m // layer
            cell = (m - gear * layer) // bins
            mb = m % bins
            row = cell // w
            col = cell - row * w
            for j in range(by_end[mb], by_end[mb + 1]):
                p = by_end_ids[j]
                if gears == 2 and rev[p] != gear:
                    continue  # m was reached in the other gear
                kr = row - drow[p]
                kc = col - dcol[p]
                if kr < 0 or kr >= h or kc < 0 or kc >= w or not free[kr, kc, start[p]]:
                    continue
                if not _clear(prefix, pad, ptr, runs, p, kr, kc):
                    continue
                step = move_ticks(p, kr, kc, delay, pad, wcost, cptr, ccell, cw, qscale)
                for kg in range(gears):
                    k = ((kg * h + kr) * w + kc) * bins + start[p]
                    if d[k] >= 0:
                        continue  # fired already
                    t = tick + step + (change if kg != gear else 0)
                    old = tent[k]
                    if t < old:
                        if old != none:
                            _unlink(k, old, head, nxt, prv)
                        else:
                            queued += 1
                        tent[k] = t
                        _link(k, t, head, nxt, prv)
            m = after
        if hit:
            return d, tick + 1
        tick += 1
    return d, -1


@numba.njit(cache=True, nogil=True)
def climb(
    h,
    w,
    bins,
    gears,
    prefix,
    pad,
    by_start,
    drow,
    dcol,
    end,
    delay,
    rev,
    ptr,
    runs,
    change,
    wcost,
    cptr,
    ccell,
    cw,
    qscale,
    d,
    s,
):
    """The robot's ascent of the field's LTA from state ``s`` (``D`` from :func:`field_wave`):
    at each state the usable primitive whose end ``m`` has fired and minimises ``D[m] +
    delay`` (the first in order on a tie), until ``D = 0``.  With ``D`` exact every step
    keeps ``D[s] = delay + D[m]``, so the walk is a cheapest path.  Returns the primitives
    taken (``-1`` ends them)."""
    layer = h * w * bins
    out = np.full(d[s] + 1, -1, dtype=np.int32)
    k = 0
    while d[s] > 0:
        gear = s // layer
        cell = (s - gear * layer) // bins
        b = s % bins
        row = cell // w
        col = cell - row * w
        best = INF
        bp = -1
        bt = -1
        for p in range(by_start[b], by_start[b + 1]):
            if not _clear(prefix, pad, ptr, runs, p, row, col):
                continue
            ng = rev[p] if gears == 2 else 0
            t = ((ng * h + row + drow[p]) * w + col + dcol[p]) * bins + end[p]
            if d[t] < 0:
                continue
            step = move_ticks(p, row, col, delay, pad, wcost, cptr, ccell, cw, qscale)
            v = d[t] + step + (change if ng != gear else 0)
            if v < best:
                best, bp, bt = v, p, t
        if bp < 0 or best != d[s]:
            return out[:0]  # D is not a cost-to-go field: never for the field's own D
        out[k] = bp
        k += 1
        s = bt
    return out[:k]
