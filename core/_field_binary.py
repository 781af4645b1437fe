"""Fast path of Eq. 4-5, exact when every reached neuron keeps period 2 and there is no STA
noise (``NeuralField`` checks ``A`` against the bound of ``docs/inhibition_nd.md``).

Why it is exact: with ``A >= K + 2y`` (``K = 3**ndim - 1``) a neuron that turns on always
turns off on the next tick, landing on ``x = 0``; so an inactive neuron has ``x = 0`` and
turns on iff it is a goal or hears an active neighbour, with ``x = y [goal] + (coupled
neighbours active last tick)``.  By induction on the tick ``n`` a neuron is then active iff
it was first active at ``rho + 1 <= n`` with ``n - 1 - rho`` even, ``rho`` its coupled hop
distance from the goal:

* a neuron active at ``n`` turns off at ``n + 1``;
* a reached neuron off at ``n`` hears its neighbour one hop closer to the goal (active at
  ``n`` by parity) or is the goal, so it turns on: every reached neuron toggles every tick;
* an unreached neuron hears an active neighbour only from the wavefront (the neurons
  first active at ``n``: any other active neighbour would be two hops closer).

So the only work per tick is the wavefront: its unreached coupled neighbours get
``rho = n``, the rest of the field follows its period-2 rule and is never touched.  The
state is ``rho`` of the reached cells (-1 = never active, -2 = blocked) on the padded flat
layout of
:class:`~core._lattice.Lattice`, plus the activation order (the wavefront is its tail);
``active``/``sta``/``lta`` come from the closed forms when read.  Once the wavefront dies
out nothing but the parity changes, so ``run_until`` jumps straight to the answer.  Tests
check every tick against ``reference_step`` in 1-D to 4-D and on tori.
"""

from __future__ import annotations

import numba
import numpy as np

from ._closed_form import closed_form_active, closed_form_lta
from ._exact import _sides_free
from ._field_living import living_ticks, neighbourhoods, purge
from ._lattice import Lattice


@numba.njit(cache=True, nogil=True)
def _advance(pfree, canon, wrap, off, side_start, side_off, rho, order, span, sources, tick):
    """One tick from ``tick`` to ``tick + 1``: the wavefront ``order[span[0]:span[1]]`` (the
    neurons first active at ``tick``) lights its unreached coupled neighbours."""
    lo = span[0]
    hi = span[1]
    end = hi
    if tick == 0:  # the disturbance: the goals are the first neurons to turn on
        for g in sources:
            if rho[g] == -1:
                rho[g] = 0
                order[end] = g
                end += 1
    nm = off.size
    corner = side_off.size > 0  # corner rule on (no corner cutting)
    for i in range(lo, hi):
        v = order[i]
        for j in range(nm):
            u = v + off[j]
            if wrap:
                u = canon[u]
            if rho[u] != -1:  # reached, or blocked (-2)
                continue
            # without corner cutting the cells on the way must be free (the rule is symmetric)
            if corner and not _sides_free(pfree, v, 1, j, side_start, side_off):
                continue
            rho[u] = tick  # first active at tick + 1
            order[end] = u
            end += 1
    span[0] = hi
    span[1] = end


@numba.njit(cache=True, nogil=True)
def _run(
    pfree, canon, wrap, off, side_start, side_off, rho, order, span, sources, tick, ticks, stop
):
    """Tick up to ``ticks`` times from ``tick``, stopping once padded cell ``stop`` is
    active (``stop < 0``: never).  Returns the ticks done."""
    for t in range(ticks):
        n = tick + t
        if n > 0 and span[0] == span[1]:
            # no wavefront: from now on every neuron just keeps its period-2 rhythm
            if stop < 0 or rho[stop] < 0:
                return ticks
            m = n + 1 if (n - rho[stop]) % 2 == 0 else n + 2
            return min(m - tick, ticks)
        _advance(pfree, canon, wrap, off, side_start, side_off, rho, order, span, sources, n)
        if stop >= 0:
            s = rho[stop]
            if s >= 0 and (n - s) % 2 == 0:  # active at n + 1
                return t + 1
    return ticks


@numba.njit(cache=True, nogil=True)
def _sta(rho, tick, pfree, canon, wrap, off, side_start, side_off, sources, y, starts, run):
    """``x = y [goal] + (coupled neighbours active last tick)`` on active cells, else 0,
    for the real cells in C order (the lattice's interior runs)."""
    out = np.zeros(starts.size * run)
    nm = off.size
    corner = side_off.size > 0
    k = -1
    for first in starts:
        for p in range(first, first + run):
            k += 1
            r = rho[p]
            if r < 0 or r >= tick or (tick - 1 - r) % 2 != 0:
                continue
            s = 0.0
            for j in range(nm):
                q = p + off[j]
                if wrap:
                    q = canon[q]
                rq = rho[q]
                if rq < 0 or rq >= tick - 1 or (tick - 2 - rq) % 2 != 0:
                    continue
                if corner and not _sides_free(pfree, p, 1, j, side_start, side_off):
                    continue
                s += 1.0
            goal = False
            for g in sources:
                if g == p:
                    goal = True
            out[k] = (y if goal else 0.0) + s
    return out


@numba.njit(cache=True, nogil=True)
def _pack_reached(rho, order, k, end, n, pshape, planes, counts):
    """Set the bits of ``order[k:]``'s cells with ``rho < n`` in the plane of their parity
    (``planes[rho & 1]``: packbits, little bit order, of the real cells in C order); returns
    the new ``k``.  ``order`` is sorted by ``rho``, so the cells to add are a prefix."""
    ndim = pshape.size
    while k < end:
        p = order[k]
        r = rho[p]
        if r >= n:
            break
        # padded flat index -> real flat index (every axis shifted by the padding ring)
        q = p
        real = 0
        scale = 1
        for a in range(ndim - 1, -1, -1):
            side = pshape[a]
            real += (q % side - 1) * scale
            q //= side
            scale *= side - 2
        planes[r & 1, real >> 3] |= np.uint8(1 << (real & 7))
        counts[r & 1] += 1
        k += 1
    return k


@numba.njit(cache=True, nogil=True)
def add_toggles_and_noise(lta, rho, lam, noise):
    """``lta = (lta + |f(after) - f(before)|) + lam * noise`` per cell, in place, just after
    a tick: the float operations of ``reference_step``'s Eq. 5 with state noise, in the
    same order.  Every reached neuron toggles on every tick."""
    for i in range(lta.size):
        lta[i] = (lta[i] + (1.0 if rho[i] >= 0 else 0.0)) + lam[i] * noise[i]


def sorted_unique(cells: np.ndarray, size: int) -> np.ndarray:
    """The distinct indices among ``cells`` (each in ``[0, size)``), sorted, as int64: what
    ``np.unique`` gives, by marking them in one array. ``np.unique`` hashes, and on the
    million cells of a big paint it held the GIL for seconds (the server's other requests,
    ``/api/health`` included, waited); marking takes milliseconds."""
    mark = np.zeros(size, dtype=np.bool_)
    mark[cells] = True
    return np.flatnonzero(mark).astype(np.int64)


class BinaryState:
    """Wavefront field state for :class:`NeuralField` (see the module docstring)."""

    #: conduction delays longer than one tick (the bucket queue of ``core._field_cost``)
    delays = False

    def __init__(self, lat: Lattice, goals, disturbance):
        # the lattice is built here from the field's arrays, never borrowed with a bound
        # method of the field: a field must be freed as soon as it is dropped (no cycle)
        self.lat = lat
        self.sources = lat.indices(goals)
        self.y = float(disturbance)
        # -1 = not reached yet, -2 = blocked (obstacles and ghosts off a non-periodic edge):
        # one load tells the wavefront whether a neighbour is still to light
        self.rho = np.full(lat.size, -2, dtype=np.int32)
        self.rho[lat.pfree] = -1
        self.order = np.empty(lat.n_free, dtype=np.int32 if lat.size < 2**31 else np.int64)
        self.span = np.zeros(2, dtype=np.int64)  # the wavefront: order[span[0]:span[1]]
        self.tick = 0
        # after an edit (core._field_living): the cells whose rules may fire next tick, and
        # the ticks since the last reset or decrease
        self.living = False
        self._dirty = None
        self.ndirty = 0
        self.calm = 0
        self.purged = 0  # neurons the last edit re-initialised
        self.isgoal = np.zeros(lat.size, dtype=np.bool_)
        self.isgoal[self.sources] = True
        self._planes = None  # active_packed's parity planes, built on first use
        self._counts = None
        self._packed = 0
        self.edited = False  # an edit changes rho anywhere: the planes no longer apply
        self._heights = {}  # lta_block_max's block minima by factor (core._block_heights)
        self._edited_planes = None  # active_packed's planes after an edit (2-D)

    def _args(self):
        lat = self.lat
        return lat.pfree, lat.canon, lat.wrap, lat.offsets, lat.side_start, lat.side_offsets

    def run_until(self, stop: int, ticks: int) -> int:
        """Tick until padded cell ``stop`` is active (-1: never), at most ``ticks`` times."""
        total = 0
        if self.living:
            total = self._live(stop, ticks)
            if self.living or total == ticks or (stop >= 0 and self.is_active(stop)):
                return total
        done = _run(
            *self._args(),
            self.rho,
            self.order,
            self.span,
            self.sources,
            self.tick,
            ticks - total,
            stop,
        )
        self.tick += done
        return total + done

    # -- edits (core._field_living) ------------------------------------------------------
    @property
    def settled(self) -> bool:
        """Whether the field is the exact field of its map again (no edit being followed)."""
        return not self.living or self.calm >= 1

    @property
    def quiet(self) -> bool:
        """No edit being followed and no wavefront left (once the wave has started)."""
        return not self.living and self.span[0] == self.span[1]

    def edit(self, lat: Lattice, goals) -> None:
        """Take the new map ``lat`` (same shape) and goals; the two rules of
        ``core._field_living`` follow the change from the next tick on."""

        self.edited = True  # rho changes behind the wave: active_packed reads the grid
        self._planes = None
        if self.living:  # still following an earlier edit: go on with its cells too
            pending = self._dirty[: self.ndirty].copy()
        else:  # the wavefront (empty once the wave is over)
            pending = self.order[self.span[0] : self.span[1]].astype(np.int64)
        old = self.lat
        # the real cells whose map changed (a periodic axis's ghosts change with their cell;
        # one flat compare, no index array of the padded grid: 66 ms at 4096 x 4096)
        changed = np.flatnonzero(old.pfree != lat.pfree)
        if lat.wrap:
            changed = changed[lat.canon[changed] == changed]
        self.rho[changed] = np.where(lat.pfree[changed], -1, -2).astype(self.rho.dtype)
        sources = lat.indices(goals)
        self.isgoal[self.sources] = False
        self.isgoal[sources] = True
        self.rho[sources] = 0
        if self._dirty is None:  # 17 bytes a cell, from the first edit on
            index = np.int32 if lat.size < 2**31 else np.int64
            self._dirty = np.empty(lat.size, dtype=index)
            self._scratch = np.empty(lat.size, dtype=index)
            self._new = np.empty(lat.size, dtype=index)
            self._mark = np.zeros(lat.size, dtype=np.bool_)
            self._queue = np.empty(lat.size, dtype=index)
        edited = sorted_unique(np.concatenate([changed, self.sources, sources]), lat.size)
        n = neighbourhoods(
            edited, lat.pfree, lat.offsets, lat.canon, lat.wrap, self._mark, self._dirty
        )
        args = (lat.pfree, lat.canon, lat.wrap, lat.offsets, lat.side_start, lat.side_offsets)
        # the cells an earlier edit is still refilling may have lost their support to a
        # neighbour that fell last tick (they fall next tick): rule 1 looks at them too
        seeds = np.concatenate([self._dirty[:n], pending]).astype(self._dirty.dtype)
        self.purged = purge(*args, self.rho, self.isgoal, seeds, self._queue, self._mark, self._new)
        self.last_purged = self._new[: self.purged].copy()
        seeds = [edited, self.last_purged, pending]
        self.lat = lat
        self.sources = sources
        cells = sorted_unique(np.concatenate(seeds), lat.size)
        self.ndirty = neighbourhoods(
            cells, lat.pfree, lat.offsets, lat.canon, lat.wrap, self._mark, self._dirty
        )
        self.living = True
        self.calm = 0
        for tracker in (*self._heights.values(), self._edited_planes):
            if tracker is not None:
                tracker.note_edit(self, changed)

    def _live(self, stop: int, ticks: int) -> int:

        done, self.ndirty, calm = living_ticks(
            *self._args(),
            self.rho,
            self.isgoal,
            self._dirty,
            self.ndirty,
            self._scratch,
            self._new,
            self._mark,
            self.tick,
            ticks,
            stop,
        )
        self.tick += done
        self.calm = calm if calm < done else self.calm + calm
        if self.ndirty == 0:  # nothing left to follow: the wave is over too
            self.living = False
            self.span[:] = 0
        return done

    def step(self):
        self.run_until(-1, 1)

    def step_with_lta_noise(self, lta, lam, noise):
        """One tick, then Eq. 5 with state noise on the float ``lta`` (in place)."""
        self.step()
        flat = [a.reshape(-1) for a in (lta, self.rho_grid(), lam, noise)]
        add_toggles_and_noise(*flat)

    def is_active(self, p: int) -> bool:
        r = int(self.rho[p])
        return 0 <= r < self.tick and (self.tick - 1 - r) % 2 == 0

    def rho_grid(self) -> np.ndarray:
        """``rho`` of the real cells (int32 of the grid's shape, < 0 = not reached)."""
        return self.lat.unpad(self.rho)

    def active(self) -> np.ndarray:
        return closed_form_active(self.rho, self.tick, self.lat)

    def active_packed(self) -> tuple[np.ndarray, int]:
        """``(np.packbits(active.ravel(), bitorder="little"), active count)`` without
        reading the grid: a neuron is active at ``n`` iff ``rho < n`` and ``rho`` has the
        parity of ``n - 1``, so two packed planes (reached cells of even and of odd ``rho``)
        take each cell once, when the wave reaches it, and a frame is a copy of one.  After
        an :meth:`edit` values change behind the wave: a 2-D field repacks the blocks the
        edit and the ticks since can have changed (``core._block_heights``), others pack
        the closed form."""
        if self.edited and self.lat.ndim == 2:  # repacked where the edit can reach only
            if self._edited_planes is None:
                from ._block_heights import EditedPlanes

                self._edited_planes = EditedPlanes(self)
            return self._edited_planes.packed(self)
        if self.edited:
            active = self.active()
            bits = np.packbits(active.ravel(), bitorder="little")
            return bits, int(np.count_nonzero(active))
        if self._planes is None:
            cells = int(np.prod(self.lat.shape))
            self._planes = np.zeros((2, (cells + 7) // 8), dtype=np.uint8)
            self._counts = np.zeros(2, dtype=np.int64)
            self._packed = 0
        n = self.tick
        self._packed = _pack_reached(
            self.rho,
            self.order,
            self._packed,
            int(self.span[1]),
            n,
            self.lat.pshape_array,
            self._planes,
            self._counts,
        )
        if n == 0:
            return np.zeros_like(self._planes[0]), 0
        parity = (n - 1) & 1
        return self._planes[parity].copy(), int(self._counts[parity])

    def reached(self) -> np.ndarray:
        return self.rho_grid() >= 0

    def lta(self) -> np.ndarray:
        return closed_form_lta(self.rho, self.tick, self.lat)

    def lta_block_max(self, factor: int) -> np.ndarray:
        """The largest LTA of each block (2-D): kept up to date from what changed since
        the last read (``core._block_heights``)."""
        heights = self._heights.get(factor)
        if heights is None:
            from ._block_heights import BlockHeights

            heights = self._heights[factor] = BlockHeights(self, factor)
        return heights.heights(self)

    def lta_padded(self) -> np.ndarray:
        """The LTA on the padded flat layout (ghost values meaningless)."""
        return closed_form_lta(self.rho, self.tick)

    def sta(self) -> np.ndarray:
        starts, run = self.lat.runs()
        flat = _sta(self.rho, self.tick, *self._args(), self.sources, self.y, starts, run)
        return flat.reshape(self.lat.shape)
