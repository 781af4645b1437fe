"""The controller's pieces: MAXNET and the spurious-maximum count."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from core import count_spurious_maxima, maxnet_winner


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
