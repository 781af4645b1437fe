"""Seeded generators: random_map and the paper's setup."""

import numpy as np

from core import exact_distance, paper_setup, random_map


def test_random_map_is_seeded_and_has_the_asked_density():
    a = random_map((200, 300), 0.3, seed=7)
    b = random_map((200, 300), 0.3, seed=7)
    assert a.dtype == bool and a.shape == (200, 300)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, random_map((200, 300), 0.3, seed=8))
    assert abs((~a).mean() - 0.3) < 0.01


def test_random_map_keeps_the_asked_cells_free():
    free = random_map((5, 5), 1.0, seed=0, keep_free=[(0, 0), (4, 4)])
    assert free.sum() == 2 and free[0, 0] and free[4, 4]


def test_paper_setup_matches_the_paper_and_is_connected():
    for seed in range(5):
        free, start, goal = paper_setup(seed)
        assert free.shape == (100, 100) and free.dtype == bool
        assert start == (10, 90) and goal == (70, 10)
        assert np.isfinite(exact_distance(free, goal)[start])
        assert 0.05 < (~free).mean() < 0.4  # several irregular obstacles, not a maze
    np.testing.assert_array_equal(paper_setup(3)[0], paper_setup(3)[0])
    assert not np.array_equal(paper_setup(0)[0], paper_setup(1)[0])
