"""Per-cell costs (docs/design.md §10.4): a move from k into m costs base(m - k) * cost[m], in the
exact engines, the relaxation network, the controller and ``PlanResult.cost``."""

import math

import numpy as np
import pytest
from coresupport import cell_costs, cost_to_goal, nd_cases, path_cost, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import (
    METRIC_PRESETS,
    NeuralField,
    exact_distance,
    metric_kernel,
    plan,
    relaxation_fixpoint,
)

SETTINGS = settings(max_examples=30, deadline=None)


def assert_same(got, want):
    np.testing.assert_array_equal(np.isfinite(got), np.isfinite(want))
    fin = np.isfinite(want)
    np.testing.assert_allclose(got[fin], want[fin], rtol=1e-9, atol=1e-9)


@SETTINGS
@given(
    case=nd_cases(ndims=(1, 2, 3)),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_exact_distance_with_cell_costs_equals_plain_dijkstra_in_n_d_and_on_tori(
    case, metric, corner_cutting, data
):
    free, periodic, goal = case
    cost = data.draw(cell_costs(free.shape, whole=False, top=8))
    cost[goal] = data.draw(st.sampled_from([1.0, 2.5]))
    kernel = preset_kernel(metric, free.ndim)
    want = cost_to_goal(free, goal, kernel, corner_cutting, periodic, cell_cost=cost)
    got = exact_distance(
        free, goal, metric=metric, corner_cutting=corner_cutting, periodic=periodic, cost=cost
    )
    assert_same(got, want)
    w, _ = relaxation_fixpoint(free, goal, metric, corner_cutting, periodic=periodic, cost=cost)
    assert_same(-w, want)
    w_ref, _ = relaxation_fixpoint(
        free,
        goal,
        metric,
        corner_cutting,
        implementation="reference",
        periodic=periodic,
        cost=cost,
    )
    assert_same(-w_ref, want)


@SETTINGS
@given(
    case=nd_cases(ndims=(1, 2, 3), cells=2),
    metric=st.sampled_from(METRIC_PRESETS),
    engine=st.sampled_from(["exact", "relaxation", "astar"]),
    data=st.data(),
)
def test_plans_with_cell_costs_are_optimal_and_report_what_the_walk_paid(
    case, metric, engine, data
):
    free, periodic, goal, start = case
    cost = data.draw(cell_costs(free.shape, whole=False, top=6))
    cost[goal] = cost[start] = 1.5
    kernel = preset_kernel(metric, free.ndim)
    want = cost_to_goal(free, goal, kernel, periodic=periodic, cell_cost=cost)
    r = plan(free, start, goal, metric=metric, periodic=periodic, engine=engine, cost=cost)
    assert r.reached == math.isfinite(want[start])
    if not r.reached:
        assert r.reason == "goal is not reachable from start"
        return
    cells = [tuple(c) for c in r.path]
    assert all(np.isfinite(cost[c]) and free[c] for c in cells)
    assert r.cost == pytest.approx(want[start], rel=1e-9, abs=1e-9)
    assert r.cost == pytest.approx(path_cost(cells, kernel, cost), rel=1e-12)


def test_the_path_bends_away_from_an_expensive_cell_exactly():
    free = np.ones((3, 3), dtype=bool)
    cost = np.ones((3, 3))
    cost[1, 1] = 9.0  # entering the centre costs 9
    r = plan(free, (1, 0), (1, 2), cost=cost)
    assert r.path.tolist() == [[1, 0], [0, 1], [1, 2]] and r.cost == 2.0
    cheap = plan(free, (1, 0), (1, 2))
    assert cheap.path.tolist() == [[1, 0], [1, 1], [1, 2]] and cheap.cost == 2.0
    # the robot pays for the cell it enters: D(goal's neighbour) = cost[goal]
    cost[1, 2] = 4.0
    assert exact_distance(free, (1, 2), cost=cost)[1, 1] == 4.0
    assert exact_distance(free, (1, 2), cost=cost)[1, 0] == 5.0


def test_blocked_cells_of_infinite_cost_are_walls_everywhere():
    free = np.ones((1, 5), dtype=bool)
    cost = np.ones((1, 5))
    cost[0, 2] = np.inf
    r = plan(free, (0, 0), (0, 4), cost=cost)
    assert not r.reached and r.reason == "goal is not reachable from start"
    d = exact_distance(free, (0, 4), cost=cost)
    assert d.tolist() == [[math.inf, math.inf, math.inf, 1.0, 0.0]]
    field = NeuralField(free, (0, 4), cost=cost)
    assert not field.run_until_active((0, 0)) and field.tick == 0


@pytest.mark.parametrize("engine", ["exact", "relaxation", "field"])
def test_a_cost_of_one_everywhere_is_the_plain_problem(engine):
    free = np.random.default_rng(3).random((20, 30)) > 0.25
    free[0, 0] = free[19, 29] = True
    a = plan(free, (0, 0), (19, 29), engine=engine)
    b = plan(free, (0, 0), (19, 29), engine=engine, cost=np.ones(free.shape))
    assert a.reached == b.reached and a.cost == b.cost and a.ticks == b.ticks
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.lta, b.lta)


@pytest.mark.parametrize("selection", ["maxnet"])
def test_the_python_controller_pays_cell_costs_like_the_compiled_one(selection):
    rng = np.random.default_rng(5)
    free = rng.random((25, 25)) > 0.2
    cost = rng.integers(1, 7, free.shape).astype(float)
    free[0, 0] = free[24, 24] = True
    for metric in METRIC_PRESETS:
        fast = plan(free, (0, 0), (24, 24), metric=metric, cost=cost)
        slow = plan(free, (0, 0), (24, 24), metric=metric, cost=cost, selection=selection)
        np.testing.assert_array_equal(fast.path, slow.path)
        assert fast.cost == slow.cost
        kernel = metric_kernel(metric)
        assert fast.cost == pytest.approx(path_cost(fast.path, kernel, cost), rel=1e-12)


@pytest.mark.parametrize(
    ("cost", "match"),
    [
        (np.ones((2, 2)), r"^cost must have the grid's shape \(3, 3\), got \(2, 2\)"),
        (np.full((3, 3), 0.5), r"^cost must be >= 1 \(or inf = blocked\) on free cells"),
        (np.full((3, 3), np.nan), r"^cost must not be NaN"),
        (np.ones((3, 3), dtype=bool), r"^cost must be an array of real numbers"),
        ("cheap", r"^cost must be an array of numbers"),
        ([[1, 2, 3], [1, 2]], r"^cost must be an array of numbers"),
    ],
)
def test_bad_costs_are_refused_naming_cost(cost, match):
    free = np.ones((3, 3), dtype=bool)
    for call in (
        lambda: plan(free, (0, 0), (2, 2), cost=cost),
        lambda: exact_distance(free, (2, 2), cost=cost),
        lambda: relaxation_fixpoint(free, (2, 2), cost=cost),
        lambda: NeuralField(free, (2, 2), cost=cost),
    ):
        with pytest.raises(ValueError, match=match):
            call()


def test_costs_on_obstacles_are_ignored_and_blocked_ends_are_refused():
    free = np.ones((3, 3), dtype=bool)
    free[1, 1] = False
    cost = np.ones((3, 3))
    cost[1, 1] = -5.0  # an obstacle's cost is never read
    assert plan(free, (0, 0), (2, 2), cost=cost).cost == 3.0
    cost[0, 0] = np.inf
    with pytest.raises(ValueError, match=r"^start \(0, 0\) is on a blocked cell \(cost inf\)"):
        plan(free, (0, 0), (2, 2), cost=cost)
    with pytest.raises(ValueError, match=r"^goal \(0, 0\) is on a blocked cell \(cost inf\)"):
        plan(free, (2, 2), (0, 0), cost=cost)
    with pytest.raises(ValueError, match=r"^goal \(0, 0\) is on a blocked cell"):
        exact_distance(free, (0, 0), cost=cost)
