"""core.mapf's distance fields: the batched BFS is the hop distance of an independent BFS,
and the oscillatory neural field's LTA gives the same numbers (``tick - lta``)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core.mapf import distance_fields
from neurofield.core.mapf._fields import field_dtype  # private: its dtype threshold


def manhattan_hops(free, goal) -> np.ndarray:
    """Hop distances over the four axis moves only (-1: blocked or unreachable)."""
    h, w = free.shape
    out = np.full(free.shape, -1, dtype=np.int64)
    out[goal] = 0
    frontier = [goal]
    while frontier:
        nxt = []
        for r, c in frontier:
            for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
                n = (r + dr, c + dc)
                if 0 <= n[0] < h and 0 <= n[1] < w and free[n] and out[n] < 0:
                    out[n] = out[r, c] + 1
                    nxt.append(n)
        frontier = nxt
    return out


@st.composite
def maps_with_goals(draw, max_side=16, max_goals=6):
    shape = (draw(st.integers(1, max_side)), draw(st.integers(1, max_side)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    free = rng.random(shape) >= draw(st.floats(0.0, 0.5))
    k = draw(st.integers(1, max_goals))
    goals = [tuple(int(v) for v in rng.integers(0, shape)) for _ in range(k)]
    for g in goals:
        free[g] = True
    return free, goals


@settings(max_examples=80, deadline=None)
@given(maps_with_goals(max_side=40))
def test_bfs_fields_are_the_hop_distances_to_each_goal(case):
    free, goals = case
    fields = distance_fields(free, goals)
    assert fields.compact.shape == (len(goals), int(free.sum()))
    for i, g in enumerate(goals):
        assert np.array_equal(fields.grid(i), manhattan_hops(free, g))


@settings(max_examples=25, deadline=None)
@given(maps_with_goals(max_side=10, max_goals=3))
def test_the_neural_fields_lta_gives_the_same_distances(case):
    free, goals = case
    exact = distance_fields(free, goals, engine="exact")
    field = distance_fields(free, goals, engine="field")
    assert np.array_equal(field.compact, exact.compact)


def test_the_neural_field_on_a_small_maze_cell_for_cell():
    free = np.array(
        [[c == "." for c in row] for row in ["......", ".####.", "...#..", "##.#.#", "......"]]
    )
    field = distance_fields(free, [(2, 0)], engine="field").grid(0)
    # (2, 4) is 8 moves round the bottom, not 10 round the top
    assert field.tolist() == [
        [2, 3, 4, 5, 6, 7],
        [1, -1, -1, -1, -1, 8],
        [0, 1, 2, -1, 8, 9],
        [-1, -1, 3, -1, 7, -1],
        [6, 5, 4, 5, 6, 7],
    ]
    assert np.array_equal(field, manhattan_hops(free, (2, 0)))


def test_unreachable_cells_carry_the_dtype_maximum_and_memory_is_2_bytes_per_cell():
    free = np.array([[True, False, True]])
    fields = distance_fields(free, [(0, 0), (0, 2), (0, 0)])  # a goal twice is allowed
    assert fields.compact.dtype == np.uint16 and fields.unreachable == 65535
    assert fields.compact.tolist() == [[0, 65535], [65535, 0], [0, 65535]]
    assert fields.nbytes == 3 * 2 * 2
    assert field_dtype(65534) == np.uint16 and field_dtype(65535) == np.uint32


@pytest.mark.parametrize(
    ("goals", "kwargs", "message"),
    [
        ([(0, 1)], {}, r"goals\[0\] \(0, 1\) is on an obstacle"),
        ([(5, 0)], {}, r"goals\[0\] \(5, 0\) is off the 1 x 3 map"),
        ([(0, 0)], {"engine": "relaxation"}, "engine must be one of"),
    ],
)
def test_bad_goals_are_refused(goals, kwargs, message):
    with pytest.raises(ValueError, match=message):
        distance_fields(np.array([[True, False, True]]), goals, **kwargs)
