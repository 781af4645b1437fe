"""The wavefront fast path against the numpy reference on maze-like maps.

Long one-cell corridors make the wave run for many ticks after most of the field already
oscillates, and dead ends make the wavefront die out before the last ``run_until_active``
calls, which then take the "no wavefront" shortcut; every observable is compared with
``implementation="reference"`` at every tick.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from coresupport import hop_distance
from neurofield.core import NeuralField


def maze(rows, cols, seed, braid=0.1):
    """A (2 rows + 1) x (2 cols + 1) depth-first maze with one-cell corridors; ``braid`` of
    the remaining walls between two corridor cells are knocked out (loops and diagonals)."""
    rng = np.random.default_rng(seed)
    free = np.zeros((2 * rows + 1, 2 * cols + 1), dtype=bool)
    seen = np.zeros((rows, cols), dtype=bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    free[1, 1] = True
    while stack:
        r, c = stack[-1]
        nxt = [
            (r + dr, c + dc)
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))
            if 0 <= r + dr < rows and 0 <= c + dc < cols and not seen[r + dr, c + dc]
        ]
        if not nxt:
            stack.pop()
            continue
        nr, nc = nxt[rng.integers(len(nxt))]
        seen[nr, nc] = True
        free[2 * nr + 1, 2 * nc + 1] = True
        free[r + nr + 1, c + nc + 1] = True  # the wall between the two cells
        stack.append((nr, nc))
    walls = np.argwhere(~free[1:-1, 1:-1]) + 1
    knock = walls[rng.random(len(walls)) < braid]
    free[knock[:, 0], knock[:, 1]] = True
    return free


def assert_same(fast, ref):
    assert fast.tick == ref.tick
    np.testing.assert_array_equal(fast.sta, ref.sta)
    np.testing.assert_array_equal(fast.active, ref.active)
    np.testing.assert_array_equal(fast.lta, ref.lta)
    np.testing.assert_array_equal(fast.reached, ref.reached)


@pytest.mark.parametrize("corner_cutting", [True, False])
@pytest.mark.parametrize("seed", [1, 2])
def test_maze_every_tick_equals_reference_through_convergence(seed, corner_cutting):
    free = maze(8, 12, seed)
    goal = (1, 1)
    rho = hop_distance(free, goal, corner_cutting)
    ticks = int(np.max(rho[np.isfinite(rho)])) + 4  # past the last wavefront
    kw = dict(corner_cutting=corner_cutting, disturbance=0.5)
    ref = NeuralField(free, goal, implementation="reference", **kw)
    fast = NeuralField(free, goal, **kw)
    assert fast.implementation == "binary"
    for _ in range(ticks):
        ref.step()
        fast.step()
        assert_same(fast, ref)
        cells = np.argwhere(free)
        for cell in cells[:: max(1, len(cells) // 7)]:
            assert fast.is_active(tuple(cell)) == ref.is_active(tuple(cell))


@pytest.mark.parametrize("corner_cutting", [True, False])
def test_maze_run_until_active_calls_match_stepping_the_reference(corner_cutting):
    free = np.pad(maze(9, 9, 3), ((0, 2), (0, 0)))
    free[3, 3] = True
    free[-1, 4] = True  # a free cell below the maze's outer wall: never reached
    goal = (17, 17)
    rho = hop_distance(free, goal, corner_cutting)
    far = tuple(
        int(v) for v in np.unravel_index(np.argmax(np.where(np.isfinite(rho), rho, -1)), rho.shape)
    )
    near = (17, 16) if free[17, 16] else (16, 17)
    kw = dict(corner_cutting=corner_cutting)
    ref = NeuralField(free, goal, implementation="reference", **kw)
    fast = NeuralField(free, goal, **kw)
    # far first (the wave's last cell), then cells reached long ago: each call after the
    # wavefront died out is answered from the parity; then an unreachable cell for 5 ticks
    calls = [(far, None), (near, None), (near, None), (goal, None), (far, None)]
    calls += [((20, 4), 5), (near, 1), (far, 3)]
    for cell, max_ticks in calls:
        ok = fast.run_until_active(cell, max_ticks=max_ticks)
        ref_ok = ref.run_until_active(cell, max_ticks=max_ticks)
        assert ok == ref_ok
        assert_same(fast, ref)
        assert ok == math.isfinite(rho[cell])
    assert fast.tick > rho[far] + 1  # the later calls ran after the wave had died out
    fast.step()
    ref.step()
    assert_same(fast, ref)


def test_maze_lta_state_noise_matches_reference_for_the_same_seed():
    free = maze(6, 10, 4)
    kw = dict(lta_noise_bits=3, seed=5, corner_cutting=False)
    ref = NeuralField(free, (11, 19), implementation="reference", **kw)
    fast = NeuralField(free, (11, 19), **kw)
    assert fast.implementation == "binary"
    for _ in range(90):
        ref.step()
        fast.step()
        np.testing.assert_array_equal(fast.lta, ref.lta)
        np.testing.assert_array_equal(fast.active, ref.active)
    assert fast.run_until_active((1, 1), max_ticks=20) == ref.run_until_active((1, 1), max_ticks=20)
    assert_same(fast, ref)
