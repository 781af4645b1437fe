"""Compiled noise-free argmax ascent: the same rule as ``_controller.ascend``, step for step.

Used by ``plan`` when there is no selection noise and ``selection="argmax"``; the tests
compare its paths with the Python controller on random maps.
"""

from __future__ import annotations

import numba
import numpy as np

from ._metrics import MOVE_ARRAY

# status codes, in the order of _controller's strings
STATUS = ("reached", "spurious", "stuck", "steps")


@numba.njit(cache=True, nogil=True)
def ascend_argmax(w, free, goal_r, goal_c, start_r, start_c, costs, corner_cutting, max_steps):
    """Returns ``(path (k, 2) int64, cost, status index, steps)``."""
    h, wd = free.shape
    wait_cost = np.inf
    for i in range(8):
        if costs[i] < wait_cost:
            wait_cost = costs[i]
    path = np.empty((min(max_steps + 1, 4096), 2), dtype=np.int64)
    r, c = start_r, start_c
    path[0, 0] = r
    path[0, 1] = c
    n = 1
    total = 0.0
    steps = 0
    while True:
        if r == goal_r and c == goal_c:
            return path[:n].copy(), total, 0, steps
        here = w[r, c]
        best = -np.inf
        best_i = -1
        is_max = True
        any_move = False
        for i in range(8):
            cost = costs[i]
            dr = MOVE_ARRAY[i, 0]
            dc = MOVE_ARRAY[i, 1]
            nr = r + dr
            nc = c + dc
            if not np.isfinite(cost) or nr < 0 or nr >= h or nc < 0 or nc >= wd:
                continue
            if not free[nr, nc]:
                continue
            if dr != 0 and dc != 0 and not corner_cutting and not (free[nr, c] and free[r, nc]):
                continue
            any_move = True
            wm = w[nr, nc]
            if not (here >= wm):
                is_max = False
            s = wm - cost
            if best_i < 0 or s > best:
                best = s
                best_i = i
        if not any_move or is_max:
            return path[:n].copy(), total, 1, steps
        if steps >= max_steps:
            return path[:n].copy(), total, 3, steps
        steps += 1
        if here - wait_cost > best:
            return path[:n].copy(), total, 2, steps
        r += MOVE_ARRAY[best_i, 0]
        c += MOVE_ARRAY[best_i, 1]
        if n == path.shape[0]:
            bigger = np.empty((2 * n, 2), dtype=np.int64)
            bigger[:n] = path
            path = bigger
        path[n, 0] = r
        path[n, 1] = c
        n += 1
        total += costs[best_i]
