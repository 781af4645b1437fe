"""The Eq. 6 relaxation network reaches the Dijkstra fixpoint for every metric, in N-D."""

import numpy as np
from coresupport import cost_to_goal, grids, hop_distance, kernels, nd_cases, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import METRIC_PRESETS, exact_distance, metric_kernel, relaxation_fixpoint

SETTINGS = settings(max_examples=30, deadline=None)


def assert_minus_distance(w, dist):
    np.testing.assert_array_equal(np.isneginf(w), np.isinf(dist))
    np.testing.assert_allclose(-w[np.isfinite(w)], dist[np.isfinite(dist)], rtol=0, atol=1e-9)


@SETTINGS
@given(grid=grids(), metric=st.sampled_from(METRIC_PRESETS), corner_cutting=st.booleans())
def test_relaxation_equals_dijkstra_for_every_preset(grid, metric, corner_cutting):
    free, goal = grid
    w, _ = relaxation_fixpoint(free, goal, metric_kernel(metric), corner_cutting)
    assert_minus_distance(
        w, exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
    )


@SETTINGS
@given(case=nd_cases(), metric=st.sampled_from(METRIC_PRESETS), corner_cutting=st.booleans())
def test_relaxation_equals_plain_dijkstra_in_n_d_and_on_tori(case, metric, corner_cutting):
    free, periodic, goal = case
    w, _ = relaxation_fixpoint(free, goal, metric, corner_cutting, periodic=periodic)
    want = cost_to_goal(free, goal, preset_kernel(metric, free.ndim), corner_cutting, periodic)
    assert_minus_distance(w, want)


@SETTINGS
@given(grid=grids(), kernel=kernels(), corner_cutting=st.booleans())
def test_relaxation_equals_dijkstra_for_random_custom_kernels(grid, kernel, corner_cutting):
    free, goal = grid
    w, _ = relaxation_fixpoint(free, goal, metric_kernel(kernel), corner_cutting)
    assert_minus_distance(w, cost_to_goal(free, goal, kernel, corner_cutting))


@SETTINGS
@given(grid=grids())
def test_chebyshev_relaxation_sweeps_equal_the_largest_hop_distance(grid):
    free, goal = grid
    _w, sweeps = relaxation_fixpoint(free, goal, metric_kernel("chebyshev"), True)
    rho = hop_distance(free, goal)
    assert sweeps == int(rho[np.isfinite(rho)].max())


def test_relaxation_on_a_tiny_grid_exactly():
    free = np.array([[True, True, True], [True, False, True]])
    w, sweeps = relaxation_fixpoint(free, (0, 0), metric_kernel("diagonal"), True)
    assert w.tolist() == [[0.0, -3.0, -6.0], [-3.0, -np.inf, -4.0]]
    assert sweeps == 2


@SETTINGS
@given(grid=grids(), kernel=kernels(), corner_cutting=st.booleans())
def test_compiled_relaxation_equals_the_numpy_network_sweep_for_sweep(grid, kernel, corner_cutting):
    free, goal = grid
    k = metric_kernel(kernel)
    ref_w, ref_sweeps = relaxation_fixpoint(
        free, goal, k, corner_cutting, implementation="reference"
    )
    w, sweeps = relaxation_fixpoint(free, goal, k, corner_cutting)
    np.testing.assert_array_equal(w, ref_w)
    assert sweeps == ref_sweeps


@SETTINGS
@given(data=st.data(), corner_cutting=st.booleans())
def test_compiled_relaxation_equals_the_numpy_network_in_n_d_and_on_tori(data, corner_cutting):
    free, periodic, goal = data.draw(nd_cases(ndims=(1, 3, 4), max_cells=400))
    kernel = data.draw(kernels(free.ndim))
    kw = dict(periodic=periodic)
    ref_w, ref_sweeps = relaxation_fixpoint(
        free, goal, kernel, corner_cutting, implementation="reference", **kw
    )
    w, sweeps = relaxation_fixpoint(free, goal, kernel, corner_cutting, **kw)
    np.testing.assert_array_equal(w, ref_w)
    assert sweeps == ref_sweeps
