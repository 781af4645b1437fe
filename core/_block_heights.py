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


def dilate(mask: np.ndarray, steps: int, periodic: tuple[bool, bool]) -> np.ndarray:
    """bool ``mask`` grown by ``steps`` blocks in the 8 directions (Chebyshev), wrapping
    round the periodic axes."""
    out = mask.copy()
    for axis in (0, 1):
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


class BlockHeights:
    """The smallest reached ``rho`` of each ``factor`` x ``factor`` block of a 2-D
    ``BinaryState`` (unit delays), kept in step with it (see the module docstring)."""

    def __init__(self, state, factor: int) -> None:
        h, w = state.lat.shape
        self.factor = int(factor)
        self.minimum = np.full((-(-h // factor), -(-w // factor)), NONE, dtype=np.int64)
        self.read = 0  # order[:read] is folded in (the plain wave)
        self.edited = False  # rho has changed behind the wave: follow the dirty lists
        self.stale = np.ones(self.minimum.shape, dtype=bool)  # blocks to recompute
        self.near = np.zeros(self.minimum.shape, dtype=bool)  # blocks of the last dirty list
        self.near_tick = state.tick
        self.lat = state.lat  # an edit replaces it: one not noted here is read in full
        if state.edited:
            self.edited = True
        else:  # a plain wave: fold its order from the start instead of reading rho
            self.stale[:] = False

    def _pw(self, state) -> int:
        return int(state.lat.pshape[1])

    def _grow_stale(self, state) -> None:
        """Mark the blocks any tick since ``near_tick`` may have changed."""
        ticks = state.tick - self.near_tick
        if ticks > 0 and self.near.any():
            steps = math.ceil((ticks - 1) / self.factor)
            self.stale |= dilate(self.near, steps, state.lat.periodic)

    def _take_near(self, state) -> None:
        self.near[:] = False
        if state.living:
            _mark_cells(state._dirty, state.ndirty, self._pw(state), self.factor, self.near)
        self.near_tick = state.tick

    def note_edit(self, state, changed: np.ndarray) -> None:
        """``state`` was just edited: ``changed`` holds the cells whose map changed (the
        others it touched are on its dirty list)."""
        pw = self._pw(state)
        if not self.edited:  # the wave up to the edit (cells it changed are marked below)
            end = int(state.span[1])
            self.read = _fold_order(
                state.rho, state.order, self.read, end, pw, self.factor, self.minimum
            )
            self.edited = True
        self._grow_stale(state)
        changed = np.ascontiguousarray(changed, dtype=np.int64)
        _mark_cells(changed, changed.size, pw, self.factor, self.stale)
        self._take_near(state)
        self.stale |= self.near
        self.lat = state.lat

    def heights(self, state) -> np.ndarray:
        """float64 (Hd, Wd): the largest LTA of each block at ``state``'s tick."""
        if state.lat is not self.lat:  # an edit that was not noted: read everything
            self.edited, self.lat = True, state.lat
            self.stale[:] = True
        if not self.edited:
            self.read = _fold_order(
                state.rho,
                state.order,
                self.read,
                int(state.span[1]),
                self._pw(state),
                self.factor,
                self.minimum,
            )
        else:
            self._grow_stale(state)
            if self.stale.any():
                starts, run = state.lat.runs()
                _recompute(state.rho, starts, run, self.factor, self.stale, self.minimum)
                self.stale[:] = False
            self._take_near(state)
        n = state.tick
        m = self.minimum
        return np.where(m < n, n - np.minimum(m, n), 0).astype(np.float64)
