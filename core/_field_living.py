"""The field following a change of its map while it runs (``NeuralField.edit``).

Lemmon's field is a one-shot wave: once it has passed, every reached neuron oscillates with
period 2 and nothing in Eq. 4-5 ever changes its LTA again.  A wall painted behind the wave
leaves the LTA of the cells behind it as it was (a robot climbing it runs into the wall),
a door opened leaves the cells beyond it unreached.  Restarting the wave from tick 0 fixes
both but throws away what the field knows everywhere else.

What the field knows is its phase: a neuron first fired at tick ``rho + 1`` (``rho`` its
distance from the goal, docs/design.md §1.3) and reads ``w = n - rho``; ``E = n - w`` is its
apparent distance, what its LTA says relative to the goal's own count ``n``.  After an
edit the field follows the change by re-initialising the affected region and letting the
wave refill it, with two local rules (each neuron looks only at its coupled neighbours):

1. **support**, at the edit — a reached neuron ``k`` (not a goal) whose ``E_k`` no coupled
   neighbour explains (no ``m`` with ``E_m + 1 = E_k``) has lost the way its wave came by:
   it is re-initialised (``x = w = 0``, unreached) and so, in turn, are the neurons that
   relied on it.  This is a fast inhibitory signal (it runs through the region at once,
   ahead of the wave): with move costs > 0 support is acyclic (a supporter is strictly
   closer), so it ends, and it leaves no neuron reading less than its new distance
   (every remaining ``E`` has a support chain of free cells down to a goal, ``E >= D``).
   A removed goal loses its clamp and goes the same way; an added one is lit with
   ``E = 0`` (it fires with the goal's count).
2. **relaxation**, every tick — the paper's own Eq. 6 in the field's moving frame:
   ``E_k = min(E_k, min_m E_m + 1)``, the value taken only once the wave could have
   brought it (``E <= n``: the neuron fires for the first time at ``E + 1``, in phase with
   its neighbours, exactly as the wave would light it).  Without an edit this *is* the
   wave: an unreached neuron next to the wavefront takes ``E = n``.

Rule 2 never goes below a distance (an offer ``E_m + 1 >= D_m + 1 >= D_k``), so values only
fall, towards ``D``; a tick in which no value falls (only unreached neurons light at
``E = n``, the plain wave) leaves nothing for rule 2 to do on later ticks either, and then
``E = D`` wherever ``D < n`` (by induction along a shortest way): the field is exactly the
new map's field at tick ``n`` (``settled``), the state a field that always had the new map
would be in.  Tests check that against a fresh field and ``core.IncrementalDistance``.
The refill costs the depth of the re-initialised region in ticks (a restart costs the
whole wave), and the work is only where something changes.

Rejected designs: letting rule 1 run at the wave's speed instead (a reset neuron then takes
the stale value of a neighbour not reset yet and the region counts to infinity, the
distance-vector problem); a goal re-emitting waves periodically (no faster than restarting:
a cell's reading is right only once the latest wave has passed it).

**Conduction delays** (integer metrics, custom kernels, per-cell costs: ``core._delays``,
``docs/cost_field.md``).  There ``m``'s output reaches a neighbour ``k`` that hears it
``delay(k, m) = base(m - k) * cost[m]`` ticks later, and a neuron first fires at
``1 + D``, ``D_k = min_m D_m + delay(k, m)``; the state is again ``E`` (``rho`` of the
bucket-queue kernel, ``core._field_cost``).  The two rules with weights:

1. **support** — ``k`` is explained by a neighbour ``m`` it hears when ``E_m + delay(k, m)
   = E_k``; an unexplained reached neuron is re-initialised, and so are, in turn, the
   neurons it explained.  Delays are ``>= 1``, so support is still acyclic (a supporter is
   strictly closer) and it leaves every remaining ``E`` the cost of a walk of the new map
   down to a goal, ``E >= D``.  The delays checked are the new map's: painting a cost on
   ``m`` breaks the support of every neighbour that heard ``m`` through it.
2. **relaxation** — Eq. 6 again, weighted: ``E_k = min(E_k, min_m E_m + delay(k, m))``,
   an offer taken only once the wave could have brought it (``<= n``: the neuron fires in
   phase with the goal).  Without an edit the minimising neighbour of a neuron with
   ``D_k = n`` was set at tick ``D_m = n - delay``, so the offer ``n`` is taken at ``n``
   and none earlier: this is the wave of delays, one bucket a tick.  The kernel is
   event-driven: a change to ``v`` at tick ``n`` wakes each neighbour that hears ``k``
   when the offer ``v + delay`` can be taken, ``max(n + 1, v + delay)`` (Dial's ring of
   ``max_delay + 1`` buckets); a neuron that wakes before a better offer can be taken
   wakes again then.  Like the unit rule (and Eq. 6) the relaxation runs one coupling a
   tick, not at the delays' speed: it carries the correction of a phase, not a wave.

A change with ``v < n`` (below the plain wave) wakes its neighbours at ``n + 1`` with
offers below the plain wave: a *fast* signal; the field is ``settled`` once none is due
(a tick passed without one).  Then ``E = D`` wherever ``D < n``, by induction along a
shortest way: the goal is right; if ``m`` (``E_m = D_m``, last set at ``s``) is ``k``'s
predecessor, it woke ``k`` at ``max(s + 1, D_k)``: before ``n`` (and ``k`` took ``D_m +
delay = D_k``, then allowed), or at ``n`` with ``s = n - 1 > D_m``, a fast signal still
due.  Rule 2 never goes below ``D`` (``E_m + delay >= D_m + delay >= D_k``), so the field
is the new map's at tick ``n`` and from then on fires as its wave does.  A first cost
paint on a unit-delay field hands its state to the delayed kernel and goes on there.

**State LTA noise** (``lta_noise_model`` ``state``/``state_positive``: ``w`` gets noise at
every tick) changes nothing in the phase, so the rules are the same; the noise keeps being
added at every tick, and a re-initialised neuron (``x = w = 0``), like a blocked one
(``lambda = 0``), starts its noise again from 0.  So a settled noisy field is the new
map's clean field plus, on each neuron, the noise gathered since it was last
re-initialised (the whole run, for every neuron the edit did not touch).  The numpy
reference (STA noise, or ``A`` below the period-2 bound, where no phase is defined) has
no such state and restarts.

This module is the compiled form of both rules on the wavefront kernels' state (``rho`` on
the padded lattice): ``purge``/``living_ticks`` for the unit-delay field
(``core._field_binary``), ``purge_delayed``/``living_ticks_delayed`` for delays.
"""

from __future__ import annotations

import numba
import numpy as np

from ._delay_ring import NONE, _link, _unlink
from ._exact import _sides_free


@numba.njit(cache=True, nogil=True)
def _mark_add(k, out, n, mark):
    if not mark[k]:
        mark[k] = True
        out[n] = k
        n += 1
    return n


@numba.njit(cache=True, nogil=True)
def neighbourhoods(cells, pfree, off, canon, wrap, mark, out):
    """The free ones of the (real) cells and their Moore neighbours, each once, into
    ``out``; returns how many.  ``mark`` is scratch (left all False)."""
    n = 0
    for c in cells:
        k = canon[c] if wrap else c
        if pfree[k]:
            n = _mark_add(k, out, n, mark)
        for j in range(off.size):
            u = c + off[j]
            if wrap:
                u = canon[u]
            if pfree[u]:
                n = _mark_add(u, out, n, mark)
    for i in range(n):
        mark[out[i]] = False
    return n


@numba.njit(cache=True, nogil=True)
def _supported(k, r, pfree, canon, wrap, off, side_start, side_off, rho):
    corner = side_off.size > 0
    for j in range(off.size):
        if corner and not _sides_free(pfree, k, 1, j, side_start, side_off):
            continue
        m = k + off[j]
        if wrap:
            m = canon[m]
        if rho[m] >= 0 and rho[m] + 1 == r:
            return True
    return False


@numba.njit(cache=True, nogil=True)
def purge(pfree, canon, wrap, off, side_start, side_off, rho, isgoal, seeds, queue, inq, out):
    """Rule 1 to its end from the cells ``seeds``: re-initialise every reached neuron
    without support, then look again at the neurons it supported.  Writes the neurons
    re-initialised into ``out``; returns how many."""
    head = 0
    tail = 0
    size = queue.size
    for k in seeds:
        if not inq[k]:
            inq[k] = True
            queue[tail % size] = k
            tail += 1
    count = 0
    nm = off.size
    corner = side_off.size > 0
    while head < tail:
        k = queue[head % size]
        head += 1
        inq[k] = False
        r = rho[k]
        if r < 0 or not pfree[k] or isgoal[k]:
            continue
        if _supported(k, r, pfree, canon, wrap, off, side_start, side_off, rho):
            continue
        rho[k] = -1
        out[count] = k
        count += 1
        for j in range(nm):
            if corner and not _sides_free(pfree, k, 1, j, side_start, side_off):
                continue
            m = k + off[j]
            if wrap:
                m = canon[m]
            if rho[m] == r + 1 and not inq[m]:
                inq[m] = True
                queue[tail % size] = m
                tail += 1
    return count


@numba.njit(cache=True, nogil=True)
def living_ticks(
    pfree,
    canon,
    wrap,
    off,
    side_start,
    side_off,
    rho,
    isgoal,
    dirty,
    ndirty,
    scratch,
    new,
    mark,
    tick,
    ticks,
    stop,
):
    """Up to ``ticks`` ticks of rule 2 from ``tick`` on the cells ``dirty[:ndirty]`` (the
    only ones whose rule can fire).  Stops early once padded cell ``stop`` is active
    (``stop < 0``: never) or nothing is left to look at.

    Returns ``(ticks done, cells left in dirty, trailing ticks in which no value fell)``.
    """
    corner = side_off.size > 0
    nm = off.size
    calm = 0
    done = 0
    while done < ticks and ndirty > 0:
        n = tick + done
        for i in range(ndirty):  # from the values before this tick (synchronous)
            k = dirty[i]
            r = rho[k]
            if not pfree[k]:
                new[i] = -2
                continue
            if isgoal[k]:
                new[i] = 0
                continue
            best = np.int64(1) << 60
            for j in range(nm):
                if corner and not _sides_free(pfree, k, 1, j, side_start, side_off):
                    continue
                m = k + off[j]
                if wrap:
                    m = canon[m]
                rm = rho[m]
                if rm >= 0 and rm + 1 < best:
                    best = rm + 1
            new[i] = best if best <= n and (r < 0 or best < r) else r
        # write; next tick look at what changed and its neighbours (and, at tick 0, at
        # the cells a goal lit now reaches one tick later)
        nnext = 0
        fell = False
        for i in range(ndirty):
            k = dirty[i]
            v = new[i]
            if v == rho[k]:
                continue
            if not (rho[k] == -1 and v == n):
                fell = True
            rho[k] = v
            nnext = _mark_add(k, scratch, nnext, mark)
            for j in range(nm):
                u = k + off[j]
                if wrap:
                    u = canon[u]
                if pfree[u]:
                    nnext = _mark_add(u, scratch, nnext, mark)
        if n == 0:
            for i in range(ndirty):
                k = dirty[i]
                if pfree[k] and rho[k] == -1:
                    nnext = _mark_add(k, scratch, nnext, mark)
        for i in range(nnext):
            mark[scratch[i]] = False
            dirty[i] = scratch[i]
        ndirty = nnext
        done += 1
        calm = 0 if fell else calm + 1
        if stop >= 0:
            s = rho[stop]
            if s >= 0 and (n - s) % 2 == 0:  # active at n + 1
                break
    return done, ndirty, calm


# -- conduction delays (core._field_cost): the same two rules, weighted -------------------
_NONE = NONE  # no wake-up tick


@numba.njit(cache=True, nogil=True)
def _delay(base, pcost, j, m):
    return np.int64(base[j] * pcost[m] + 0.5)


@numba.njit(cache=True, nogil=True)
def _wake(k, t, tent, head, nxt, prv, queued):
    """Queue ``k`` to look at its neighbours at tick ``t`` (each cell is queued once, at its
    earliest wake-up; a later one is found again when it looks, see ``living_ticks_delayed``)."""
    old = tent[k]
    if t >= old:
        return
    if old != _NONE:
        _unlink(k, old, head, nxt, prv)
    else:
        queued[0] += 1
    tent[k] = t
    _link(k, t, head, nxt, prv)


@numba.njit(cache=True, nogil=True)
def wake_all(cells, t, tent, head, nxt, prv, queued):
    for k in cells:
        _wake(k, t, tent, head, nxt, prv, queued)


@numba.njit(cache=True, nogil=True)
def queued_cells(head, nxt, out):
    """The cells waiting in the buckets, into ``out``; returns how many."""
    n = 0
    for b in range(head.size):
        v = head[b]
        while v >= 0:
            out[n] = v
            n += 1
            v = nxt[v]
    return n


@numba.njit(cache=True, nogil=True)
def purge_delayed(
    pfree, canon, wrap, off, side_start, side_off, base, pcost, rho, isgoal, seeds, queue, inq, out
):
    """Rule 1 with delays: a reached neuron ``k`` is supported when some neighbour ``m`` it
    hears has ``D_m + delay(k, m) = D_k``; re-initialise the unsupported ones, then look
    again at the neurons that heard them.  Writes the re-initialised into ``out``."""
    head = 0
    tail = 0
    size = queue.size
    for k in seeds:
        if not inq[k]:
            inq[k] = True
            queue[tail % size] = k
            tail += 1
    count = 0
    nm = off.size
    corner = side_off.size > 0
    while head < tail:
        k = queue[head % size]
        head += 1
        inq[k] = False
        r = rho[k]
        if r < 0 or not pfree[k] or isgoal[k]:
            continue
        supported = False
        for j in range(nm):
            if corner and not _sides_free(pfree, k, 1, j, side_start, side_off):
                continue
            m = k + off[j]
            if wrap:
                m = canon[m]
            rm = rho[m]
            if rm >= 0 and rm + _delay(base, pcost, j, m) == r:
                supported = True
                break
        if supported:
            continue
        rho[k] = -1
        out[count] = k
        count += 1
        for j in range(nm):  # the neurons that hear k (they move into k with the move j)
            if corner and not _sides_free(pfree, k, -1, j, side_start, side_off):
                continue
            h = k - off[j]
            if wrap:
                h = canon[h]
            if rho[h] == r + _delay(base, pcost, j, k) and not inq[h]:
                inq[h] = True
                queue[tail % size] = h
                tail += 1
    return count


@numba.njit(cache=True, nogil=True)
def living_ticks_delayed(
    pfree,
    canon,
    wrap,
    off,
    side_start,
    side_off,
    base,
    pcost,
    rho,
    isgoal,
    tent,
    head,
    nxt,
    prv,
    queued,
    fast,
    popped,
    new,
    later,
    tick,
    ticks,
    stop,
):
    """Up to ``ticks`` ticks of rule 2 with conduction delays from ``tick``: each tick the
    neurons due to wake up take the best offer ``E_m + delay(k, m)`` of their reached
    neighbours that is ``<= n`` (the wave could have brought it), if it is lower than
    their own, and wake again when a better offer becomes possible.  A change to ``v`` at
    tick ``n`` wakes each neighbour that hears it at ``max(n + 1, v + delay)``; a change
    below the plain wave (``v < n``) can wake one at ``n + 1`` with an offer below the
    plain wave: a *fast* signal, ``fast[0]`` the last tick one is due (settled = none
    left).  Stops once ``stop`` is active or nothing is queued.  Returns the ticks done."""
    corner = side_off.size > 0
    nm = off.size
    size = head.size
    done = 0
    big = np.int64(1) << 60
    while done < ticks and queued[0] > 0:
        n = tick + done
        b = n % size
        cnt = 0
        v = head[b]
        head[b] = -1
        while v >= 0:  # take the bucket off the queue first: look from the old values
            after = nxt[v]
            tent[v] = _NONE
            queued[0] -= 1
            popped[cnt] = v
            cnt += 1
            v = after
        for i in range(cnt):
            k = popped[i]
            r = rho[k]
            later[i] = _NONE
            if not pfree[k]:
                new[i] = r
                continue
            if isgoal[k]:
                new[i] = 0
                continue
            best = big
            soon = big  # the best offer the wave cannot have brought yet
            for j in range(nm):
                if corner and not _sides_free(pfree, k, 1, j, side_start, side_off):
                    continue
                m = k + off[j]
                if wrap:
                    m = canon[m]
                rm = rho[m]
                if rm < 0:
                    continue
                offer = rm + _delay(base, pcost, j, m)
                if offer <= n:
                    if offer < best:
                        best = offer
                elif offer < soon:
                    soon = offer
            v = best if best < big and (r < 0 or best < r) else r
            new[i] = v
            if soon < big and (v < 0 or soon < v):
                later[i] = soon  # it fires in phase then: wake at that tick
        for i in range(cnt):
            k = popped[i]
            v = new[i]
            if v != rho[k]:
                rho[k] = v
                for j in range(nm):  # wake the neurons that hear k
                    if corner and not _sides_free(pfree, k, -1, j, side_start, side_off):
                        continue
                    h = k - off[j]
                    if wrap:
                        h = canon[h]
                    rh = rho[h]
                    if rh == -2 or isgoal[h]:
                        continue
                    offer = v + _delay(base, pcost, j, k)
                    if rh >= 0 and offer >= rh:
                        continue  # nothing to gain from it, now or later
                    if offer <= n:  # below the plain wave: a fast signal, due next tick
                        _wake(h, n + 1, tent, head, nxt, prv, queued)
                        if n + 1 > fast[0]:
                            fast[0] = n + 1
                    else:
                        _wake(h, offer, tent, head, nxt, prv, queued)
            if later[i] != _NONE:
                _wake(k, later[i], tent, head, nxt, prv, queued)
        done += 1
        if stop >= 0:
            s = rho[stop]
            if s >= 0 and (n - s) % 2 == 0:  # active at n + 1
                break
    return done
