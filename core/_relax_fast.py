"""Compiled Eq. 6 relaxation: the same synchronous sweeps, visiting only cells that can change.

A cell can change in sweep t + 1 only if a neighbour it hears changed in sweep t (else it
already holds the max over the same values), so each sweep updates just the neighbours of
the last sweep's changes, reading the previous sweep's values (synchronous).  Values and
sweep counts equal ``relaxation_fixpoint``'s numpy reference exactly (max is exact).
"""

from __future__ import annotations

import numba
import numpy as np

from ._metrics import MOVE_ARRAY


@numba.njit(cache=True, nogil=True)
def _hears(free, kr, kc, i, corner_cutting):
    """Whether cell k hears k + MOVES[i] (both free, on the grid, corner rule)."""
    h, w = free.shape
    dr = MOVE_ARRAY[i, 0]
    dc = MOVE_ARRAY[i, 1]
    mr = kr + dr
    mc = kc + dc
    if mr < 0 or mr >= h or mc < 0 or mc >= w or not free[mr, mc] or not free[kr, kc]:
        return False
    return corner_cutting or dr == 0 or dc == 0 or (free[mr, kc] and free[kr, mc])


@numba.njit(cache=True, nogil=True)
def relax_sweeps(free, goal_r, goal_c, costs, corner_cutting):
    """Returns ``(w, sweeps)`` like the numpy reference (w = -cost, -inf unreachable)."""
    h, w = free.shape
    n = h * w
    val = np.full((h, w), -np.inf)
    val[goal_r, goal_c] = 0.0
    changed = np.empty(n, dtype=np.int64)
    changed[0] = goal_r * w + goal_c
    n_changed = 1
    cand = np.empty(n, dtype=np.int64)
    new_vals = np.empty(n)
    stamp = np.zeros(n, dtype=np.int64)
    sweeps = 0
    while n_changed > 0:
        sweep = sweeps + 1
        n_cand = 0
        for j in range(n_changed):
            m = changed[j]
            mr = m // w
            mc = m - mr * w
            for i in range(8):
                if not np.isfinite(costs[i]):
                    continue
                kr = mr - MOVE_ARRAY[i, 0]
                kc = mc - MOVE_ARRAY[i, 1]
                if kr < 0 or kr >= h or kc < 0 or kc >= w:
                    continue
                k = kr * w + kc
                if stamp[k] == sweep or (kr == goal_r and kc == goal_c):
                    continue
                if not _hears(free, kr, kc, i, corner_cutting):
                    continue
                stamp[k] = sweep
                cand[n_cand] = k
                n_cand += 1
        n_new = 0
        for j in range(n_cand):
            k = cand[j]
            kr = k // w
            kc = k - kr * w
            best = val[kr, kc]
            for i in range(8):
                if np.isfinite(costs[i]) and _hears(free, kr, kc, i, corner_cutting):
                    v = val[kr + MOVE_ARRAY[i, 0], kc + MOVE_ARRAY[i, 1]] - costs[i]
                    if v > best:
                        best = v
            new_vals[j] = best
        for j in range(n_cand):
            k = cand[j]
            kr = k // w
            kc = k - kr * w
            if new_vals[j] > val[kr, kc]:
                val[kr, kc] = new_vals[j]
                changed[n_new] = k
                n_new += 1
        n_changed = n_new
        if n_new > 0:
            sweeps += 1
    return val, sweeps
