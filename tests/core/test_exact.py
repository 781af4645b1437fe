"""Exact engines (numba BFS, heap and bucket-queue Dijkstra) against plain-Python references."""

import math

import numpy as np
from coresupport import cost_to_goal, grids, hop_distance, kernels
from hypothesis import given, settings
from hypothesis import strategies as st

from core import METRIC_PRESETS, exact_distance, metric_kernel
from core._exact import bfs_hops, dijkstra_buckets, dijkstra_costs
from core._metrics import move_costs

SETTINGS = settings(max_examples=40, deadline=None)


@SETTINGS
@given(grid=grids(), corner_cutting=st.booleans())
def test_bfs_equals_plain_hop_distance_on_random_maps(grid, corner_cutting):
    free, goal = grid
    got = exact_distance(free, goal, corner_cutting=corner_cutting)
    np.testing.assert_array_equal(got, hop_distance(free, goal, corner_cutting))


@SETTINGS
@given(grid=grids(), metric=st.sampled_from(METRIC_PRESETS), corner_cutting=st.booleans())
def test_exact_distance_equals_plain_dijkstra_for_every_preset(grid, metric, corner_cutting):
    free, goal = grid
    got = exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
    want = cost_to_goal(free, goal, metric_kernel(metric), corner_cutting)
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], rtol=0, atol=1e-9)


@SETTINGS
@given(grid=grids(), kernel=kernels(), corner_cutting=st.booleans())
def test_dijkstra_equals_plain_dijkstra_for_custom_anisotropic_kernels(
    grid, kernel, corner_cutting
):
    free, goal = grid
    got = exact_distance(free, goal, metric=kernel, corner_cutting=corner_cutting)
    want = cost_to_goal(free, goal, kernel, corner_cutting)
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], rtol=0, atol=1e-9)


def test_octile_without_corner_cutting_goes_around_a_corner_exactly():
    free = np.array(
        [
            [True, True, True],
            [True, False, True],
            [True, True, True],
        ]
    )
    d = exact_distance(free, (0, 0), metric="octile", corner_cutting=False)
    s = math.sqrt(2)
    np.testing.assert_allclose(d, [[0, 1, 2], [1, np.inf, 3], [2, 3, 4]])
    d = exact_distance(free, (0, 0), metric="octile", corner_cutting=True)
    np.testing.assert_allclose(d, [[0, 1, 2], [1, np.inf, 1 + s], [2, 1 + s, 2 + s]])


def test_anisotropic_kernel_costs_are_read_as_moves_towards_the_goal():
    # moving right costs 1, moving left costs 5, everything else forbidden
    kernel = [[None, None, None], [5, 0, 1], [None, None, None]]
    d = exact_distance(np.ones((1, 3), dtype=bool), (0, 1), metric=kernel)
    assert d.tolist() == [[1.0, 0.0, 5.0]]


def test_unreachable_cells_and_obstacles_are_inf():
    free = np.array([[True, False, True]])
    assert exact_distance(free, (0, 0)).tolist() == [[0.0, math.inf, math.inf]]


@SETTINGS
@given(grid=grids(), kernel=kernels(), corner_cutting=st.booleans())
def test_bucket_queue_dijkstra_equals_the_heap_dijkstra(grid, kernel, corner_cutting):
    free, goal = grid
    costs = move_costs(metric_kernel(kernel))
    heap = dijkstra_costs(free, goal[0], goal[1], costs, corner_cutting)
    buckets = dijkstra_buckets(free, goal[0], goal[1], costs, corner_cutting)
    np.testing.assert_array_equal(np.isinf(heap), np.isinf(buckets))
    np.testing.assert_allclose(buckets[np.isfinite(buckets)], heap[np.isfinite(heap)], atol=1e-9)


@SETTINGS
@given(grid=grids(cells=2), corner_cutting=st.booleans())
def test_bfs_with_a_target_labels_exactly_the_cells_up_to_the_target(grid, corner_cutting):
    free, goal, target = grid
    full = bfs_hops(free, goal[0], goal[1], np.ones(8, dtype=bool), corner_cutting)
    part = bfs_hops(free, goal[0], goal[1], np.ones(8, dtype=bool), corner_cutting, *target)
    limit = full[target] if full[target] >= 0 else np.iinfo(np.int32).max
    np.testing.assert_array_equal(part, np.where(full <= limit, full, -1))
