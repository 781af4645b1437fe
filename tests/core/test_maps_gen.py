"""Seeded generators: random_map and the paper's setup."""

import numpy as np
from neurofield.core import exact_distance, far_apart_pair, paper_setup, random_building, random_map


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


def test_random_map_takes_any_shape():
    for shape in [(7,), (4, 5, 6), (3, 3, 3, 3)]:
        a = random_map(shape, 0.25, seed=2, keep_free=[(0,) * len(shape)])
        assert a.shape == shape and a.dtype == bool and a[(0,) * len(shape)]
        np.testing.assert_array_equal(
            a, random_map(shape, 0.25, seed=2, keep_free=[(0,) * len(shape)])
        )
    big = random_map((40, 40, 40), 0.25, seed=1)
    assert abs((~big).mean() - 0.25) < 0.01


def test_random_building_is_seeded_connected_and_looks_like_a_building():
    shape = (18, 30, 40)
    b = random_building(shape, seed=4)
    np.testing.assert_array_equal(b, random_building(shape, seed=4))
    assert not np.array_equal(b, random_building(shape, seed=5))
    assert b.shape == shape and b.dtype == bool
    # slabs between storeys (every 6 cells) are solid but for a few stairwell openings
    for z in (5, 11):
        assert 0 < b[z].sum() < 0.1 * b[z].size
    # storeys hold walls (rooms), every free cell is reachable by axis moves from any other
    assert 0.1 < (~b[0]).mean() < 0.5
    start = tuple(int(v) for v in np.argwhere(b)[0])
    d = exact_distance(b, start, metric="manhattan", corner_cutting=False)
    assert np.isfinite(d[b]).all()
    assert np.isfinite(d[17]).any()  # the top storey is reachable from the bottom one


def test_far_apart_pair_is_a_long_way_in_the_largest_component():
    free = np.ones((5, 9), dtype=bool)
    free[:, 4] = False
    free[2, 4] = True
    start, goal = far_apart_pair(free)
    assert exact_distance(free, goal)[start] == 8  # across the door: the diameter
    ring = np.ones(10, dtype=bool)
    a, b = far_apart_pair(ring, periodic=True)
    assert exact_distance(ring, a, periodic=True)[b] == 5
    islands = np.zeros((6, 6), dtype=bool)
    islands[0, 0] = True
    islands[3:6, 3:6] = True
    start, goal = far_apart_pair(islands)
    assert islands[start] and islands[goal] and min(start + goal) >= 3
