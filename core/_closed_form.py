"""The field's theorem in closed form (docs/design.md §1.3): after ``n`` ticks from rest, with
``rho`` the coupled hop distance from the goal (``< 0`` = never reached),

* LTA ``w = max(0, n - rho)`` (0 where unreached);
* the neuron is active iff ``rho < n`` and ``n - 1 - rho`` is even.

The exact engine reads its LTA here, and the binary field (whose state *is* ``rho`` of the
cells the wave has reached) reads ``lta`` and ``active`` here: one function per fact.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def _lta_flat(rho, n, out):
    for i in range(rho.size):
        r = rho[i]
        out[i] = n - r if 0 <= r < n else 0.0


@numba.njit(cache=True, nogil=True)
def _lta_runs(rho, n, starts, run, out):
    for q in range(starts.size):
        first = starts[q]
        base = q * run
        for i in range(run):
            r = rho[first + i]
            out[base + i] = n - r if 0 <= r < n else 0.0


@numba.njit(cache=True, nogil=True)
def _active_runs(rho, n, starts, run, out):
    for q in range(starts.size):
        first = starts[q]
        base = q * run
        for i in range(run):
            r = rho[first + i]
            out[base + i] = 0 <= r < n and (n - 1 - r) % 2 == 0


@numba.njit(cache=True, nogil=True)
def _block_max_lta_runs(rho, n, starts, run, factor, out):
    """``out[i, j] = max(out[i, j], n - rho)`` over the reached cells (``0 <= rho < n``) of
    each ``factor`` x ``factor`` block; 2-D: run ``q`` is row ``q``."""
    for q in range(starts.size):
        first = starts[q]
        i = q // factor
        for c in range(run):
            r = rho[first + c]
            if 0 <= r < n:
                v = n - r
                j = c // factor
                if v > out[i, j]:
                    out[i, j] = v


def closed_form_block_max_lta(rho: np.ndarray, n: int, lat, factor: int) -> np.ndarray:
    """float64 (ceil(H / factor), ceil(W / factor)): the largest closed-form LTA
    ``max(0, n - rho)`` in each block of a 2-D padded flat ``rho`` (its lattice ``lat``),
    in one pass over ``rho`` without an LTA array."""
    h, w = lat.shape
    out = np.zeros((-(-h // factor), -(-w // factor)))
    starts, run = lat.runs()
    _block_max_lta_runs(rho, int(n), starts, run, int(factor), out)
    return out


def _runs(rho, lat):
    """``(flat rho, run starts, run length, output shape)``: a padded flat ``rho`` is read
    in its lattice's interior runs; anything else whole."""
    if lat is None:
        rho = np.ascontiguousarray(rho)
        return rho.reshape(-1), np.zeros(1, dtype=np.int64), rho.size, rho.shape
    starts, run = lat.runs()
    return rho, starts, run, lat.shape


def closed_form_lta(rho: np.ndarray, n: int, lat=None) -> np.ndarray:
    """``max(0, n - rho)`` where ``rho >= 0``, else 0 (float64, ``rho``'s shape; with a
    lattice, ``rho`` is flat padded and the result has the grid's shape).

    >>> closed_form_lta(np.array([0, 1, 2, -1]), 2).tolist()
    [2.0, 1.0, 0.0, 0.0]
    """
    if lat is None:  # one flat pass (it vectorises)
        rho = np.ascontiguousarray(rho)
        out = np.empty(rho.shape)
        _lta_flat(rho.reshape(-1), int(n), out.reshape(-1))
        return out
    starts, run = lat.runs()
    out = np.empty(lat.shape)
    _lta_runs(rho, int(n), starts, run, out.reshape(-1))
    return out


def closed_form_active(rho: np.ndarray, n: int, lat=None) -> np.ndarray:
    """Whether each neuron is active after ``n`` ticks (bool; shapes as
    :func:`closed_form_lta`).

    >>> closed_form_active(np.array([0, 1, 2, -1]), 3).tolist()
    [True, False, True, False]
    """
    flat, starts, run, shape = _runs(rho, lat)
    out = np.empty(shape, dtype=bool)
    _active_runs(flat, int(n), starts, run, out.reshape(-1))
    return out
