"""The ``"hybrid"`` engine (weighted A* and analytic expansions, nav2 Smac's shortcuts): every
path it returns is collision-free under the independent polygon test, continuous in pose and
bounded in curvature, and costs at most ``heuristic_weight`` times the lattice optimum that
an independent Dijkstra finds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from neurofield.core.vehicle import Vehicle, lattice_edges
from vehiclesupport import dijkstra_to, footprint_hits, place, polygon_hits, wrap

SMALL = dict(length=0.1, width=0.06, turning_radius=0.15)
KINDS = {
    "forward": {},
    "reverse": dict(reverse=True),
    "penalties": dict(reverse=True, reverse_penalty=1.5, direction_change_penalty=0.04),
}


def flat_index(space, state, gear=0):
    h, w, b = space.free.shape
    return ((gear * h + state[0]) * w + state[1]) * b + state[2]


def independent_cost(space, start, goal):
    """The lattice optimum [m] by heapq Dijkstra over the explicit edges."""
    src, dst, delay, n = lattice_edges(space)
    goals = [flat_index(space, goal, g) for g in range(space.gears)]
    dist = dijkstra_to(n, src, dst, delay, goals)
    best = min(dist[flat_index(space, start, g)] for g in range(space.gears))
    return best * space.resolution / space.ticks_per_cell


def check_hybrid_path(space, r, start, goal, polygon=None):
    """Continuity, curvature, the ends, and no footprint on a blocked cell at any pose."""
    v = space.vehicle
    res = space.resolution
    poses = r.poses
    assert r.reached and poses.shape[1] == 3 and len(r.reverse) == len(poses)
    sx, sy, sth = space.pose(start)
    assert poses[0, :2].tolist() == pytest.approx([sx, sy], abs=1e-9)
    assert wrap(poses[0, 2] - sth) == pytest.approx(0, abs=1e-9)
    gx, gy, gth = space.pose(goal)
    assert poses[-1, :2].tolist() == pytest.approx([gx, gy], abs=1e-6)
    assert wrap(poses[-1, 2] - gth) == pytest.approx(0, abs=1e-6)
    assert tuple(int(c) for c in r.states[-1]) == tuple(goal)
    step = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    turn = np.abs(np.diff(poses[:, 2]))  # theta is continuous along the path
    assert np.all(step <= res / 4 + 1e-9)  # samples at most res / 4 of arc apart
    assert np.all(turn <= res / 4 / v.turning_radius + 1e-9)  # curvature <= 1 / R
    # on a straight the heading does not move; on an arc it turns by the arc length / R
    assert np.all(turn <= step / v.turning_radius * (1 + 1e-3) + 1e-9)
    if not v.reverse:
        assert not r.reverse.any()
    for pose in poses:
        if polygon is None:
            assert footprint_hits(space.grid, pose, v.length, v.width, res, space.origin) == []
        else:
            assert polygon_hits(space.grid, place(polygon, pose), res, space.origin) == []
    assert r.length == pytest.approx(float(step.sum()), rel=3e-3, abs=1e-9)
    assert r.cost >= r.length - 1e-9


@st.composite
def problems(draw):
    return (
        draw(st.integers(6, 14)),
        draw(st.integers(6, 14)),
        draw(st.integers(0, 2**31 - 1)),
        draw(st.sampled_from([0.0, 0.03, 0.08])),
        draw(st.sampled_from(sorted(KINDS))),
        draw(st.sampled_from([8, 16])),
        draw(st.sampled_from([1.0, 1.5, 2.0, 3.0])),
        draw(st.booleans()),
        draw(st.sampled_from([None, 3.0, 20.0])),  # no cost grid, or costs in [1, top]
    )


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_hybrid_paths_are_collision_free_and_within_the_weight_of_the_optimum(problem):
    h, w, seed, density, kind, headings, weight, analytic, top = problem
    rng = np.random.default_rng(seed)
    free = rng.random((h, w)) >= density
    cost = None if top is None else 1.0 + (top - 1.0) * rng.random((h, w))
    car = Vehicle(**SMALL, headings=headings, **KINDS[kind])
    space = car.cspace(free, resolution=0.05, cost=cost, ticks_per_cell=10)
    states = [tuple(int(v) for v in s) for s in np.argwhere(space.free)]
    if len(states) < 2:
        return
    i, j = rng.choice(len(states), 2, replace=False)
    start, goal = states[i], states[j]
    want = independent_cost(space, start, goal)
    r = space.plan(
        space.pose(start),
        space.pose(goal),
        "hybrid",
        heuristic_weight=weight,
        analytic_expansion=analytic,
    )
    assert r.engine == "hybrid" and r.weight == weight
    if not r.reached:
        assert math.isinf(want)  # it misses no goal the lattice reaches
        return
    assert r.cost <= weight * want + 1e-9
    check_hybrid_path(space, r, start, goal)
    curve = [p for p in r.primitives if p.get("analytic")]
    assert curve or math.isfinite(want)  # off the lattice a curve may reach where it cannot
    assert analytic or not curve
    assert r.optimal == (weight == 1.0 and not curve)
    if r.optimal:
        assert r.cost == pytest.approx(want, abs=1e-12)
    # the curve's moves come last, and they are the path's tail
    assert all(p.get("analytic") for p in r.primitives[len(r.primitives) - len(curve) :])


def open_space(reverse=False, **kw):
    car = Vehicle(0.5, 0.3, 1.0, reverse=reverse, headings=72, **kw)
    return car.cspace(np.ones((40, 60), bool), resolution=0.05)


@pytest.mark.parametrize("reverse", [False, True])
def test_on_an_empty_map_the_analytic_curve_ends_the_search_at_once(reverse):
    space = open_space(reverse)
    a, b = (0.5, 0.5, 0.0), (2.5, 1.5, math.pi / 2)
    exact = space.plan(a, b, "astar")
    r = space.plan(a, b, "hybrid", heuristic_weight=1.5)
    assert r.expansions == 1 and r.analytic_tries == 1  # the start's own curve
    assert [p["analytic"] for p in r.primitives] == [True, True]  # no lattice move
    assert "".join(p["word"] for p in r.primitives) == "SL"  # straight, then a left arc
    assert r.primitives[-1]["end"] == space.snap(b)[2]
    assert not r.optimal and r.weight == 1.5
    assert r.cost <= exact.cost  # the obstacle-free shortest curve, off the lattice
    check_hybrid_path(space, r, space.snap(a), space.snap(b))
    without = space.plan(a, b, "hybrid", heuristic_weight=1.5, analytic_expansion=False)
    assert without.analytic_tries == 0 and without.expansions > r.expansions
    assert not any(p.get("analytic") for p in without.primitives)


def wall():
    """A 3 x 5 m map with a wall from the top down to 1.25 m above the bottom, and poses
    either side of it: the straight curve between them crosses the wall."""
    free = np.ones((60, 100), bool)
    free[0:35, 48:52] = False
    return free, (0.6, 2.4, 0.0), (4.4, 2.4, 0.0)


def test_a_curve_through_a_wall_is_refused_and_the_search_goes_round():
    free, a, b = wall()
    space = Vehicle(0.5, 0.3, 0.5, headings=72).cspace(free, resolution=0.05)
    r = space.plan(a, b, "hybrid", heuristic_weight=2.0)
    assert r.reached and r.analytic_tries > 1  # the first curves hit the wall
    assert any(not p.get("analytic") for p in r.primitives)
    check_hybrid_path(space, r, space.snap(a), space.snap(b))
    assert r.cost <= 2.0 * space.plan(a, b, "astar").cost + 1e-9


def test_a_polygon_footprint_takes_curves_clear_of_obstacles_too():
    outline = [(-0.25, -0.15), (0.25, -0.15), (0.35, 0.0), (0.25, 0.15), (-0.25, 0.15)]
    car = Vehicle(turning_radius=0.5, headings=72, footprint=outline)
    free, a, b = wall()
    space = car.cspace(free, resolution=0.05)
    for analytic in (True, False):
        r = space.plan(a, b, "hybrid", heuristic_weight=2.0, analytic_expansion=analytic)
        check_hybrid_path(space, r, space.snap(a), space.snap(b), polygon=outline)


def test_the_exact_engines_say_they_are_optimal():
    space = open_space()
    for engine in ("exact", "astar", "field"):
        r = space.plan((0.5, 0.5, 0.0), (1.5, 1.0, 0.0), engine)
        assert r.optimal and r.weight == 1.0 and r.analytic_tries == 0
        d = r.to_dict()
        assert d["optimal"] is True and d["weight"] == 1.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(heuristic_weight=0.5), "heuristic_weight must be in"),
        (dict(heuristic_weight=math.nan), "heuristic_weight must be in"),
        (dict(heuristic_weight=1000.0), "heuristic_weight must be in"),
        (dict(heuristic_weight="2"), "heuristic_weight must be a number"),
        (dict(heuristic_weight=True), "heuristic_weight must be a number"),
        (dict(analytic_expansion="yes"), "analytic_expansion"),
    ],
)
def test_bad_hybrid_arguments_are_value_errors_naming_them(kwargs, match):
    with pytest.raises(ValueError, match=match):
        open_space().plan((0.5, 0.5, 0.0), (1.5, 1.0, 0.0), "hybrid", **kwargs)


@pytest.mark.parametrize("name", ["heuristic_weight", "analytic_expansion"])
def test_the_exact_engines_refuse_the_hybrid_arguments(name):
    value = 2.0 if name == "heuristic_weight" else True
    with pytest.raises(ValueError, match=f"{name}: needs engine='hybrid', not 'astar'"):
        open_space().plan((0.5, 0.5, 0.0), (1.5, 1.0, 0.0), "astar", **{name: value})


def test_a_goal_without_tolerance_is_its_own_state_as_the_tolerance_mask_finds_it():
    free = np.ones((30, 40), bool)
    free[10:20, 15:25] = False
    space = Vehicle(0.5, 0.3, 1.0, headings=72).cspace(free, resolution=0.05)
    _h, w, bins = space.free.shape
    for state in [(5, 5, 0), (15, 20, 7), (25, 35, 71), (12, 12, 18), (2, 30, 40)]:
        pose = space.pose(state)
        fast = space.goal_states(pose)
        masked = space.goal_states(pose, position_tolerance=1e-13)  # the mask, same state
        assert fast.tolist() == masked.tolist()
        flat = (state[0] * w + state[1]) * bins + state[2]
        assert fast.tolist() == ([flat] if space.free[state] else [])


def test_a_curve_over_a_cost_grid_is_charged_the_costs_it_crosses():
    cost = np.ones((40, 60))
    cost[:, 30:] = 5.0  # x >= 1.5 m costs 5 a metre
    car = Vehicle(0.5, 0.3, 1.0, headings=72)
    space = car.cspace(np.ones((40, 60), bool), resolution=0.05, cost=cost)
    a, b = (0.525, 1.025, 0.0), (2.525, 1.025, 0.0)  # cell centres, one row, 2 m apart
    r = space.plan(a, b, "hybrid", heuristic_weight=3.0)  # the 2-D bound is weak on costs
    assert [p["word"] for p in r.primitives] == ["S"] and r.primitives[0]["analytic"]
    # 0.975 m at cost 1, then 1.025 m at cost 5 (the boundary is at x = 1.5)
    assert r.cost == pytest.approx(0.975 + 5 * 1.025, abs=1e-6)
    exact = space.plan(a, b, "exact")
    assert exact.cost == pytest.approx(r.cost, abs=1e-3)  # the lattice's straight moves
