"""The controller's pieces: MAXNET, the spurious-maximum count, the compiled ascent."""

import numpy as np
from coresupport import grids
from hypothesis import given, settings
from hypothesis import strategies as st

from core import count_spurious_maxima, exact_distance, maxnet_winner, metric_kernel
from core._ascent_fast import STATUS, ascend_argmax
from core._controller import ascend
from core._metrics import move_costs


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
    kernel = metric_kernel(metric)
    w = -exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
    if noise is not None:  # a noisy LTA makes spurious maxima and waits
        w = w + np.random.default_rng(seed).uniform(-(2.0**-noise), 2.0**-noise, w.shape)
    if not np.isfinite(w[start]):
        return
    ref = ascend(w, free, goal, start, kernel, corner_cutting, rng=None, max_steps=300)
    path, cost, status, steps = ascend_argmax(
        w, free, goal[0], goal[1], start[0], start[1], move_costs(kernel), corner_cutting, 300
    )
    assert [tuple(p) for p in path.tolist()] == ref.path
    assert (cost, STATUS[status], steps) == (ref.cost, ref.status, ref.steps)
