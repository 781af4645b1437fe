"""The compiled pieces of :class:`~core.IncrementalDistance`'s repair (``core._repair``
argues the two phases): finding what changed in a grid, phase 1 (support), phase 2's
seeds and its three queues (BFS, buckets, heap).

Every kernel works on the padded flat layout of :class:`~core._lattice.Lattice`, with the
distances ``g`` holding ``-inf`` on blocked cells and on the ghosts of non-periodic axes.
"""

from __future__ import annotations

import numba
import numpy as np

from ._exact import _heap_pop, _heap_push, _sides_free

_INF = np.inf


@numba.njit(cache=True, nogil=True)
def _diff_grid(old8, new8, old64, new64, starts, length, pfree, out):
    """The cells where the C-order grid ``new8`` differs from ``old8`` (compared a word at a
    time: ``old64``/``new64`` are their first bytes as uint64): ``old8`` and ``pfree``
    (the real cells: runs of ``length`` from ``starts``) take the new value, ``out`` their
    padded indices.  Returns ``(changed, freed - blocked)``."""
    n = 0
    freed = 0
    run = 0  # the run holding cell i (cells only go forward)
    for w in range(old64.size + 1):
        if w < old64.size:
            if old64[w] == new64[w]:
                continue
            lo, hi = 8 * w, 8 * w + 8
        else:
            lo, hi = 8 * old64.size, old8.size
        for i in range(lo, hi):  # branch-free: in a word that differs, which bytes do is noise
            while i >= (run + 1) * length:
                run += 1
            p = starts[run] + i - run * length
            now = new8[i] != 0
            flip = (old8[i] != 0) != now
            old8[i] = new8[i]
            pfree[p] = now
            freed += flip & now
            out[n] = p
            n += flip
    return n, 2 * freed - n


@numba.njit(cache=True, nogil=True)
def _mark_blocked(g, pfree):
    """``g = -inf`` on the blocked cells (and ghosts) of a search's answer: the repair's
    sentinel (one pass, no mask array)."""
    for p in range(g.size):
        g[p] = g[p] if pfree[p] else -_INF  # (a select, not a branch: obstacles are noise)


@numba.njit(cache=True, nogil=True)
def _apply_cost(pcost, pfree, starts, length, cost_flat, out, n):
    """Write the per-cell costs (1 on blocked cells) into ``pcost``; free cells whose cost
    changed are appended to ``out`` from ``n`` on.  Returns the new ``n``."""
    i = 0
    for r in range(starts.size):
        p0 = starts[r]
        for t in range(length):
            p = p0 + t
            c = cost_flat[i] if pfree[p] else 1.0
            i += 1
            if pcost[p] != c:
                pcost[p] = c
                if pfree[p]:
                    out[n] = p
                    n += 1
    return n


@numba.njit(cache=True, nogil=True)
def _raise_start(pfree, canon, moore, side_off, pcost, g, edited, ring, inq):
    """Phase 1's first queue, into ``ring`` from 0: the edited cells still valid (a removed
    goal, a cost changed) and the valid neighbours of the edited cells that may have relied
    on them (on their values before, or without corner cutting on moves past them).  Sets
    ``g`` of the blocked edited cells to -inf and of the freed ones to inf (unreached until
    phase 2).  Returns ``(tail, count)`` of the ring."""
    n = g.size
    corner = side_off is not None  # None: corner cutting (compiled apart: no test below)
    tail = 0
    count = 0
    old = np.empty(edited.size)
    for i in range(edited.size):
        c = edited[i]
        old[i] = g[c]
        if not pfree[c]:
            g[c] = -_INF
        elif g[c] < 0.0:
            g[c] = _INF  # freed: unreached until phase 2
    for i in range(edited.size):
        c = edited[i]
        if 0.0 <= g[c] < _INF and not inq[c]:  # a removed goal, a cost changed
            inq[c] = True
            ring[tail] = c
            tail = tail + 1 if tail + 1 < n else 0
            count += 1
        if (pfree[c] and pcost is None) or not 0.0 <= old[i] < _INF:
            continue  # freed cells only add moves; an unreached cell supported nobody
        for j in range(moore.size):
            k = c + moore[j]
            if canon is not None:
                k = canon[k]
            gk = g[k]
            if 0.0 <= gk < _INF and not inq[k] and (corner or gk > old[i]):
                inq[k] = True
                ring[tail] = k
                tail = tail + 1 if tail + 1 < n else 0
                count += 1
    return tail, count


@numba.njit(cache=True, nogil=True)
def _largest(g):
    """The largest finite distance (-1 if none)."""
    gmax = -1.0
    for q in range(g.size):
        gq = g[q]
        gmax = max(gmax, gq if gq < _INF else 0.0)
    return gmax


@numba.njit(cache=True, nogil=True)
def _rest(g, ring, head, count, gmax):
    """The distance the ``count`` cells queued from ``ring[head]`` still valid would carry
    their invalidation out to ``gmax``, summed: phase 1's projection of its checks to come."""
    n = g.size
    rest = 0.0
    p = head
    for _ in range(count):
        u = ring[p]
        if 0.0 <= g[u] < _INF:
            rest += gmax - g[u]
        p = p + 1 if p + 1 < n else 0
    return rest


@numba.njit(cache=True, nogil=True)
def _raise(
    pfree, canon, moore, nbr, fcost, bcost, side_start, side_off, pcost, isgoal,
    g, edited, ring, inq, bnd, seen, stamp, limit, early, step, inv_step,
):  # fmt: skip
    """Phase 1 (module docstring): invalidate (``g = inf``) every cell left without
    support.  ``g`` is -inf on blocked cells (so no test below needs ``pfree``).

    One scan over a checked cell ``v``'s neighbours ``v + nbr[i]`` (the Moore moves ``v``
    or its neighbour may make: ``fcost[i]`` the cost of ``v``'s move there, ``bcost[i]``
    of the move back, inf if not allowed; ``side_start``/``side_off`` the cells on the
    way of each, ``side_off`` None with corner cutting) finds at once whether one
    supports it, which rely on it and which are valid.  The cells an invalidated cell
    moves to that were valid then go to ``bnd``, each once (``seen`` set to ``stamp``):
    those still valid at the end are phase 2's way back in.

    Gives up past ``limit`` checks, or early: every ``step`` checks it projects the checks
    still to come as if every cell queued carried its invalidation on out to the largest
    distance on the map, a cell per ``1 / inv_step`` of distance (a cut region's front
    moving outwards; the small fronts of boxes and scattered cells have mostly died out by
    the first ``step``), and past ``early`` projected checks in all it gives up then.
    Returns ``(checks, invalidated, len(bnd))``, or ``(-checks, 0, 0)`` when it gave up."""
    n = g.size
    nn = nbr.size
    head = 0
    tail, count = _raise_start(pfree, canon, moore, side_off, pcost, g, edited, ring, inq)
    deps = np.empty(nn, dtype=np.int64)
    near = np.empty(nn, dtype=np.int64)
    checks = 0
    ni = 0
    nb = 0
    due = step
    gmax = -1.0
    while count > 0:
        v = ring[head]
        head = head + 1 if head + 1 < n else 0
        count -= 1
        inq[v] = False
        gv = g[v]
        if not 0.0 <= gv < _INF or isgoal[v]:
            continue
        checks += 1
        if checks > limit:
            return -checks, 0, 0
        if checks == due:
            due += step
            if gmax < 0.0:  # the largest distance (once: phase 1 only lowers it)
                gmax = _largest(g)
            if checks + _rest(g, ring, head, count, gmax) * inv_step > early:
                return -checks, 0, 0
        # branch-free: whether a neighbour supports v is a coin toss for the branch
        # predictor, and a mispredicted branch costs more than the scan
        cv = pcost[v] if pcost is not None else 1.0
        supported = False
        nd = 0
        nv = 0
        for i in range(nn):
            m = v + nbr[i]
            if canon is not None:
                m = canon[m]
            gm = g[m]
            ok = (gm >= 0.0) & (gm + fcost[i] * (pcost[m] if pcost is not None else 1.0) <= gv)
            if side_off is not None and ok:
                ok = _sides_free(pfree, v, 1, i, side_start, side_off)
            supported |= ok
            valid = (gm >= 0.0) & (gm < _INF)
            deps[nd] = m  # m moves to v (never a goal: 0 < gv + cost) and may rely on it
            nd += valid & (gm >= gv + bcost[i] * cv)
            near[nv] = m
            nv += valid & (fcost[i] < _INF)
        if supported:
            continue
        g[v] = _INF
        ni += 1
        for i in range(nd):
            k = deps[i]
            ring[tail] = k
            fresh = not inq[k]
            inq[k] = True
            count += fresh
            tail += fresh
            if tail == n:
                tail = 0
        for i in range(nv):  # the valid cells v moves to: where phase 2 comes back from
            m = near[i]
            bnd[nb] = m
            nb += seen[m] != stamp
            seen[m] = stamp
    return checks, ni, nb


@numba.njit(cache=True, nogil=True)
def _seeds(
    pfree, canon, wrap, moore, off, side_start, side_off, cost, pcost, percell, g, edited,
    goals, bnd, nb, seen, stamp, inv,
):  # fmt: skip
    """Phase 2's seeds (module docstring), each once: the new goals (set to 0); the edited
    cells still valid (a cost changed: their pop offers the new cost to their neighbours);
    the freed cells (without corner cutting also the neighbours of a freed one, which may
    move past it now) that a valid neighbour reaches for less than they hold, ``g`` set to
    that look-ahead (an upper bound); and the cells of ``bnd`` (``seen == stamp - 1``:
    phase 1's, the cells invalidated cells move to) still valid, at their own value (their
    pop offers it to the invalidated cells next to them).  Sorted by bucket
    ``int(g * inv)`` when ``inv > 0``."""
    corner = side_off.size > 0
    room = goals.size + edited.size * (moore.size + 1 if corner else 1) + nb
    was = stamp - 1  # phase 1's mark of a cell in bnd
    out = np.empty(room, dtype=np.int64)
    look = np.empty(room, dtype=np.int64)
    force = np.zeros(room, dtype=np.bool_)  # seed even if not lowered: a cost changed
    n = 0
    nl = 0
    for q in goals:
        g[q] = 0.0
        seen[q] = stamp
        out[n] = q
        n += 1
    for c in edited:
        if pfree[c] and seen[c] != stamp:
            force[nl] = g[c] < _INF  # (a cell of bnd is valid, so forced too)
            seen[c] = stamp
            look[nl] = c
            nl += 1
    for c in edited:
        if not corner or not pfree[c] or g[c] < _INF:
            continue
        for j in range(moore.size):  # c freed: its neighbours may move past it now
            k = c + moore[j]
            if wrap:
                k = canon[k]
            if seen[k] != stamp and g[k] > 0.0:
                force[nl] = seen[k] == was and g[k] < _INF
                seen[k] = stamp
                look[nl] = k
                nl += 1
    for i in range(nl):
        v = look[i]
        best = g[v]
        for j in range(off.size):
            m = v + off[j]
            if wrap:
                m = canon[m]
            gm = g[m]
            if gm >= 0.0:
                w = gm + cost[j] * (pcost[m] if percell else 1.0)
                if w < best and (not corner or _sides_free(pfree, v, 1, j, side_start, side_off)):
                    best = w
        if best < g[v] or force[i]:
            g[v] = best
            out[n] = v
            n += 1
    for i in range(nb):
        v = bnd[i]
        if seen[v] == was and 0.0 <= g[v] < _INF:  # still valid, not a seed yet
            seen[v] = stamp
            out[n] = v
            n += 1
    out = out[:n]
    if inv <= 0.0 or n < 2:
        return out
    # a counting sort by bucket (the buckets span the distances, not the cells)
    lo = np.iinfo(np.int64).max
    hi = 0
    for i in range(n):
        b = int(g[out[i]] * inv)
        lo = min(lo, b)
        hi = max(hi, b)
    if hi - lo > 4 * n + 1024:
        keys = np.empty(n)
        for i in range(n):
            keys[i] = g[out[i]]
        return out[np.argsort(keys)]
    start = np.zeros(hi - lo + 2, dtype=np.int64)
    for i in range(n):
        start[int(g[out[i]] * inv) - lo + 1] += 1
    for b in range(1, start.size):
        start[b] += start[b - 1]
    ordered = np.empty(n, dtype=np.int64)
    for i in range(n):
        b = int(g[out[i]] * inv) - lo
        ordered[start[b]] = out[i]
        start[b] += 1
    return ordered


@numba.njit(cache=True, nogil=True)
def _lower_fifo(pfree, canon, off, side_start, side_off, unit, g, seeds, queue):
    """Phase 2 when every move costs ``unit`` (no per-cell costs): a BFS whose FIFO queue,
    sorted by construction, is merged with the sorted seeds, so cells leave in the order
    of their values (Dijkstra).  A seed lowered since it was sorted left with the queue.
    Returns the cells settled."""
    n = queue.size
    nm = off.size
    keys = g[seeds]  # the seeds' values when sorted (a copy)
    head = 0
    tail = 0
    si = 0
    popped = 0
    while head != tail or si < seeds.size:
        if si < seeds.size and (head == tail or keys[si] <= g[queue[head]]):
            u = seeds[si]
            si += 1
            if g[u] < keys[si - 1]:
                continue
        else:
            u = queue[head]
            head = head + 1 if head + 1 < n else 0
        popped += 1
        nk = g[u] + unit
        for j in range(nm):
            k = u - off[j]  # k moves to u (blocked: -inf, goals: 0, never lowered)
            if canon is not None:
                k = canon[k]
            if nk < g[k] and (
                side_off is None or _sides_free(pfree, u, -1, j, side_start, side_off)
            ):
                g[k] = nk
                queue[tail] = k
                tail = tail + 1 if tail + 1 < n else 0
    return popped


@numba.njit(cache=True, nogil=True)
def _lower_buckets(
    pfree, canon, off, side_start, side_off, cost, pcost, g, seeds, inv, cmax,
    nxt, prv, queued,
):  # fmt: skip
    """Phase 2 on a bucket queue of ``dijkstra_buckets``' width ``1 / inv`` (a cell popped
    from the current bucket is final).  The buckets are doubly linked lists through
    ``nxt``/``prv`` (a lowered cell moves to its new bucket: fixed memory, no stale
    entries; ``queued`` all False on entry and on exit); the seeds (sorted by bucket)
    enter when the queue reaches their bucket.  Returns the cells settled."""
    nm = off.size
    nbk = int(cmax * inv) + 2
    first = np.full(nbk, -1, dtype=np.int64)
    keys = g[seeds]  # the seeds' values when sorted (a copy)
    count = 0
    si = 0
    level = 0
    popped = 0
    while True:
        if count == 0:
            if si == seeds.size:
                break
            level = max(level, int(keys[si] * inv))
        b = level % nbk
        while si < seeds.size and int(keys[si] * inv) <= level:
            u = seeds[si]
            si += 1
            if not queued[u] and g[u] == keys[si - 1]:  # else lowered since: queued or done
                queued[u] = True
                prv[u] = -1
                nxt[u] = first[b]
                if first[b] >= 0:
                    prv[first[b]] = u
                first[b] = u
                count += 1
        while first[b] >= 0:
            u = first[b]
            first[b] = nxt[u]
            if nxt[u] >= 0:
                prv[nxt[u]] = -1
            queued[u] = False
            count -= 1
            popped += 1
            gu = g[u]
            cu = pcost[u] if pcost is not None else 1.0
            for j in range(nm):
                k = u - off[j]  # k moves to u (blocked: -inf, goals: 0, never lowered)
                if canon is not None:
                    k = canon[k]
                nk = gu + cost[j] * cu
                if nk < g[k] and (
                    side_off is None or _sides_free(pfree, u, -1, j, side_start, side_off)
                ):
                    t = int(nk * inv) % nbk
                    if queued[k]:
                        t0 = int(g[k] * inv) % nbk
                        if t0 == t:
                            g[k] = nk
                            continue
                        if prv[k] >= 0:
                            nxt[prv[k]] = nxt[k]
                        else:
                            first[t0] = nxt[k]
                        if nxt[k] >= 0:
                            prv[nxt[k]] = prv[k]
                    else:
                        queued[k] = True
                        count += 1
                    g[k] = nk
                    prv[k] = -1
                    nxt[k] = first[t]
                    if first[t] >= 0:
                        prv[first[t]] = k
                    first[t] = k
        level += 1
    return popped


@numba.njit(cache=True, nogil=True)
def _lower_heap(
    pfree, canon, wrap, off, side_start, side_off, cost, pcost, percell, g, seeds, heap, pos,
):  # fmt: skip
    """Phase 2 on the indexed binary heap keyed by ``g`` (``pos`` all -1 on entry and on
    exit).  Returns the cells settled."""
    nm = off.size
    corner = side_off.size > 0
    size = 0
    for s in seeds:
        size = _heap_push(heap, pos, g, size, s)
    popped = 0
    while size > 0:
        u, size = _heap_pop(heap, pos, g, size, -1)
        popped += 1
        gu = g[u]
        cu = pcost[u] if percell else 1.0
        for j in range(nm):
            k = u - off[j]
            if wrap:
                k = canon[k]
            nk = gu + cost[j] * cu
            if nk < g[k] and (not corner or _sides_free(pfree, u, -1, j, side_start, side_off)):
                g[k] = nk
                size = _heap_push(heap, pos, g, size, k)
    return popped
