"""plan(): optimal noise-free paths on every engine, legal moves, noise, replanning."""

import itertools
import json
import math

import numpy as np
import pytest
from coresupport import cost_to_goal, grids, move_ok, nd_cases, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import (
    METRIC_PRESETS,
    NeuralField,
    PlanResult,
    count_spurious_maxima,
    exact_distance,
    far_apart_pair,
    metric_kernel,
    paper_setup,
    plan,
    random_building,
)

SETTINGS = settings(max_examples=30, deadline=None)


def move_of(a, b, shape, periodic=False):
    """The move d with b = a + d (wrapped on periodic axes), or None if b is no neighbour."""
    periodic = (periodic,) * len(shape) if isinstance(periodic, bool) else periodic
    d = []
    for u, v, n, wrap in zip(a, b, shape, periodic, strict=True):
        dv = v - u
        if wrap and abs(dv) == n - 1:
            dv = -int(np.sign(dv))
        if abs(dv) > 1:
            return None
        d.append(int(dv))
    return tuple(d) if any(d) else None


def assert_legal(path, free, kernel, corner_cutting, periodic=False):
    for a, b in itertools.pairwise(path):
        d = move_of(a, b, free.shape, periodic)
        assert d is not None, "not a neighbour"
        assert math.isfinite(kernel[tuple(1 + v for v in d)]), "forbidden move"
        assert move_ok(free, a, d, corner_cutting, periodic), "obstacle or corner cut"


def path_cost(path, kernel, shape=None, periodic=False):
    shape = shape or (10**9,) * kernel.ndim
    return sum(
        kernel[tuple(1 + v for v in move_of(a, b, shape, periodic))]
        for a, b in itertools.pairwise(path)
    )


@SETTINGS
@given(
    grid=grids(cells=2),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
    engine=st.sampled_from(["auto", "field", "relaxation", "exact"]),
)
def test_noise_free_plan_is_optimal_and_legal_on_every_engine(grid, metric, corner_cutting, engine):
    free, goal, start = grid
    if engine == "field":
        metric = "chebyshev"
    kernel = metric_kernel(metric)
    dist = exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
    r = plan(free, start, goal, metric=metric, corner_cutting=corner_cutting, engine=engine)
    assert r.engine == ("exact" if engine == "auto" else engine)
    assert r.path.dtype == np.int64 and r.path.shape[1] == 2
    assert tuple(r.path[0]) == start
    if math.isinf(dist[start]):
        assert not r.reached and r.reason == "goal is not reachable from start"
        assert r.stop == start and r.cost == 0.0
        return
    assert r.reached and r.reason is None and r.stop == goal and tuple(r.path[-1]) == goal
    assert r.cost == pytest.approx(dist[start], abs=1e-9)
    assert r.cost == pytest.approx(path_cost(r.path, kernel), abs=1e-9)
    assert_legal(r.path, free, kernel, corner_cutting)
    assert r.replans == 0 and r.early_stops == []


@settings(max_examples=60, deadline=None)
@given(
    case=nd_cases(cells=2, max_cells=400),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
    engine=st.sampled_from(["auto", "field", "relaxation", "exact"]),
)
def test_noise_free_plan_is_optimal_and_legal_in_n_d_and_on_tori(
    case, metric, corner_cutting, engine
):
    free, periodic, goal, start = case
    if engine == "field":
        metric = "chebyshev"
    kernel = preset_kernel(metric, free.ndim)
    dist = cost_to_goal(free, goal, kernel, corner_cutting, periodic)
    r = plan(
        free,
        start,
        goal,
        metric=metric,
        corner_cutting=corner_cutting,
        engine=engine,
        periodic=periodic,
    )
    assert r.path.dtype == np.int64 and r.path.shape[1] == free.ndim
    assert tuple(r.path[0]) == start
    if math.isinf(dist[start]):
        assert not r.reached and r.reason == "goal is not reachable from start"
        return
    assert r.reached and r.stop == goal and tuple(r.path[-1]) == goal
    assert r.cost == pytest.approx(dist[start], abs=1e-9)
    assert r.cost == pytest.approx(path_cost(r.path, kernel, free.shape, periodic), abs=1e-9)
    assert_legal(r.path, free, kernel, corner_cutting, periodic)


@settings(max_examples=30, deadline=None)
@given(case=nd_cases(cells=2, max_cells=300), seed=st.integers(0, 1000))
def test_noisy_plans_stay_legal_in_n_d_and_on_tori(case, seed):
    free, periodic, goal, start = case
    for kw in (
        dict(selection_noise_bits=-1, selection="maxnet", max_steps=300),
        dict(lta_noise_bits=1, lta_noise_model="state_positive", replan=True),
        dict(sta_noise_bits=3, max_steps=300),
    ):
        r = plan(free, start, goal, periodic=periodic, seed=seed, **kw)
        assert tuple(r.path[0]) == start and r.path.shape[1] == free.ndim
        assert_legal(r.path, free, preset_kernel("chebyshev", free.ndim), True, periodic)


def test_a_plan_across_the_seam_of_a_torus_exactly():
    free = np.ones((4, 8), dtype=bool)
    free[:, 4] = False  # the short way from column 6 to column 1 wraps through column 0
    r = plan(free, (1, 6), (1, 1), periodic=(False, True))
    assert r.path.tolist() == [[1, 6], [1, 7], [1, 0], [1, 1]] and r.cost == 3
    r = plan(free, (1, 6), (1, 1))
    assert not r.reached and r.reason == "goal is not reachable from start"


def test_a_3d_plan_on_a_building_reaches_the_goal_optimally():
    free = random_building((12, 24, 24), seed=3)
    start, goal = far_apart_pair(free)
    assert (start[0] < 5) != (goal[0] < 5)  # on different storeys: the way leads upstairs
    dist = exact_distance(free, goal, metric="octile", corner_cutting=False)
    for engine in ("exact", "relaxation"):
        r = plan(free, start, goal, metric="octile", corner_cutting=False, engine=engine)
        assert r.reached and r.cost == pytest.approx(dist[start], abs=1e-9)
    r = plan(free, start, goal, engine="field")
    assert r.reached and r.cost == exact_distance(free, goal)[start]
    assert r.ticks == r.cost + 1


@SETTINGS
@given(grid=grids(cells=2), corner_cutting=st.booleans(), seed=st.integers(0, 1000))
def test_auto_exact_is_identical_to_the_field_with_the_same_seed(grid, corner_cutting, seed):
    free, goal, start = grid
    kw = dict(
        corner_cutting=corner_cutting,
        selection_noise_bits=1,
        lta_noise_bits=2,
        lta_noise_model="readout",
        seed=seed,
        replan=True,
    )
    a = plan(free, start, goal, **kw)
    b = plan(free, start, goal, engine="field", **kw)
    assert a.engine in ("exact",) and b.engine == "field"
    np.testing.assert_array_equal(a.path, b.path)
    assert (a.reached, a.cost, a.ticks, a.replans, a.stop, a.reason) == (
        b.reached,
        b.cost,
        b.ticks,
        b.replans,
        b.stop,
        b.reason,
    )
    if a.lta is not None:
        np.testing.assert_array_equal(a.lta, b.lta)


@SETTINGS
@given(grid=grids(cells=2), seed=st.integers(0, 1000), bits=st.sampled_from([None, 1, -1]))
def test_maxnet_selects_the_same_moves_as_argmax(grid, seed, bits):
    free, goal, start = grid
    a = plan(free, start, goal, selection_noise_bits=bits, seed=seed, max_steps=500)
    b = plan(
        free, start, goal, selection_noise_bits=bits, seed=seed, max_steps=500, selection="maxnet"
    )
    np.testing.assert_array_equal(a.path, b.path)


def test_plan_on_a_tiny_grid_exactly():
    free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    r = plan(free, (0, 0), (2, 0), engine="field")
    assert r.path.tolist() == [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]]
    assert (r.reached, r.cost, r.ticks, r.stop, r.reason) == (True, 4.0, 5, (2, 0), None)
    assert r.lta.tolist() == [[1, 2, 2], [0, 0, 3], [5, 4, 3]]
    r = plan(free, (0, 0), (2, 0), metric="octile", corner_cutting=False)
    assert r.path.tolist() == [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]]
    assert r.cost == 6.0 and r.ticks is None
    assert r.lta.tolist() == [[-6, -5, -4], [-np.inf, -np.inf, -3], [0, -1, -2]]


def test_unreachable_goal_is_a_result_not_an_exception():
    free = np.array([[True, False, True]])
    for engine in ("auto", "field", "relaxation", "exact"):
        r = plan(free, (0, 0), (0, 2), engine=engine)
        assert not r.reached and r.reason == "goal is not reachable from start"
        assert r.path.tolist() == [[0, 0]] and r.stop == (0, 0)


def test_start_on_the_goal_is_reached_at_once():
    r = plan(np.ones((3, 3), dtype=bool), (1, 1), (1, 1), engine="field")
    assert r.reached and r.path.tolist() == [[1, 1]] and r.cost == 0.0 and r.ticks == 1


def test_field_engine_refuses_metrics_it_cannot_realise_as_delays():
    with pytest.raises(ValueError, match=r"^metric: the field realises move costs"):
        plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2), metric="octile", engine="field")
    with pytest.raises(ValueError, match="lta_noise_model"):
        plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2), engine="relaxation", lta_noise_bits=3)
    with pytest.raises(ValueError, match="sta_noise_bits"):
        plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2), engine="exact", sta_noise_bits=3)
    with pytest.raises(ValueError, match="metric"):
        plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2), metric="octile", lta_noise_bits=3)


@pytest.fixture(scope="module")
def paper():
    return paper_setup(seed=0)


@pytest.mark.parametrize(
    "noise",
    [
        dict(selection_noise_bits=40),
        dict(lta_noise_bits=40),
        dict(lta_noise_bits=40, lta_noise_model="readout"),
        dict(sta_noise_bits=40),
        dict(selection_noise_bits=40, lta_noise_bits=40, sta_noise_bits=40, replan=True),
    ],
)
def test_huge_dynamic_range_reproduces_the_noise_free_plan(paper, noise):
    free, start, goal = paper
    clean = plan(free, start, goal, engine="field")
    noisy = plan(free, start, goal, seed=4, **noise)
    # the tiny noise only breaks ties between equally short moves: same cost, maybe other cells
    assert_legal(noisy.path, free, metric_kernel("chebyshev"), True)
    assert len(noisy.path) == len(clean.path) and tuple(noisy.path[-1]) == goal
    assert (noisy.reached, noisy.cost, noisy.ticks, noisy.replans) == (
        True,
        clean.cost,
        clean.ticks,
        0,
    )
    np.testing.assert_allclose(noisy.lta, clean.lta, atol=1e-6)


def test_selection_noise_minus_3_bits_walks_longer_but_reaches_the_goal(paper):
    free, start, goal = paper
    clean = plan(free, start, goal)
    for seed in range(3):
        noisy = plan(free, start, goal, selection_noise_bits=-3, seed=seed)
        assert noisy.reached and tuple(noisy.path[-1]) == goal
        assert noisy.cost > clean.cost
        assert_legal(noisy.path, free, metric_kernel("chebyshev"), True)
    again = plan(free, start, goal, selection_noise_bits=-3, seed=2)
    np.testing.assert_array_equal(again.path, noisy.path)  # seeded


def test_zero_bit_lta_state_noise_makes_spurious_maxima_and_early_stops(paper):
    free, start, goal = paper
    field = NeuralField(free, goal, lta_noise_bits=0, seed=0)
    assert field.run_until_active(start)
    assert count_spurious_maxima(field.lta, free, goal, reached=field.reached) > 50
    clean = NeuralField(free, goal)
    clean.run_until_active(start)
    assert count_spurious_maxima(clean.lta, free, goal, reached=clean.reached) == 0
    r = plan(free, start, goal, lta_noise_bits=0, seed=0)
    assert r.engine == "field" and not r.reached and r.stop != goal
    assert "spurious maximum" in r.reason


@pytest.mark.slow
def test_replanning_raises_the_success_rate_under_zero_bit_lta_noise(paper):
    free, start, goal = paper
    seeds = range(20)
    once = [plan(free, start, goal, lta_noise_bits=0, seed=s) for s in seeds]
    again = [
        plan(free, start, goal, lta_noise_bits=0, seed=s, replan=True, max_replans=600)
        for s in seeds
    ]
    dist = exact_distance(free, goal)
    rate_once = np.mean([r.reached for r in once])
    rate_again = np.mean([r.reached for r in again])
    assert rate_again >= rate_once + 0.5, (rate_once, rate_again)
    for r in again:
        assert r.replans == len(r.early_stops)
        assert r.path[0].tolist() == list(start)
        assert_legal(r.path, free, metric_kernel("chebyshev"), True)
    # each early stop is, on average, closer to the goal than the start was
    stops = [dist[c] for r in again for c in r.early_stops]
    assert np.mean(stops) < dist[start]


def test_step_limit_stops_the_robot_with_a_reason(paper):
    free, start, goal = paper
    r = plan(free, start, goal, max_steps=10)
    assert not r.reached and len(r.path) == 11 and r.reason == "step limit of 10 steps reached"


def test_to_dict_is_json_ready(paper):
    free, start, goal = paper
    r = plan(
        free, start, goal, metric="octile", lta_noise_bits=3, lta_noise_model="readout", seed=1
    )
    d = r.to_dict(include_lta=True)
    text = json.dumps(d, allow_nan=False)
    back = json.loads(text)
    assert back["path"][0] == list(start) and back["engine"] == "exact"
    assert back["lta"][0][0] is None or isinstance(back["lta"][0][0], float)
    assert sum(v is None for row in back["lta"] for v in row) == int((~free).sum()) + int(
        np.isinf(exact_distance(free, goal))[free].sum()
    )
    assert "lta" not in r.to_dict()
    assert set(r.to_dict()) == {
        "reached",
        "path",
        "cost",
        "ticks",
        "engine",
        "replans",
        "stop",
        "reason",
        "early_stops",
        "warnings",
    }
    assert isinstance(r, PlanResult)
    with pytest.raises(AttributeError):
        r.cost = 0.0  # frozen


def test_a_field_below_the_inhibition_bound_says_so_in_its_warnings():
    free = np.ones((6, 6), dtype=bool)
    assert NeuralField(free, (0, 0)).warnings == []
    low = NeuralField(free, (0, 0), inhibition=9.0)
    assert len(low.warnings) == 1 and low.warnings[0].startswith("inhibition: A = 9 is below")
    r = plan(free, (0, 0), (5, 5), engine="field", inhibition=9.0)
    assert r.warnings == low.warnings and r.to_dict()["warnings"] == low.warnings
    assert plan(free, (0, 0), (5, 5), engine="field").warnings == []


def test_an_engine_in_the_table_is_one_function_and_may_route_by_itself(monkeypatch):
    # the pipeline's contract for followers (A*, costs): an engine is a function in
    # ENGINE_TABLE; one that returns a path (and no LTA) skips the controller
    from neurofield.core import _constants, _engines, _options, _plan

    def straight(problem, cell, memo):
        path = np.array([cell, (0, 1), problem.goals[0]], dtype=np.int64)
        return _engines.Reading(lta=None, ticks=None, path=path, cost=2.0)

    table = {**_engines.ENGINE_TABLE, "toy": _engines.Engine(straight, any_metric=True)}
    monkeypatch.setattr(_plan, "ENGINE_TABLE", table)
    monkeypatch.setattr(_options, "ENGINES", (*_constants.ENGINES, "toy"))
    r = plan(np.ones((1, 3), dtype=bool), (0, 0), (0, 2), engine="toy")
    assert (r.reached, r.engine, r.cost, r.ticks, r.lta) == (True, "toy", 2.0, None, None)
    assert r.path.tolist() == [[0, 0], [0, 1], [0, 2]] and r.reason is None
    with pytest.raises(ValueError, match=r"^engine must be one of"):
        plan(np.ones((1, 3), dtype=bool), (0, 0), (0, 2), engine="other")
