"""Planning on the heading lattice: the engines agree, the field's LTA theorem holds on the
lattice, and every returned path is continuous, bounded in curvature and collision-free
under an independent polygon test."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from neurofield.core.vehicle import Vehicle, lattice_edges, reference_field
from neurofield.core.vehicle._dubins import dubins_length
from neurofield.core.vehicle._reeds_shepp import reeds_shepp_length
from vehiclesupport import dijkstra_to, footprint_hits, wrap

SMALL = dict(length=0.1, width=0.06, turning_radius=0.15)


def check_path(space, r, start_state, goal_states):
    """Every contract property of a reached path (docs/design.md §11.3), independently."""
    v = space.vehicle
    res = space.resolution
    poses = r.poses
    assert r.reached
    assert poses.ndim == 2 and poses.shape[1] == 3 and poses.dtype == np.float64
    assert r.reverse.shape == (len(poses),) and r.reverse.dtype == bool
    assert poses[0].tolist() == pytest.approx([*list(space.pose(start_state))[:2], poses[0, 2]])
    assert wrap(poses[0, 2] - space.pose(start_state)[2]) == pytest.approx(0, abs=1e-9)
    end = tuple(int(v) for v in r.states[-1])
    assert end in goal_states
    gx, gy, gth = space.pose(end)
    assert poses[-1, :2].tolist() == pytest.approx([gx, gy], abs=1e-9)
    assert wrap(poses[-1, 2] - gth) == pytest.approx(0, abs=1e-9)
    step = np.hypot(*np.diff(poses[:, :2], axis=0).T)
    turn = np.abs(np.diff(poses[:, 2]))  # continuous theta: no wrapping needed
    assert np.all(step <= res / 2 + 1e-12)
    assert np.all(turn <= step / v.turning_radius * (1 + 1e-6) + 1e-12 + space.bin_width)
    # tighter than the contract: the samples are at most res / 4 of arc apart
    assert np.all(turn <= res / 4 / v.turning_radius + 1e-9)
    if not v.reverse:
        assert not r.reverse.any()
    for pose in poses:
        assert footprint_hits(space.grid, pose, v.length, v.width, res, space.origin) == []
    length = float(step.sum())
    assert r.length == pytest.approx(length, rel=3e-3, abs=1e-9)
    assert r.cost >= r.length - 1e-9
    for a, b in zip(r.states[:-1], r.states[1:], strict=True):
        assert space.free[tuple(a)] and space.free[tuple(b)]


def free_states_list(space):
    return [tuple(int(v) for v in s) for s in np.argwhere(space.free)]


def flat_index(space, state, gear=0):
    h, w, b = space.free.shape
    return ((gear * h + state[0]) * w + state[1]) * b + state[2]


def independent_cost(space, start, goal):
    """The lattice cost [m] by heapq Dijkstra over the explicit edges."""
    src, dst, delay, n = lattice_edges(space)
    goals = [flat_index(space, goal, g) for g in range(space.gears)]
    dist = dijkstra_to(n, src, dst, delay, goals)
    best = min(dist[flat_index(space, start, g)] for g in range(space.gears))
    return best * space.resolution / space.ticks_per_cell


@st.composite
def problems(draw):
    h = draw(st.integers(6, 14))
    w = draw(st.integers(6, 14))
    seed = draw(st.integers(0, 2**31 - 1))
    density = draw(st.sampled_from([0.0, 0.02, 0.05]))
    kind = draw(st.sampled_from(["forward", "reverse", "penalties"]))
    headings = draw(st.sampled_from([8, 16]))
    return h, w, seed, density, kind, headings


def make_space(h, w, seed, density, kind, headings, ticks_per_cell=10):
    rng = np.random.default_rng(seed)
    free = rng.random((h, w)) >= density
    extra = {
        "forward": {},
        "reverse": dict(reverse=True),
        "penalties": dict(reverse=True, reverse_penalty=1.5, direction_change_penalty=0.04),
    }[kind]
    car = Vehicle(**SMALL, headings=headings, **extra)
    return car.cspace(free, resolution=0.05, ticks_per_cell=ticks_per_cell), rng


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_engines_agree_with_an_independent_dijkstra_on_random_maps(problem):
    space, rng = make_space(*problem)
    states = free_states_list(space)
    if len(states) < 2:
        return
    i, j = rng.choice(len(states), 2, replace=False)
    start, goal = states[i], states[j]
    want = independent_cost(space, start, goal)
    results = {
        e: space.plan(space.pose(start), space.pose(goal), engine=e)
        for e in ("exact", "astar", "field", "auto")
    }
    for e, r in results.items():
        assert r.reached == math.isfinite(want), e
        if r.reached:
            assert r.cost == pytest.approx(want, abs=1e-12), e
            check_path(space, r, start, {goal})
        else:
            assert r.reason and r.poses.shape == (0, 3) and math.isinf(r.cost)
    assert results["auto"].engine == "astar"


@pytest.mark.parametrize("kind", ["forward", "reverse", "penalties"])
@pytest.mark.parametrize("seed", [0, 1])
def test_field_lta_is_n_minus_the_lattice_cost_at_every_tick(kind, seed):
    space, _rng = make_space(14, 16, seed, 0.02, kind, 8, ticks_per_cell=3)
    src, dst, delay, n = lattice_edges(space)
    states = free_states_list(space)
    goal = min(states, key=lambda s: (abs(s[0] - 7) + abs(s[1] - 8), s))
    goals = [flat_index(space, goal, g) for g in range(space.gears)]
    dist = dijkstra_to(n, src, dst, delay, goals)
    finite = dist[np.isfinite(dist)]
    assert finite.size > 20  # a wave worth checking
    ticks = int(finite.max()) + 3
    out = reference_field(n, src, dst, delay, goals, ticks)
    heard = np.bincount(src, minlength=n).max()
    assert out["inhibition"] == heard + 2.0
    for t in range(ticks + 1):
        expect = np.where(np.isfinite(dist), np.maximum(0.0, t - dist), 0.0)
        assert np.array_equal(out["lta"][t], expect), t
        # the STA closed form: active iff D < t and t - 1 - D even
        d0 = np.where(np.isfinite(dist), dist, 0)
        on = np.isfinite(dist) & (dist < t) & ((t - 1 - d0) % 2 == 0)
        assert np.array_equal(out["active"][t], on), t
    # the compiled wave's firing ticks are the same D
    d = space.cost_to_goal(space.pose(goal)) * space.ticks_per_cell / space.resolution
    by_state = dist.reshape(space.gears, *space.free.shape).min(axis=0)
    assert np.array_equal(np.isinf(d), np.isinf(by_state))
    assert np.allclose(d[np.isfinite(d)], by_state[np.isfinite(by_state)], rtol=0, atol=1e-9)


@pytest.mark.parametrize("kind", ["forward", "penalties"])
@pytest.mark.parametrize("seed", [0, 3])
def test_a_kept_field_is_the_same_plan_and_the_whole_wave(kind, seed):
    # keep_field runs the field's wave to its end once: the same path and ticks as the
    # wave stopped at the start, and the array cost_to_goal's second wave gives
    space, _rng = make_space(12, 14, seed, 0.04, kind, 8)
    states = free_states_list(space)
    middle = sorted(states, key=lambda s: (abs(s[0] - 6) + abs(s[1] - 7), s))
    for cand in middle:  # a goal near the middle that many states reach
        goal = space.pose(cand)
        to_goal = space.cost_to_goal(goal)
        if np.isfinite(to_goal).sum() > 100:
            break
    far = max(
        states,
        key=lambda s: (np.isfinite(to_goal[s]), to_goal[s] if np.isfinite(to_goal[s]) else 0),
    )
    start = space.pose(far)  # the farthest state with a way to the goal
    stopped = space.plan(start, goal, engine="field")
    kept = space.plan(start, goal, engine="field", keep_field=True)
    assert stopped.cost_field is None
    assert np.array_equal(kept.cost_field, to_goal)
    assert kept.reached == stopped.reached and kept.ticks == stopped.ticks
    assert kept.expansions >= stopped.expansions  # every neuron the wave fires, to its end
    assert stopped.reached  # these maps have a way: the paths are compared
    assert kept.cost == stopped.cost and np.array_equal(kept.poses, stopped.poses)
    assert kept.cost_field[far] == pytest.approx(kept.cost, abs=1e-9) and kept.cost > 0
    assert space.plan(start, goal, engine="astar", keep_field=True).cost_field is None


@pytest.mark.parametrize("delay", [1, 2, 5])
def test_the_reference_needs_the_bound_on_a_star_of_couplings(delay):
    """The tight case of docs/cost_field.md on an explicit graph: a goal hearing K
    neighbours that all fire together keeps firing below K + 2y, and is right at it."""
    k = 6
    src = np.array([0] * k + list(range(1, k + 1)))
    dst = np.array(list(range(1, k + 1)) + [0] * k)
    delays = np.full(2 * k, delay)
    dist = np.array([0.0] + [float(delay)] * k)
    ticks = 4 * delay + 6
    at = reference_field(k + 1, src, dst, delays, [0], ticks)
    assert at["inhibition"] == k + 2
    below = reference_field(k + 1, src, dst, delays, [0], ticks, inhibition=0.75 * (k + 2))
    expect = np.maximum(0.0, ticks - dist)
    assert np.array_equal(at["lta"][ticks], expect)
    assert not np.array_equal(below["lta"][ticks], expect)


@pytest.mark.parametrize("reverse", [False, True])
def test_the_astar_bounds_never_exceed_the_cost_to_go(reverse):
    rng = np.random.default_rng(5)
    free = rng.random((20, 24)) > 0.03
    car = Vehicle(**SMALL, reverse=reverse, headings=16)
    space = car.cspace(free, resolution=0.05, ticks_per_cell=10)
    goal = min(free_states_list(space), key=lambda s: (abs(s[0] - 10) + abs(s[1] - 12), s))
    cost = space.cost_to_goal(space.pose(goal))
    flat = space.flat_bound([goal[:2]]) * space.resolution  # its kappas included
    reach = np.isfinite(cost)
    assert reach.sum() > 100
    assert np.all(flat[:, :, None].repeat(16, 2)[reach] <= cost[reach] + 1e-12)
    r = car.turning_radius
    gx, gy, gth = space.pose(goal)
    for s in np.argwhere(reach)[::7]:
        x, y, th = space.pose(s)
        if reverse:
            bound = reeds_shepp_length(x, y, th, gx, gy, gth, r)
        else:
            bound = dubins_length(x, y, th, gx, gy, gth, r)
        assert bound <= cost[tuple(s)] + 1e-9


@pytest.fixture(scope="module")
def wall_map():
    free = np.ones((60, 80), bool)
    free[10:50, 38:42] = False
    return free


@pytest.mark.parametrize(
    "extra", [{}, dict(reverse=True), dict(reverse=True, direction_change_penalty=0.5)]
)
def test_the_contract_car_drives_around_a_wall(wall_map, extra):
    car = Vehicle(length=0.5, width=0.3, turning_radius=1.0, headings=72, **extra)
    space = car.cspace(wall_map, resolution=0.05, origin=(0.0, 0.0))
    assert space.free.shape == (60, 80, 72) and space.free.dtype == bool
    start, goal = (0.5, 0.5, 0.0), (3.5, 2.5, math.pi / 2)
    costs = set()
    for engine in ("exact", "astar", "field"):
        r = space.plan(start, goal, engine=engine)
        check_path(space, r, space.snap(start), {space.snap(goal)})
        costs.add(round(r.cost, 12))
        json.dumps(r.to_dict())
    assert len(costs) == 1


def test_a_car_in_a_dead_end_must_back_out():
    free = np.zeros((20, 30), bool)
    free[8:12, 2:28] = True  # a corridor 4 cells wide
    free[2:18, 22:28] = True  # an open bay at its right end
    start = (0.025 * 2 + 0.1, 0.5, 0.0)
    forward = Vehicle(**SMALL, headings=16).cspace(free, resolution=0.05)
    goal = (0.2, 0.5, math.pi)  # the same corridor, facing the other way
    r = forward.plan(start, goal)
    backing = Vehicle(**SMALL, reverse=True, headings=16).cspace(free, resolution=0.05)
    rb = backing.plan(start, goal)
    assert rb.reached and rb.reverse.any()
    check_path(backing, rb, backing.snap(start), {backing.snap(goal)})
    if r.reached:  # the bay may allow a forward turn; then backing is no dearer
        assert rb.cost <= r.cost + 1e-12


def test_a_goal_tolerance_ends_the_path_inside_it(wall_map):
    car = Vehicle(length=0.5, width=0.3, turning_radius=1.0, headings=72)
    space = car.cspace(wall_map, resolution=0.05)
    start, goal = (0.5, 0.5, 0.0), (3.5, 2.5, math.pi / 2)
    exact = space.plan(start, goal)
    costs = set()
    for engine in ("exact", "astar", "field"):
        r = space.plan(start, goal, engine, position_tolerance=0.2, heading_tolerance=0.3)
        x, y, th = r.poses[-1]
        assert math.hypot(x - 3.5, y - 2.5) <= 0.2 + 1e-9
        assert abs(wrap(th - math.pi / 2)) <= 0.3 + 1e-9
        assert r.cost <= exact.cost
        goals = {
            tuple(int(v) for v in np.unravel_index(g, space.free.shape))
            for g in space.goal_states(goal, 0.2, 0.3)
        }
        check_path(space, r, space.snap(start), goals)
        costs.add(round(r.cost, 12))
    assert len(costs) == 1


def test_the_snap_is_reported():
    car = Vehicle(**SMALL, headings=16)
    space = car.cspace(np.ones((10, 10), bool), resolution=0.05)
    r = space.plan((0.21, 0.26, 0.1), (0.4, 0.3, 1.6))
    assert r.start["state"] == [4, 4, 0]
    assert r.start["snapped"] == pytest.approx([0.225, 0.275, 0.0])
    assert r.start["offset"] == pytest.approx(math.hypot(0.015, 0.015))
    assert r.start["heading_offset"] == pytest.approx(0.1)
    assert r.goal["state"] == [4, 8, 4]
    assert r.goal["heading_offset"] == pytest.approx(abs(1.6 - math.pi / 2))


def test_unreachable_goals_give_a_typed_result():
    free = np.ones((10, 20), bool)
    free[:, 9:11] = False
    space = Vehicle(**SMALL, headings=8).cspace(free, resolution=0.05)
    for engine in ("exact", "astar", "field"):
        r = space.plan((0.1, 0.25, 0.0), (0.9, 0.25, 0.0), engine=engine)
        assert not r.reached and math.isinf(r.cost) and r.reason
        assert r.to_dict()["cost"] is None


def test_the_nav_path_carries_the_heading_as_a_quaternion(wall_map):
    space = Vehicle(0.5, 0.3, 1.0).cspace(wall_map, resolution=0.05)
    r = space.plan((0.5, 0.5, 0.0), (3.5, 2.5, math.pi / 2))
    msg = r.to_nav_path("odom")
    assert msg["header"]["frame_id"] == "odom"
    assert len(msg["poses"]) == len(r.poses)
    for m, (x, y, th) in zip(msg["poses"], r.poses, strict=True):
        p, q = m["pose"]["position"], m["pose"]["orientation"]
        assert (p["x"], p["y"], p["z"]) == (x, y, 0.0)
        assert q["x"] == q["y"] == 0.0 and q["w"] >= 0
        assert q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0)
        assert wrap(2 * math.atan2(q["z"], q["w"]) - th) == pytest.approx(0, abs=1e-9)
    json.dumps(msg)


def test_plan_refuses_bad_poses_naming_them():
    free = np.ones((10, 10), bool)
    free[0:3, 0:3] = False
    space = Vehicle(**SMALL, headings=8).cspace(free, resolution=0.05)
    ok = (0.3, 0.2, 0.0)
    cases = [
        (((0.6, 0.2, 0.0), ok), r"^start: \(0\.6, 0\.2\) is off the map"),
        ((ok, (0.3, -0.01, 0.0)), r"^goal: \(0\.3, -0\.01\) is off the map"),
        (((0.05, 0.45, 0.0), ok), r"^start: the footprint at .* is on an obstacle"),
        (((0.18, 0.38, 0.0), ok), r"^start: the footprint at .* touches an obstacle"),
        ((ok, (0.01, 0.3, 0.0)), r"^goal: the footprint"),
        (((0.3, 0.2), ok), r"^start must be a pose"),
        ((ok, (0.3, "a", 0.0)), r"^goal\[1\] must be a number"),
        ((ok, (0.3, 0.2, float("inf"))), r"^goal\[2\] must be a finite number"),
    ]
    for (start, goal), pattern in cases:
        with pytest.raises(ValueError, match=pattern):
            space.plan(start, goal)
    with pytest.raises(ValueError, match=r"^engine must be one of"):
        space.plan(ok, ok, engine="rrt")


def test_a_footprint_that_fits_nowhere_is_named():
    free = np.ones((4, 40), bool)
    space = Vehicle(0.5, 0.3, 1.0).cspace(free, resolution=0.05)  # 6 cells wide, map 4
    assert not space.free.any()
    with pytest.raises(ValueError, match=r"^vehicle: a 0\.5 x 0\.3 m footprint fits nowhere"):
        space.plan((0.5, 0.1, 0.0), (1.5, 0.1, 0.0))
