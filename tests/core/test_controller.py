"""The controller's pieces: MAXNET, the spurious-maximum count, the compiled ascent, ties."""

import math

import numpy as np
import pytest
from coresupport import grids, nd_cases
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import (
    check_periodic,
    count_spurious_maxima,
    exact_distance,
    maxnet_winner,
    metric_kernel,
    plan,
)

# the compiled ascent checked against the Python controller it implements (Eq. 7)
from neurofield.core._ascent_fast import ascend_compiled
from neurofield.core._controller import ascend
from neurofield.core._lattice import Lattice
from neurofield.core._metrics import move_costs


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-50, 50), min_size=1, max_size=9))
def test_maxnet_finds_the_first_largest_score(scores):
    scores = np.array(scores)
    best = scores.max()
    # MAXNET resolves any gap; a gap below rounding can only merge ties
    if np.sum(scores >= best - 1e-9) == np.sum(scores == best):
        assert maxnet_winner(scores) == int(np.argmax(scores))


def test_maxnet_breaks_exact_ties_towards_the_first():
    assert maxnet_winner(np.array([1.0, 3.0, 3.0, 2.0])) == 1
    assert maxnet_winner(np.array([5.0])) == 0


def test_spurious_maxima_on_a_small_lta_exactly():
    free = np.ones((3, 3), dtype=bool)
    lta = np.array([[5.0, 4.0, 3.0], [4.0, 4.0, 2.0], [3.0, 2.0, 2.5]])
    # every non-goal cell has a larger neighbour: (2, 2) = 2.5 sees (1, 1) = 4
    assert count_spurious_maxima(lta, free, (0, 0)) == 0
    lta[1, 1] = 1.0
    assert count_spurious_maxima(lta, free, (0, 0)) == 1  # (2, 2): 2.5 >= 2, 2, 1
    reached = np.ones((3, 3), dtype=bool)
    reached[2, 2] = False
    assert count_spurious_maxima(lta, free, (0, 0), reached=reached) == 0


def test_obstacles_do_not_count_as_neighbours_and_corners_follow_the_rule():
    free = np.array([[True, False], [False, True]])
    lta = np.array([[2.0, 0.0], [0.0, 1.0]])
    assert count_spurious_maxima(lta, free, (0, 0), corner_cutting=True) == 0
    assert count_spurious_maxima(lta, free, (0, 0), corner_cutting=False) == 1


def test_spurious_maxima_see_across_the_seam_and_in_3d():
    lta = np.array([5.0, 4.0, 3.0, 2.0, 4.5])
    free = np.ones(5, dtype=bool)
    assert count_spurious_maxima(lta, free, (0,)) == 1  # (4,) is a maximum on a line
    assert count_spurious_maxima(lta, free, (0,), periodic=True) == 0  # not on a ring
    cube = np.ones((3, 3, 3), dtype=bool)
    w = -exact_distance(cube, (0, 0, 0))
    assert count_spurious_maxima(w, cube, (0, 0, 0)) == 0
    w[2, 2, 2] = 0.5
    assert count_spurious_maxima(w, cube, (0, 0, 0)) == 1


def _compare(free, periodic, goal, start, metric, corner_cutting, noise, seed):
    kernel = metric_kernel(metric, free.ndim)
    w = -exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting, periodic=periodic)
    if noise is not None:  # a noisy LTA makes spurious maxima and waits
        w = w + np.random.default_rng(seed).uniform(-(2.0**-noise), 2.0**-noise, w.shape)
    if not np.isfinite(w[start]):
        return
    costs = move_costs(kernel)
    flags = check_periodic(periodic, free.shape)
    ref = ascend(w, free, [goal], start, costs, corner_cutting, flags, rng=None, max_steps=300)
    lat = Lattice(free, flags, corner_cutting)
    path, cost, status, steps = ascend_compiled(lat.pad(w, -np.inf), lat, [goal], start, costs, 300)
    assert [tuple(p) for p in path.tolist()] == ref.path
    assert (cost, status, steps) == (ref.cost, ref.status, ref.steps)


@settings(max_examples=40, deadline=None)
@given(
    grid=grids(cells=2),
    metric=st.sampled_from(["chebyshev", "octile", "diagonal", "manhattan"]),
    corner_cutting=st.booleans(),
    noise=st.sampled_from([None, 0.0, 2.0]),
    seed=st.integers(0, 10_000),
)
def test_compiled_argmax_ascent_equals_the_python_controller(
    grid, metric, corner_cutting, noise, seed
):
    free, goal, start = grid
    _compare(free, False, goal, start, metric, corner_cutting, noise, seed)


@settings(max_examples=40, deadline=None)
@given(
    case=nd_cases(cells=2),
    metric=st.sampled_from(["chebyshev", "octile", "diagonal", "manhattan"]),
    corner_cutting=st.booleans(),
    noise=st.sampled_from([None, 0.0, 2.0]),
    seed=st.integers(0, 10_000),
)
def test_compiled_argmax_ascent_equals_the_python_controller_in_n_d_and_on_tori(
    case, metric, corner_cutting, noise, seed
):
    free, periodic, goal, start = case
    _compare(free, periodic, goal, start, metric, corner_cutting, noise, seed)


# -- ties (issue 10 item 15): equally short moves go toward the straight line ------------


def test_an_open_map_chebyshev_path_runs_straight_to_the_goal_not_along_the_edge():
    free = np.ones((12, 12), dtype=bool)
    # a diagonal first (it brings the robot nearest the goal), then straight on: not the
    # old dog-leg that took the first move in neighbour order ((-1, -1), up to the edge)
    r = plan(free, (6, 0), (6, 11))
    assert r.path.tolist() == [[6, c] for c in range(12)]
    r = plan(free, (0, 0), (11, 4))
    assert r.path.tolist() == [[i, i] for i in range(5)] + [[i, 4] for i in range(5, 12)]
    r = plan(free, (10, 1), (2, 9))
    assert r.path.tolist() == [[10 - i, 1 + i] for i in range(9)]


@pytest.mark.parametrize("engine", ["exact", "field", "relaxation"])
def test_the_tie_rule_is_the_same_on_every_engine_and_controller(engine):
    free = np.ones((9, 15), dtype=bool)
    free[2:7, 7] = False
    want = plan(free, (4, 0), (4, 14)).path.tolist()
    assert plan(free, (4, 0), (4, 14), engine=engine).path.tolist() == want
    assert plan(free, (4, 0), (4, 14), engine=engine, selection="maxnet").path.tolist() == want
    # straight-line distance decides among the optimal moves around the wall
    assert want[:3] == [[4, 0], [4, 1], [4, 2]] and len(want) == 15


def test_ties_wrap_around_a_periodic_axis():
    free = np.ones((5, 10), dtype=bool)
    r = plan(free, (2, 8), (2, 1), periodic=(False, True))
    assert r.path.tolist() == [[2, 8], [2, 9], [2, 0], [2, 1]]


def test_equal_straight_line_distances_go_to_the_move_repeated():
    # at (1, 2), with the pillar (2, 2) straight ahead, (2, 1) and (2, 3) are equally short
    # and equally near the goal (4, 2); the robot came in with the move (1, 1) and keeps it
    # (fewest turns) instead of taking the first in neighbour order, (1, -1)
    free = np.ones((5, 5), dtype=bool)
    free[2, 2] = False
    r = plan(free, (0, 1), (4, 2))
    assert r.path.tolist() == [[0, 1], [1, 2], [2, 3], [3, 2], [4, 2]]
    # without a move to repeat, the neighbour order decides: (-1, 1) before (1, 1)
    free = np.ones((3, 5), dtype=bool)
    free[1, 2] = False
    r = plan(free, (1, 0), (1, 4))
    assert r.path.tolist() == [[1, 0], [1, 1], [0, 2], [1, 3], [1, 4]]
    assert math.isclose(r.cost, 4)
