"""engine="astar": optimal paths against the independent Dijkstra, its heuristic, auto."""

import itertools
import math
import threading

import numpy as np
import pytest
from coresupport import cost_to_goal, grids, kernels, move_ok, nd_cases, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import METRIC_PRESETS, metric_kernel, moves, plan

# the compiled searches on the private padded lattice, checked against plain references
from neurofield.core._astar import HEURISTIC_SLACK, _scratch, astar_path, heuristic_weights
from neurofield.core._jps import jps_applies, jps_path
from neurofield.core._lattice import Lattice
from neurofield.core._metrics import move_costs
from test_plan import assert_legal, move_of


def kernel_path_cost(path, kernel, shape, periodic=False):
    return sum(
        kernel[tuple(1 + v for v in move_of(a, b, shape, periodic))]
        for a, b in itertools.pairwise(path)
    )


def check_against_dijkstra(free, start, goal, kernel, metric, corner_cutting, periodic=False):
    dist = cost_to_goal(free, goal, kernel, corner_cutting, periodic)
    r = plan(
        free,
        start,
        goal,
        metric=metric,
        corner_cutting=corner_cutting,
        periodic=periodic,
        engine="astar",
    )
    assert r.engine == "astar" and r.lta is None and tuple(r.path[0]) == start
    assert r.path.dtype == np.int64 and r.path.shape[1] == free.ndim
    if math.isinf(dist[start]):
        assert not r.reached and r.reason == "goal is not reachable from start"
        assert r.path.tolist() == [list(start)] and r.cost == 0.0 and r.ticks is None
        return
    assert r.reached and r.reason is None and r.stop == goal
    assert r.cost == pytest.approx(dist[start], rel=1e-12, abs=1e-12)
    assert r.cost == pytest.approx(
        kernel_path_cost(r.path, kernel, free.shape, periodic), rel=1e-12, abs=1e-12
    )
    assert_legal(r.path, free, kernel, corner_cutting, periodic)


@settings(max_examples=150, deadline=None)
@given(
    grid=grids(cells=2, max_side=30, max_density=0.45),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
)
def test_astar_costs_equal_dijkstra_on_random_2d_maps(grid, metric, corner_cutting):
    free, goal, start = grid
    check_against_dijkstra(free, start, goal, preset_kernel(metric, 2), metric, corner_cutting)


@settings(max_examples=100, deadline=None)
@given(
    case=nd_cases(cells=2, max_cells=400, ndims=(1, 2, 3, 4)),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
)
def test_astar_costs_equal_dijkstra_in_n_d_and_on_tori(case, metric, corner_cutting):
    free, periodic, goal, start = case
    kernel = preset_kernel(metric, free.ndim)
    check_against_dijkstra(free, start, goal, kernel, metric, corner_cutting, periodic)


@settings(max_examples=100, deadline=None)
@given(
    grid=grids(cells=2, max_side=20, max_density=0.4),
    kernel=kernels(),
    corner_cutting=st.booleans(),
    periodic=st.booleans(),
)
def test_astar_costs_equal_dijkstra_for_custom_anisotropic_kernels(
    grid, kernel, corner_cutting, periodic
):
    free, goal, start = grid
    if periodic and min(free.shape) < 3:
        periodic = False
    check_against_dijkstra(free, start, goal, kernel, kernel, corner_cutting, periodic)


@settings(max_examples=60, deadline=None)
@given(kernel=st.one_of(kernels(1), kernels(2), kernels(3)), data=st.data())
def test_the_heuristic_is_consistent_for_any_kernel(kernel, data):
    """h(d) <= cost(move) + h(d - move) for every allowed move, h(0) = 0: A* with a closed
    set is then exact (the module docstring's argument, checked on random displacements)."""
    ndim = kernel.ndim
    costs = move_costs(kernel)
    w = heuristic_weights(costs, ndim)
    assert np.all(np.diff(w) <= 1e-15) and np.all(w >= 0)

    def h(d):
        return float(np.sort(np.abs(d))[::-1] @ w)

    assert h(np.zeros(ndim)) == 0
    for _ in range(20):
        d = np.array(data.draw(st.lists(st.integers(-30, 30), min_size=ndim, max_size=ndim)))
        for move, c in zip(moves(ndim), costs, strict=True):
            if math.isfinite(c):
                assert h(d) <= c + h(d - np.array(move)) + 1e-9


def test_heuristic_weights_of_the_presets():
    def weights(name, ndim):
        return heuristic_weights(move_costs(metric_kernel(name, ndim)), ndim)

    np.testing.assert_allclose(
        weights("octile", 3), [1, math.sqrt(2) - 1, math.sqrt(3) - 1.41421356237]
    )
    np.testing.assert_array_equal(weights("chebyshev", 3), [1, 0, 0])
    np.testing.assert_array_equal(weights("manhattan", 2), [1, 1])
    np.testing.assert_array_equal(weights("diagonal", 2), [1, 0])  # straight 3, diagonal 1


def test_astar_on_a_tiny_grid_exactly():
    free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    r = plan(free, (0, 0), (2, 0), engine="astar")
    assert (r.reached, r.cost, r.ticks, r.stop, r.reason, r.lta) == (
        True,
        4.0,
        5,
        (2, 0),
        None,
        None,
    )
    assert r.path.tolist() == [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]]
    r = plan(free, (0, 0), (2, 0), metric="octile", corner_cutting=False, engine="astar")
    assert r.path.tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]]
    assert (r.cost, r.ticks) == (6.0, None)
    r = plan(free, (1, 2), (1, 2), engine="astar")
    assert r.reached and r.path.tolist() == [[1, 2]] and r.cost == 0.0 and r.ticks == 1


def test_astar_crosses_the_seam_of_a_torus():
    free = np.ones((4, 8), dtype=bool)
    free[:, 4] = False
    r = plan(free, (1, 6), (1, 1), periodic=(False, True), engine="astar")
    assert r.reached and r.cost == 3 and r.path[:, 1].tolist() == [6, 7, 0, 1]
    r = plan(free, (1, 6), (1, 1), periodic=(False, True), metric="manhattan", engine="astar")
    assert r.path.tolist() == [[1, 6], [1, 7], [1, 0], [1, 1]] and r.cost == 3


def test_astar_ticks_are_the_fields_for_chebyshev():
    free = np.random.default_rng(5).random((40, 40)) > 0.3
    free[0, 0] = free[39, 39] = True
    a = plan(free, (0, 0), (39, 39), engine="astar")
    b = plan(free, (0, 0), (39, 39), engine="field")
    assert a.reached == b.reached and a.cost == b.cost and a.ticks == b.ticks


def test_astar_stops_at_the_step_limit_with_the_cost_walked():
    free = np.ones((1, 10), dtype=bool)
    r = plan(free, (0, 0), (0, 9), metric="octile", engine="astar", max_steps=4)
    assert not r.reached and r.reason == "step limit of 4 steps reached"
    assert r.path.tolist() == [[0, v] for v in range(5)] and r.cost == 4.0 and r.stop == (0, 4)


def test_auto_routes_with_astar_only_when_no_lta_is_needed():
    free = np.ones((5, 5), dtype=bool)
    assert plan(free, (0, 0), (4, 4), need_lta=False).engine == "astar"
    assert plan(free, (0, 0), (4, 4)).engine == "exact"
    for kw in (
        dict(selection_noise_bits=2),
        dict(lta_noise_bits=2, lta_noise_model="readout"),
        dict(selection="maxnet"),
    ):
        assert plan(free, (0, 0), (4, 4), need_lta=False, **kw).engine == "exact"
    assert plan(free, (0, 0), (4, 4), need_lta=False, sta_noise_bits=3).engine == "field"
    with pytest.raises(ValueError, match="need_lta"):
        plan(free, (0, 0), (4, 4), need_lta="no")


@pytest.mark.parametrize(
    ("kw", "named"),
    [
        (dict(selection_noise_bits=1), "selection_noise_bits"),
        (dict(lta_noise_bits=1, lta_noise_model="readout"), "lta_noise_bits"),
        (dict(selection="maxnet"), "selection"),
        (dict(sta_noise_bits=1), "sta_noise_bits"),
        (dict(lta_noise_bits=1), "lta_noise_model"),
    ],
)
def test_astar_refuses_what_needs_an_lta(kw, named):
    with pytest.raises(ValueError, match=f"^{named}: "):
        plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2), engine="astar", **kw)


def test_astar_with_cell_costs_equals_dijkstra_on_the_cost_weighted_graph():
    """``cell_cost`` (entering m costs base * cost[m]) against a heapq Dijkstra."""
    import heapq

    rng = np.random.default_rng(2)
    for trial in range(40):
        shape = (int(rng.integers(2, 15)), int(rng.integers(2, 15)))
        free = rng.random(shape) > 0.25
        cost = 1.0 + rng.integers(0, 4, size=shape) * rng.random(shape)
        start = tuple(int(rng.integers(0, n)) for n in shape)
        goal = tuple(int(rng.integers(0, n)) for n in shape)
        free[start] = free[goal] = True
        corner_cutting = bool(trial % 2)
        kernel = preset_kernel("octile", 2)
        lat = Lattice(free, (False, False), corner_cutting)
        path, g = astar_path(lat, start, [goal], move_costs(kernel), cost)
        best = {start: 0.0}
        heap = [(0.0, start)]
        while heap:
            d, cell = heapq.heappop(heap)
            if d > best[cell]:
                continue
            for move in moves(2):
                if move_ok(free, cell, move, corner_cutting):
                    m = (cell[0] + move[0], cell[1] + move[1])
                    nd = d + kernel[1 + move[0], 1 + move[1]] * cost[m]
                    if nd < best.get(m, math.inf):
                        best[m] = nd
                        heapq.heappush(heap, (nd, m))
        if goal not in best:
            assert path is None
            continue
        assert g[-1] == pytest.approx(best[goal], rel=1e-12)
        walked = sum(
            kernel[1 + b[0] - a[0], 1 + b[1] - a[1]] * cost[tuple(b)]
            for a, b in itertools.pairwise(path.tolist())
        )
        assert walked == pytest.approx(g[-1], rel=1e-12)


def test_searches_reuse_scratch_across_generations_and_threads():
    free = np.random.default_rng(9).random((60, 60)) > 0.2
    free[0, 0] = free[59, 59] = free[0, 59] = True
    lat = Lattice(free, (False, False), False)
    costs = move_costs(metric_kernel("octile"))
    want = cost_to_goal(free, (59, 59), metric_kernel("octile"), False)[0, 0]
    assert math.isfinite(want)
    scratch = _scratch(lat.size)
    scratch.gen = np.iinfo(np.uint32).max - 4  # the next searches wrap the stamps round
    for _ in range(4):
        _, g = astar_path(lat, (0, 0), [(59, 59)], costs)
        assert g[-1] == pytest.approx(want, rel=1e-12)
        _, g = astar_path(lat, (0, 59), [(0, 0)], costs)
    results = []

    def search():
        for _ in range(20):
            results.append(astar_path(lat, (0, 0), [(59, 59)], costs)[1][-1])

    threads = [threading.Thread(target=search) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == pytest.approx([want] * 80, rel=1e-12)
    assert 0 < HEURISTIC_SLACK < 1e-6


def test_plans_on_one_layout_share_move_tables_only_under_the_same_metric_and_corner_rule():
    """The move tables A* keeps per grid layout and metric: plans alternating metrics and
    corner rules on same-shaped grids each get their own (optimal, legal paths), and two
    grids of one shape and metric share them."""
    from neurofield.core._astar import _ring, astar_setup

    rng = np.random.default_rng(4)
    maps = [rng.random((14, 14)) > 0.3 for _ in range(3)]
    for free in maps:
        free[0, 0] = free[13, 13] = True
    bumpy = np.array([[3.0, 2.0, 3.0], [2.0, 0.0, 2.0], [3.0, 2.0, 3.0]])
    cases = [("chebyshev", True), ("chebyshev", False), ("octile", True), ("manhattan", False)]
    for _ in range(2):
        for free in maps:
            for metric, cut in [*cases, (bumpy, True), (bumpy, False)]:
                kernel = metric_kernel(metric)
                check_against_dijkstra(free, (0, 0), (13, 13), kernel, metric, cut)
    costs = move_costs(metric_kernel("chebyshev"))
    a = astar_setup(Lattice(maps[0], (False, False), True), costs)
    b = astar_setup(Lattice(maps[1], (False, False), True), costs)
    assert a.off is b.off and a.ring == b.ring == 4  # 2 * dearest + 2 buckets, a power of 2
    assert _ring(costs * 3, heuristic_weights(costs * 3, 2), 1.0, 1.0, None) == 8


# -- jump point search (MovingAI's rule: octile, no corner cutting, 2-D) ----------------
@settings(max_examples=300, deadline=None)
@given(grid=grids(cells=2, max_side=24, max_density=0.6))
def test_jump_point_search_lengths_equal_dijkstra(grid):
    free, goal, start = grid
    lat = Lattice(free, (False, False), False)
    kernel = preset_kernel("octile", 2)
    dist = cost_to_goal(free, goal, kernel, corner_cutting=False)
    path, along = jps_path(lat, start, goal)
    if math.isinf(dist[start]):
        assert path is None and along is None
        return
    assert tuple(path[0]) == start and tuple(path[-1]) == goal
    assert along[-1] == pytest.approx(dist[start], rel=1e-12, abs=1e-12)
    assert along[-1] == pytest.approx(kernel_path_cost(path, kernel, free.shape), rel=1e-12)
    assert_legal(path, free, kernel, False)
    # the cost up to each cell is the cost walked so far (what a step limit cuts at)
    walked = [kernel_path_cost(path[: i + 1], kernel, free.shape) for i in range(len(path))]
    np.testing.assert_allclose(along, walked, rtol=1e-12, atol=1e-12)


def test_plan_uses_jump_point_search_exactly_where_it_applies():
    octile = move_costs(metric_kernel("octile"))
    free = np.ones((5, 5), dtype=bool)
    flat = Lattice(free, (False, False), False)
    assert jps_applies(flat, octile, 1)
    assert not jps_applies(flat, octile, 2)  # several goals
    assert not jps_applies(Lattice(free, (False, False), True), octile, 1)  # corner cutting
    assert not jps_applies(Lattice(free, (True, False), False), octile, 1)  # periodic
    assert not jps_applies(flat, move_costs(metric_kernel("chebyshev")), 1)
    assert not jps_applies(Lattice(np.ones((3, 3, 3), bool), (False,) * 3, False), octile, 1)


def test_jump_point_search_on_a_movingai_map_matches_the_published_lengths():
    from pathlib import Path

    from neurofield.core.maps import length_matches, read_movingai_map, read_movingai_scen

    data = Path(__file__).parents[1] / "data" / "movingai"
    free = read_movingai_map(data / "den312d.map")
    lat = Lattice(free, (False, False), False)
    for s in read_movingai_scen(data / "den312d.map.scen"):
        path, along = jps_path(lat, s.start, s.goal)
        assert length_matches(along[-1], s), (s.start, s.goal, along[-1], s.length_text)
        r = plan(free, s.start, s.goal, metric="octile", corner_cutting=False, engine="astar")
        assert r.cost == along[-1] and r.path.tolist() == path.tolist()


@pytest.mark.parametrize("metric", ["chebyshev", "octile"])
def test_ties_in_f_go_deep_an_open_grid_closes_only_the_path(metric):
    """On an open grid every cell between start and goal has f = the optimal cost; ties go
    to the larger g, so A* closes just the path (it closed the whole 50 x 100 band while
    rounding noise in f, and then a heuristic offset at the goal, decided the ties)."""
    lat = Lattice(np.ones((100, 100), dtype=bool), (False, False), False)
    path, _ = astar_path(lat, (0, 0), [(99, 50)], move_costs(metric_kernel(metric)))
    scratch = _scratch(lat.size)
    assert len(path) == 100
    assert int(np.count_nonzero(scratch.stamp == scratch.gen + 1)) == 100


@settings(max_examples=80, deadline=None)
@given(
    grid=grids(cells=2, max_side=25, max_density=0.45),
    kernel=st.lists(st.integers(1, 6), min_size=8, max_size=8).map(
        lambda xs: np.array([*xs[:4], 0, *xs[4:]], dtype=float).reshape(3, 3)
    ),
    corner_cutting=st.booleans(),
)
def test_whole_number_kernels_on_the_bucket_ring_equal_dijkstra(grid, kernel, corner_cutting):
    from neurofield.core._astar import _ring

    assert _ring(move_costs(kernel), heuristic_weights(move_costs(kernel), 2), 1.0, 1.0, None)
    free, goal, start = grid
    check_against_dijkstra(free, start, goal, kernel, kernel, corner_cutting)
