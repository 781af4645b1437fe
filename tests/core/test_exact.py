"""Exact engines (numba BFS, heap and bucket-queue Dijkstra) against plain-Python references,
in 2-D and on small N-D and periodic grids."""

import math

import numpy as np
import pytest
from coresupport import cost_to_goal, grids, hop_distance, kernels, nd_cases, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import METRIC_PRESETS, check_periodic, exact_distance, metric_kernel

# the compiled searches on the private padded lattice, each checked against a reference
from neurofield.core._exact import (
    NO_CELL_COST,
    bfs_hops,
    dijkstra_buckets,
    dijkstra_heap,
    hops_field,
)
from neurofield.core._lattice import Lattice
from neurofield.core._metrics import move_costs

SETTINGS = settings(max_examples=40, deadline=None)


def assert_same_distances(got, want):
    np.testing.assert_array_equal(np.isinf(got), np.isinf(want))
    np.testing.assert_allclose(got[np.isfinite(got)], want[np.isfinite(want)], rtol=0, atol=1e-9)


@SETTINGS
@given(grid=grids(), corner_cutting=st.booleans())
def test_bfs_equals_plain_hop_distance_on_random_maps(grid, corner_cutting):
    free, goal = grid
    got = exact_distance(free, goal, corner_cutting=corner_cutting)
    np.testing.assert_array_equal(got, hop_distance(free, goal, corner_cutting))


@SETTINGS
@given(case=nd_cases(), corner_cutting=st.booleans())
def test_bfs_equals_plain_hop_distance_in_n_d_and_on_tori(case, corner_cutting):
    free, periodic, goal = case
    got = exact_distance(free, goal, corner_cutting=corner_cutting, periodic=periodic)
    np.testing.assert_array_equal(got, hop_distance(free, goal, corner_cutting, periodic))


@SETTINGS
@given(grid=grids(), metric=st.sampled_from(METRIC_PRESETS), corner_cutting=st.booleans())
def test_exact_distance_equals_plain_dijkstra_for_every_preset(grid, metric, corner_cutting):
    free, goal = grid
    got = exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
    assert_same_distances(got, cost_to_goal(free, goal, metric_kernel(metric), corner_cutting))


@SETTINGS
@given(case=nd_cases(), metric=st.sampled_from(METRIC_PRESETS), corner_cutting=st.booleans())
def test_exact_distance_equals_plain_dijkstra_for_every_preset_in_n_d(case, metric, corner_cutting):
    free, periodic, goal = case
    got = exact_distance(
        free, goal, metric=metric, corner_cutting=corner_cutting, periodic=periodic
    )
    want = cost_to_goal(free, goal, preset_kernel(metric, free.ndim), corner_cutting, periodic)
    assert_same_distances(got, want)


@pytest.mark.parametrize("ndim", [1, 2, 3, 4])
@pytest.mark.parametrize("metric", METRIC_PRESETS)
def test_metric_presets_follow_design_in_every_ndim(ndim, metric):
    np.testing.assert_array_equal(metric_kernel(metric, ndim), preset_kernel(metric, ndim))


@SETTINGS
@given(grid=grids(), kernel=kernels(), corner_cutting=st.booleans())
def test_dijkstra_equals_plain_dijkstra_for_custom_anisotropic_kernels(
    grid, kernel, corner_cutting
):
    free, goal = grid
    got = exact_distance(free, goal, metric=kernel, corner_cutting=corner_cutting)
    assert_same_distances(got, cost_to_goal(free, goal, kernel, corner_cutting))


@settings(max_examples=25, deadline=None)
@given(data=st.data(), corner_cutting=st.booleans())
def test_dijkstra_equals_plain_dijkstra_for_custom_3d_kernels_on_tori(data, corner_cutting):
    free, periodic, goal = data.draw(nd_cases(ndims=(3,), max_cells=300))
    kernel = data.draw(kernels(3))
    got = exact_distance(
        free, goal, metric=kernel, corner_cutting=corner_cutting, periodic=periodic
    )
    assert_same_distances(got, cost_to_goal(free, goal, kernel, corner_cutting, periodic))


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


def test_a_ring_and_a_torus_wrap_exactly():
    ring = np.ones(7, dtype=bool)
    assert exact_distance(ring, (0,), periodic=True).tolist() == [0, 1, 2, 3, 3, 2, 1]
    assert exact_distance(ring, (0,)).tolist() == [0, 1, 2, 3, 4, 5, 6]
    wall = np.ones((3, 6), dtype=bool)
    wall[:, 2] = False  # the only way from column 0 to column 5 is across the seam
    d = exact_distance(wall, (1, 0), periodic=(False, True))
    assert d[1, 5] == 1 and d[1, 3] == 3 and d[0, 4] == 2
    assert math.isinf(exact_distance(wall, (1, 0))[1, 5])


def test_a_3d_corner_move_without_corner_cutting_needs_all_six_cells_on_the_way():
    free = np.ones((2, 2, 2), dtype=bool)
    assert exact_distance(free, (0, 0, 0), corner_cutting=False)[1, 1, 1] == 1
    for side in [(1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 0), (1, 0, 1), (0, 1, 1)]:
        blocked = free.copy()
        blocked[side] = False
        d = exact_distance(blocked, (0, 0, 0), corner_cutting=False)
        assert d[1, 1, 1] == 2, side
        assert exact_distance(blocked, (0, 0, 0))[1, 1, 1] == 1


def _lattice(free, corner_cutting, periodic=False):
    return Lattice(free, check_periodic(periodic, free.shape), corner_cutting)


@SETTINGS
@given(
    case=nd_cases(ndims=(1, 2, 3)), kernel_seed=st.integers(0, 1000), corner_cutting=st.booleans()
)
def test_bucket_queue_dijkstra_equals_the_heap_dijkstra(case, kernel_seed, corner_cutting):
    free, periodic, goal = case
    rng = np.random.default_rng(kernel_seed)
    costs = rng.uniform(0.1, 10.0, 3**free.ndim - 1)
    costs[rng.random(costs.size) < 0.2] = np.inf
    if not np.isfinite(costs).any():
        costs[0] = 1.0
    lat = _lattice(free, corner_cutting, periodic)
    allowed = np.isfinite(costs)
    args = (lat.pfree, lat.canon, lat.wrap, *lat.table(allowed), costs[allowed])
    sources = lat.indices([goal])
    heap = lat.unpad(dijkstra_heap(*args, sources, NO_CELL_COST, False))
    buckets = lat.unpad(dijkstra_buckets(*args, sources, NO_CELL_COST, False, 1.0, 1.0))
    assert_same_distances(buckets, heap)
    # per-cell costs (a move into m costs base * cost[m]): both queues still agree
    pcost = lat.pad(rng.uniform(1.0, 5.0, free.shape), fill=1.0)
    heap = lat.unpad(dijkstra_heap(*args, sources, pcost, True))
    buckets = lat.unpad(dijkstra_buckets(*args, sources, pcost, True, 1.0, 5.0))
    assert_same_distances(buckets, heap)


@SETTINGS
@given(grid=grids(cells=2), corner_cutting=st.booleans())
def test_bfs_with_a_target_labels_exactly_the_cells_up_to_the_target(grid, corner_cutting):
    free, goal, target = grid
    lat = _lattice(free, corner_cutting)
    full = hops_field(lat, lat.indices([goal]))
    part = hops_field(lat, lat.indices([goal]), target=lat.index(target))
    limit = full[target] if full[target] >= 0 else np.iinfo(np.int32).max
    np.testing.assert_array_equal(part, np.where(full <= limit, full, -1))


def test_bfs_from_several_sources_is_the_distance_to_the_nearest():
    free = np.ones((1, 9), dtype=bool)
    lat = _lattice(free, True)
    flat = bfs_hops(lat.pfree, lat.canon, lat.wrap, *lat.table(), lat.indices([(0, 1), (0, 7)]), -1)
    assert lat.unpad(flat).tolist() == [[1, 0, 1, 2, 3, 2, 1, 0, 1]]
    assert move_costs(metric_kernel("diagonal", 1)).tolist() == [3.0, 3.0]


def test_the_moore_moves_are_lexicographic_and_the_2d_order_is_unchanged():
    from neurofield.core import MOVES, moves

    assert (
        MOVES == moves(2) == ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
    )
    assert moves(1) == ((-1,), (1,))
    assert len(moves(3)) == 26 and list(moves(3)) == sorted(moves(3))
    assert len(moves(4)) == 80 and (0, 0, 0, 0) not in moves(4)
