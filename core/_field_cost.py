"""Fast path of the delayed field (costs as conduction delays, ``core/_delays.py``), exact
when every reached neuron keeps period 2 and there is no STA noise.

``docs/cost_field.md`` proves that then a neuron ``k`` first fires at ``t0[k] = 1 + D[k]``,
``D[k] = min_m (D[m] + delay(k, m))`` over the neighbours ``m`` it hears (``D = 0`` at the
goals), and toggles at every tick from then on.  So the field's whole state is ``D`` of the
neurons that have fired, exactly as the unit-delay kernel's ``rho`` (``_field_binary``):
the same closed forms give ``active``, ``lta`` and ``sta``.  What changes is which neurons
fire next: a neuron that fires at ``t`` lights each neighbour ``k`` that hears it at
``t + delay(k, m)`` at the latest.  That is Dial's integer bucket queue run one bucket per
tick: a ring of ``max_delay + 1`` buckets of doubly linked cells (each cell sits in at most
one bucket, at its earliest known firing tick; an earlier one moves it), on the padded flat
layout of :class:`~core._lattice.Lattice`.  Each tick pops one bucket, so the state after
every tick is the field's; once the queue is empty only the parity changes and
``run_until`` jumps to the answer.  Tests check every tick against the numpy reference.
"""

from __future__ import annotations

import numba
import numpy as np

from ._closed_form import closed_form_block_max_lta
from ._delay_ring import NONE, _link, _unlink
from ._exact import _sides_free
from ._field_binary import BinaryState, sorted_unique
from ._field_living import (
    living_ticks_delayed,
    neighbourhoods,
    purge_delayed,
    queued_cells,
    wake_all,
)
from ._lattice import Lattice


@numba.njit(cache=True, nogil=True)
def _advance(
    pfree,
    canon,
    wrap,
    off,
    side_start,
    side_off,
    base,
    pcost,
    rho,
    tent,
    head,
    nxt,
    prv,
    queued,
    sources,
    tick,
):
    """One tick from ``tick`` to ``tick + 1``: the neurons due to fire at ``tick + 1``
    (``D = tick``) fire and tell each neighbour that hears them when it will fire at the
    latest.  ``queued[0]`` counts the cells waiting in the buckets."""
    if tick == 0:  # the disturbance: the goals fire first
        for g in sources:
            if rho[g] == -1 and tent[g] != 0:
                tent[g] = 0
                _link(g, 0, head, nxt, prv)
                queued[0] += 1
    b = tick % head.size
    v = head[b]
    head[b] = -1
    nm = off.size
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    while v >= 0:
        after = nxt[v]
        rho[v] = tick  # first active at tick + 1
        queued[0] -= 1
        cv = pcost[v]
        for j in range(nm):
            k = v - off[j]  # k moves into v with the move j: it hears v after base * cost[v]
            if wrap:
                k = canon[k]
            if rho[k] != -1:  # fired already, or blocked (-2)
                continue
            if corner and not _sides_free(pfree, v, -1, j, side_start, side_off):
                continue
            t = tick + np.int64(base[j] * cv + 0.5)
            old = tent[k]
            if t < old:
                if old != NONE:
                    _unlink(k, old, head, nxt, prv)
                else:
                    queued[0] += 1
                tent[k] = t
                _link(k, t, head, nxt, prv)
        v = after


@numba.njit(cache=True, nogil=True)
def _run(
    pfree,
    canon,
    wrap,
    off,
    side_start,
    side_off,
    base,
    pcost,
    rho,
    tent,
    head,
    nxt,
    prv,
    queued,
    sources,
    tick,
    ticks,
    stop,
):
    """Tick up to ``ticks`` times from ``tick``, stopping once padded cell ``stop`` is
    active (``stop < 0``: never).  Returns the ticks done."""
    for t in range(ticks):
        n = tick + t
        if n > 0 and queued[0] == 0:
            # nothing will fire for the first time any more: only the parity changes
            if stop < 0 or rho[stop] < 0:
                return ticks
            m = n + 1 if (n - rho[stop]) % 2 == 0 else n + 2
            return min(m - tick, ticks)
        _advance(
            pfree,
            canon,
            wrap,
            off,
            side_start,
            side_off,
            base,
            pcost,
            rho,
            tent,
            head,
            nxt,
            prv,
            queued,
            sources,
            n,
        )
        if stop >= 0:
            s = rho[stop]
            if s >= 0 and (n - s) % 2 == 0:  # active at n + 1
                return t + 1
    return ticks


@numba.njit(cache=True, nogil=True)
def _active_at(r, t):
    return 0 <= r < t and (t - 1 - r) % 2 == 0


@numba.njit(cache=True, nogil=True)
def _sta(
    rho, tick, pfree, canon, wrap, off, side_start, side_off, base, pcost, sources, y, starts, run
):
    """``x = y [goal] + (neighbours whose delayed output arrived last tick)`` on active
    cells, else 0, for the real cells in C order."""
    out = np.zeros(starts.size * run)
    nm = off.size
    corner = side_off.size > 0
    k = -1
    for first in starts:
        for p in range(first, first + run):
            k += 1
            if not _active_at(rho[p], tick):
                continue
            s = 0.0
            for j in range(nm):
                q = p + off[j]  # p hears q after base[j] * cost[q]
                if wrap:
                    q = canon[q]
                if rho[q] < 0:
                    continue
                if corner and not _sides_free(pfree, p, 1, j, side_start, side_off):
                    continue
                delay = np.int64(base[j] * pcost[q] + 0.5)
                if _active_at(rho[q], tick - delay):
                    s += 1.0
            goal = False
            for g in sources:
                if g == p:
                    goal = True
            out[k] = (y if goal else 0.0) + s
    return out


class CostState(BinaryState):
    """Delayed-field state for :class:`~core.NeuralField` (see the module docstring).

    ``base`` are the costs of the lattice's allowed moves ``allowed`` and ``pcost`` the
    flat padded per-cell costs (finite on free cells); every ``base * cost`` is a whole
    number of ticks (checked by the field)."""

    delays = True

    def __init__(self, lat: Lattice, goals, disturbance, base, allowed, pcost, max_delay):
        super().__init__(lat, goals, disturbance)
        self.rho = self.rho.astype(np.int64)
        self.table = lat.table(allowed)
        self.base = np.ascontiguousarray(base, dtype=np.float64)
        self.pcost = pcost
        self.tent = np.full(lat.size, NONE, dtype=np.int64)
        self.head = np.full(int(max_delay) + 1, -1, dtype=np.int64)
        self.nxt = np.full(lat.size, -1, dtype=np.int64)
        self.prv = np.full(lat.size, -1, dtype=np.int64)
        self.queued = np.zeros(1, dtype=np.int64)
        self.order = None  # the unit kernel's activation order is not used here
        self.allowed = np.asarray(allowed, dtype=np.bool_)
        self.fast = None  # after an edit: the last tick a fast signal is due

    def _cost_args(self):
        off, side_start, side_off = self.table
        lat = self.lat
        return lat.pfree, lat.canon, lat.wrap, off, side_start, side_off, self.base, self.pcost

    def run_until(self, stop: int, ticks: int) -> int:
        """Tick until padded cell ``stop`` is active (-1: never), at most ``ticks`` times."""
        total = 0
        if self.living:
            total = self._live(stop, ticks)
            if self.living or total == ticks or (stop >= 0 and self.is_active(stop)):
                return total
        queue = (self.rho, self.tent, self.head, self.nxt, self.prv, self.queued)
        done = _run(*self._cost_args(), *queue, self.sources, self.tick, ticks - total, stop)
        self.tick += done
        return total + done

    # -- reading: the closed forms (no activation order is kept here) --------------------
    def active_packed(self) -> tuple[np.ndarray, int]:
        """``(np.packbits(active.ravel(), bitorder="little"), active count)``."""
        active = self.active()
        return np.packbits(active.ravel(), bitorder="little"), int(np.count_nonzero(active))

    def lta_block_max(self, factor: int) -> np.ndarray:
        """The largest LTA of each block (2-D): one pass over rho."""
        return closed_form_block_max_lta(self.rho, self.tick, self.lat, factor)

    # -- edits (core._field_living, the rules with delays) --------------------------------
    @property
    def settled(self) -> bool:
        """Whether the field is the exact field of its map again: no fast signal is due."""
        return not self.living or int(self.fast[0]) < self.tick

    @property
    def quiet(self) -> bool:
        """No edit being followed and nothing queued to fire."""
        return not self.living and int(self.queued[0]) == 0

    @classmethod
    def from_unit(cls, unit: BinaryState, base, allowed, max_delay) -> tuple[CostState, np.ndarray]:
        """The delayed state of a unit-delay field (every delay 1 so far), and the cells its
        rules would look at next (its wavefront, or the cells of an edit being followed)."""
        lat = unit.lat
        state = cls(lat, [], unit.y, base, allowed, np.ones(lat.size), max_delay)
        state.sources = unit.sources
        state.isgoal = unit.isgoal.copy()
        state.rho = unit.rho.astype(np.int64)
        state.tick = unit.tick
        if unit.living:
            pending = unit._dirty[: unit.ndirty].astype(np.int64)
        else:
            pending = unit.order[unit.span[0] : unit.span[1]].astype(np.int64)
        return state, pending

    def edit(self, lat: Lattice, goals, pcost=None, max_delay=None, pending=None) -> None:
        """Take the new map ``lat`` (same shape), goals and flat padded costs ``pcost``
        (default: unchanged); the weighted rules follow the change from the next tick on.
        ``pending``: more cells to look at (see :meth:`from_unit`)."""

        n = self.tick
        self.edited = True
        self._planes = None
        if pcost is None:
            pcost = self.pcost
        if self.fast is None:  # the first edit: the scratch of the rules
            self.fast = np.full(1, -1, dtype=np.int64)
            self._popped = np.empty(lat.size, dtype=np.int64)
            self._newv = np.empty(lat.size, dtype=np.int64)
            self._later = np.empty(lat.size, dtype=np.int64)
            self._mark = np.zeros(lat.size, dtype=np.bool_)
            self._queue = np.empty(lat.size, dtype=np.int64)
            self._cells = np.empty(lat.size, dtype=np.int64)
            # the plain wave leaves its last tentative tick on fired cells: keep the queue's
            count = queued_cells(self.head, self.nxt, self._cells)
            keys = self.tent[self._cells[:count]]
            self.tent[:] = NONE
            self.tent[self._cells[:count]] = keys
        if max_delay is not None and int(max_delay) + 1 > self.head.size:
            self._grow(int(max_delay) + 1)
        old = self.lat
        # the real cells whose map or cost changed (one flat compare each, no index array of
        # the padded grid; a periodic axis's ghosts change with their cell)
        moved = np.flatnonzero(old.pfree != lat.pfree)
        recosted = np.flatnonzero(self.pcost != pcost)
        if lat.wrap:
            moved = moved[lat.canon[moved] == moved]
            recosted = recosted[lat.canon[recosted] == recosted]
        self.rho[moved] = np.where(lat.pfree[moved], -1, -2)
        sources = lat.indices(goals)
        self.isgoal[self.sources] = False
        self.isgoal[sources] = True
        lit = sources[self.rho[sources] != 0]
        self.rho[lit] = 0  # a new goal fires with the goal's count
        edited = sorted_unique(
            np.concatenate([moved, recosted, self.sources, sources]).astype(np.int64), lat.size
        )
        self.lat = lat
        self.sources = sources
        self.pcost = pcost
        self.table = lat.table(self.allowed)
        args = self._cost_args()
        nq = queued_cells(self.head, self.nxt, self._cells)
        extra = [] if pending is None else [np.asarray(pending, dtype=np.int64)]
        look = sorted_unique(np.concatenate([edited, *extra]), lat.size)
        k = neighbourhoods(
            look, lat.pfree, lat.offsets, lat.canon, lat.wrap, self._mark, self._queue
        )
        seeds = np.concatenate([self._queue[:k], self._cells[:nq]])
        self.purged = purge_delayed(
            *args, self.rho, self.isgoal, seeds, self._queue, self._mark, self._popped
        )
        self.last_purged = self._popped[: self.purged].copy()
        look = sorted_unique(np.concatenate([look, self.last_purged]), lat.size)
        k = neighbourhoods(
            look, lat.pfree, lat.offsets, lat.canon, lat.wrap, self._mark, self._queue
        )
        wake_all(self._queue[:k], n, self.tent, self.head, self.nxt, self.prv, self.queued)
        self.fast[0] = max(int(self.fast[0]), n)
        self.living = True

    def _grow(self, size: int) -> None:
        """A ring of ``size`` buckets (a longer delay than any so far), same queue."""

        cells = np.empty(self.lat.size, dtype=np.int64)
        count = queued_cells(self.head, self.nxt, cells)
        cells = cells[:count]
        keys = self.tent[cells].copy()
        self.head = np.full(size, -1, dtype=np.int64)
        self.tent[cells] = NONE
        self.queued[0] = 0
        for t in np.unique(keys):
            wake_all(
                cells[keys == t], int(t), self.tent, self.head, self.nxt, self.prv, self.queued
            )

    def _live(self, stop: int, ticks: int) -> int:

        queue = (self.tent, self.head, self.nxt, self.prv, self.queued, self.fast)
        done = living_ticks_delayed(
            *self._cost_args(),
            self.rho,
            self.isgoal,
            *queue,
            self._popped,
            self._newv,
            self._later,
            self.tick,
            ticks,
            stop,
        )
        self.tick += done
        if self.queued[0] == 0:  # nothing left to follow and nothing to fire: a plain field
            self.living = False
        return done

    def sta(self) -> np.ndarray:
        starts, run = self.lat.runs()
        args = self._cost_args()
        flat = _sta(self.rho, self.tick, *args, self.sources, self.y, starts, run)
        return flat.reshape(self.lat.shape)
