"""The largest LTA of each block of a 2-D wavefront field, kept up to date instead of
recomputed (``NeuralField.lta_block_max`` on the unit-delay fast path).

By the closed form (``core._closed_form``) a reached neuron reads ``w = n - rho`` after
``n`` ticks, so a block's largest LTA is ``n - m`` with ``m`` the smallest ``rho`` of its
reached cells (0 if none is below ``n``).  ``m`` changes only where something happens to
``rho``, so a read costs one pass over the blocks plus what changed since the last read:

* the plain wave sets each cell's ``rho`` once, in the activation order, so the cells
  to fold in are the tail of ``order`` not read yet;
* after an edit (``core._field_living``) ``rho`` changes behind the wave too, but only on
  the cells an edit touched and, on each later tick, on the cells of that tick's ``dirty``
  list -- and a tick's list lies within one Moore step of the previous one.  So the
  blocks to recompute from ``rho`` are those of the cells an edit changed, plus the blocks
  within ``ceil((ticks - 1) / factor)`` blocks of the last ``dirty`` list seen.

A factor x factor block holds ``factor**2`` cells: a 4096 x 4096 field shown in 128 x 128
blocks reads ~16 k block minima per update instead of 16 M cells.  The reference is the
block reduction of :attr:`NeuralField.lta` (tests compare every read against it).
"""

from __future__ import annotations

import math

import numba
import numpy as np

NONE = np.iinfo(np.int64).max  # no reached cell in the block


@numba.njit(cache=True, nogil=True)
def _fold_order(rho, order, k, end, pw, factor, out):
    """``out[block] = min(out[block], rho)`` over the cells ``order[k:end]`` (padded flat
    indices of a 2-D lattice whose padded rows are ``pw`` long) with ``rho >= 0``."""
    for q in range(k, end):
        p = order[q]
        r = rho[p]
        if r < 0:
            continue
        i = (p // pw - 1) // factor
        j = (p % pw - 1) // factor
        if r < out[i, j]:
            out[i, j] = r
    return end


@numba.njit(cache=True, nogil=True)
def _mark_cells(cells, count, pw, factor, mask):
    """Mark the blocks of the padded flat cells ``cells[:count]`` (real cells)."""
    for q in range(count):
        p = cells[q]
        mask[(p // pw - 1) // factor, (p % pw - 1) // factor] = True


@numba.njit(cache=True, nogil=True)
def _recompute(rho, starts, run, factor, mask, out):
    """``out[i, j]`` = the smallest ``rho >= 0`` of block ``(i, j)`` (``NONE`` if none)
    for every marked block; 2-D: row ``r`` of the grid is the run at ``starts[r]``."""
    hd, wd = mask.shape
    h = starts.size
    for i in range(hd):
        for j in range(wd):
            if not mask[i, j]:
                continue
            best = NONE
            c0 = j * factor
            c1 = min(c0 + factor, run)
            for r in range(i * factor, min((i + 1) * factor, h)):
                first = starts[r]
                for c in range(c0, c1):
                    v = rho[first + c]
                    if 0 <= v < best:
                        best = v
            out[i, j] = best


def dilate(mask: np.ndarray, steps, periodic: tuple[bool, bool]) -> np.ndarray:
    """bool ``mask`` grown by ``steps`` blocks (one number, or one per axis) in the 8
    directions (Chebyshev), wrapping round the periodic axes."""
    out = mask.copy()
    per_axis = (steps, steps) if np.ndim(steps) == 0 else tuple(steps)
    for axis in (0, 1):
        steps = int(per_axis[axis])
        n = out.shape[axis]
        if steps >= n:
            any_ = out.any(axis=axis, keepdims=True)
            out = np.broadcast_to(any_, out.shape).copy()
            continue
        grown = out.copy()
        for s in range(1, steps + 1):
            if periodic[axis]:
                grown |= np.roll(out, s, axis=axis) | np.roll(out, -s, axis=axis)
            elif axis == 0:
                grown[s:] |= out[:-s]
                grown[:-s] |= out[s:]
            else:
                grown[:, s:] |= out[:, :-s]
                grown[:, :-s] |= out[:, s:]
        out = grown
    return out


class ChangedBlocks:
    """Which ``factor`` x ``factor`` blocks of an edited 2-D ``BinaryState`` may hold a
    changed ``rho`` since the last :meth:`take` (see the module docstring)."""

    def __init__(self, state, factor: int) -> None:
        h, w = state.lat.shape
        self.factor = int(factor)
        shape = (-(-h // factor), -(-w // factor))
        self.stale = np.ones(shape, dtype=bool)  # everything, until the first take
        self.near = np.zeros(shape, dtype=bool)  # blocks of the last dirty list
        self.near_tick = state.tick
        self.lat = state.lat  # an edit replaces it: one not noted here is read in full

    def _pw(self, state) -> int:
        return int(state.lat.pshape[1])

    def _grow(self, state) -> None:
        """Mark the blocks any tick since ``near_tick`` may have changed."""
        ticks = state.tick - self.near_tick
        if ticks > 0 and self.near.any():
            steps = math.ceil((ticks - 1) / self.factor)
            # a periodic axis whose length is not a multiple of the factor has a short block
            # at the seam: a walk crosses it in fewer than `factor` cells, so one more block
            # for each time it can pass the seam
            per_axis = []
            for n, blocks, wraps in zip(
                state.lat.shape, self.near.shape, state.lat.periodic, strict=True
            ):
                extra = 1 + steps // max(blocks - 1, 1) if wraps and n % self.factor else 0
                per_axis.append(steps + extra)
            self.stale |= dilate(self.near, per_axis, state.lat.periodic)

    def _take_near(self, state) -> None:
        self.near[:] = False
        if state.living:
            _mark_cells(state._dirty, state.ndirty, self._pw(state), self.factor, self.near)
        self.near_tick = state.tick

    def note_edit(self, state, changed: np.ndarray) -> None:
        """``state`` was just edited: ``changed`` holds the cells whose map changed (the
        others it touched are on its dirty list)."""
        self._grow(state)
        changed = np.ascontiguousarray(changed, dtype=np.int64)
        _mark_cells(changed, changed.size, self._pw(state), self.factor, self.stale)
        self._take_near(state)
        self.stale |= self.near
        self.lat = state.lat

    def take(self, state) -> np.ndarray:
        """bool (Hd, Wd): the blocks to read again now (the caller reads all of them)."""
        if state.lat is not self.lat:
            self.stale[:] = True
            self.lat = state.lat
        self._grow(state)
        self._take_near(state)
        out = self.stale.copy()
        self.stale[:] = False
        return out


class BlockHeights:
    """The smallest reached ``rho`` of each ``factor`` x ``factor`` block of a 2-D
    ``BinaryState`` (unit delays), kept in step with it (see the module docstring)."""

    def __init__(self, state, factor: int) -> None:
        h, w = state.lat.shape
        self.factor = int(factor)
        self.minimum = np.full((-(-h // factor), -(-w // factor)), NONE, dtype=np.int64)
        self.read = 0  # order[:read] is folded in (the plain wave)
        self.lat = state.lat
        # after an edit rho changes behind the wave: recompute the blocks it may touch
        self.changes = ChangedBlocks(state, factor) if state.edited else None

    def note_edit(self, state, changed: np.ndarray) -> None:
        if self.changes is None:  # everything is read again at the next heights()
            self.changes = ChangedBlocks(state, self.factor)
        else:
            self.changes.note_edit(state, changed)

    def heights(self, state) -> np.ndarray:
        """float64 (Hd, Wd): the largest LTA of each block at ``state``'s tick."""
        if self.changes is None and state.lat is not self.lat:  # an edit not noted
            self.changes = ChangedBlocks(state, self.factor)
        if self.changes is None:
            self.read = _fold_order(
                state.rho,
                state.order,
                self.read,
                int(state.span[1]),
                int(state.lat.pshape[1]),
                self.factor,
                self.minimum,
            )
        else:
            stale = self.changes.take(state)
            if stale.any():
                starts, run = state.lat.runs()
                _recompute(state.rho, starts, run, self.factor, stale, self.minimum)
        n = state.tick
        m = self.minimum
        return np.where(m < n, n - np.minimum(m, n), 0).astype(np.float64)


@numba.njit(cache=True, nogil=True)
def _repack(rho, starts, run, factor, mask, planes, counts):
    """The parity planes' bits (``planes[p]``: packbits, little bit order, of the cells
    with ``rho >= 0`` and ``rho & 1 == p``) and their counts, again for every marked
    block; 2-D: row ``r`` is the run at ``starts[r]``."""
    hd, wd = mask.shape
    h = starts.size
    for i in range(hd):
        for j in range(wd):
            if not mask[i, j]:
                continue
            for r in range(i * factor, min((i + 1) * factor, h)):
                first = starts[r]
                for c in range(j * factor, min((j + 1) * factor, run)):
                    v = rho[first + c]
                    k = r * run + c
                    byte = k >> 3
                    bit = np.uint8(1 << (k & 7))
                    for p in range(2):
                        want = v >= 0 and (v & 1) == p
                        have = (planes[p, byte] & bit) != 0
                        if want and not have:
                            planes[p, byte] |= bit
                            counts[p] += 1
                        elif have and not want:
                            planes[p, byte] &= ~bit
                            counts[p] -= 1


class EditedPlanes:
    """``active_packed``'s two parity planes of an edited 2-D ``BinaryState``, repacked
    only on the blocks an edit or the ticks after it may have changed (the plain wave
    packs each cell once, off its activation order, instead)."""

    def __init__(self, state, factor: int = 32) -> None:
        cells = int(np.prod(state.lat.shape))
        self.factor = int(factor)
        self.planes = np.zeros((2, (cells + 7) // 8), dtype=np.uint8)
        self.counts = np.zeros(2, dtype=np.int64)
        self.changes = ChangedBlocks(state, factor)  # all stale: packed in full once

    def note_edit(self, state, changed: np.ndarray) -> None:
        self.changes.note_edit(state, changed)

    def packed(self, state) -> tuple[np.ndarray, int]:
        stale = self.changes.take(state)
        if stale.any():
            starts, run = state.lat.runs()
            _repack(state.rho, starts, run, self.factor, stale, self.planes, self.counts)
        n = state.tick
        if n == 0:
            return np.zeros_like(self.planes[0]), 0
        parity = (n - 1) & 1  # every reached neuron has rho < n after an edit too
        return self.planes[parity].copy(), int(self.counts[parity])
