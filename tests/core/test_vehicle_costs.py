"""The heading lattice on a cost grid: a move costs its centre's arc length weighted by the
cells it passes, per start state; the engines agree with an independent Dijkstra over
independently priced moves, the field's LTA theorem holds with those per-state delays, and
the A* bounds stay admissible and consistent."""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from neurofield.core.vehicle import Vehicle, lattice_edges, reference_field
from neurofield.core.vehicle._dubins import dubins_length
from neurofield.core.vehicle._reeds_shepp import reeds_shepp_length
from neurofield.core.vehicle._space import MAX_COST
from vehiclesupport import dijkstra_to, move_charge

SMALL = dict(length=0.1, width=0.06, turning_radius=0.15)
KINDS = {
    "forward": {},
    "reverse": dict(reverse=True),
    "penalties": dict(reverse=True, reverse_penalty=1.5, direction_change_penalty=0.04),
}


def make(h, w, seed, density, kind, headings, *, ticks_per_cell=10, dear=4.0):
    rng = np.random.default_rng(seed)
    free = rng.random((h, w)) >= density
    # fractional costs: no move's charge lands on a whole tick by accident
    cost = 1.0 + rng.random((h, w)) * dear
    cost[rng.random((h, w)) < 0.3] = 1.0
    car = Vehicle(**SMALL, headings=headings, **KINDS[kind])
    space = car.cspace(free, resolution=0.05, cost=cost, ticks_per_cell=ticks_per_cell)
    return space, free, cost, rng


def decode(space, s):
    h, w, b = space.free.shape
    gear, rest = divmod(int(s), h * w * b)
    cell, hb = divmod(rest, b)
    return gear, cell // w, cell % w, hb


def flat_index(space, state, gear=0):
    h, w, b = space.free.shape
    return ((gear * h + state[0]) * w + state[1]) * b + state[2]


def expected_delays(space, free, cost):
    """Per edge of ``lattice_edges``, the ticks priced independently (``move_charge``)."""
    src, dst, delay, _n = lattice_edges(space)
    v = space.vehicle
    radius = v.turning_radius / space.resolution
    weighted = np.where(free, cost, 1.0)
    q = space.ticks_per_cell
    change = math.ceil(v.direction_change_penalty / space.resolution * q - 1e-9)
    got = defaultdict(list)
    want = defaultdict(list)
    for a, b, d in zip(src.tolist(), dst.tolist(), delay.tolist(), strict=True):
        got[(a, b)].append(d)
    for a, b in got:
        g0, r0, c0, b0 = decode(space, a)
        g1, r1, c1, b1 = decode(space, b)
        for p in space.primitives:
            if (p.start, p.end, -p.dy, p.dx) != (b0, b1, r1 - r0, c1 - c0):
                continue
            if space.gears == 2 and int(p.reverse) != g1:
                continue
            pen = v.reverse_penalty if p.reverse else 1.0
            ticks = max(1, math.ceil(q * pen * move_charge(p, r0, c0, weighted, radius) - 1e-9))
            want[(a, b)].append(ticks + (change if space.gears == 2 and g0 != g1 else 0))
    return {k: sorted(v) for k, v in got.items()}, {k: sorted(v) for k, v in want.items()}


@st.composite
def problems(draw):
    return (
        draw(st.integers(6, 12)),
        draw(st.integers(6, 12)),
        draw(st.integers(0, 2**31 - 1)),
        draw(st.sampled_from([0.0, 0.03])),
        draw(st.sampled_from(sorted(KINDS))),
        draw(st.sampled_from([8, 16])),
    )


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_every_move_costs_its_arc_weighted_by_the_cells_its_centre_passes(problem):
    space, free, cost, _rng = make(*problem)
    got, want = expected_delays(space, free, cost)
    assert got == want
    # the cost grid prices moves, it does not change which are usable
    plain = space.vehicle.cspace(free, resolution=0.05, ticks_per_cell=10)
    src, dst, _d, _n = lattice_edges(plain)
    assert set(zip(src.tolist(), dst.tolist(), strict=True)) == set(got)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problems())
def test_engines_agree_with_an_independent_dijkstra_on_cost_grids(problem):
    space, _free, _cost, rng = make(*problem)
    states = [tuple(int(v) for v in s) for s in np.argwhere(space.free)]
    if len(states) < 2:
        return
    i, j = rng.choice(len(states), 2, replace=False)
    start, goal = states[i], states[j]
    src, dst, delay, n = lattice_edges(space)
    dist = dijkstra_to(n, src, dst, delay, [flat_index(space, goal, g) for g in range(space.gears)])
    want = min(dist[flat_index(space, start, g)] for g in range(space.gears))
    want_m = want * space.resolution / space.ticks_per_cell
    for engine in ("exact", "astar", "field"):
        r = space.plan(space.pose(start), space.pose(goal), engine=engine)
        assert r.reached == math.isfinite(want), engine
        if r.reached:
            assert r.cost == pytest.approx(want_m, abs=1e-12), engine
            assert tuple(r.states[0]) == start and tuple(r.states[-1]) == goal
            assert r.cost >= r.length - 1e-9  # every cost >= 1


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_field_lta_is_n_minus_the_cost_weighted_lattice_cost_at_every_tick(kind):
    space, free, cost, _rng = make(12, 14, 3, 0.02, kind, 8, ticks_per_cell=3, dear=3.0)
    src, dst, delay, n = lattice_edges(space)
    got, want = expected_delays(space, free, cost)
    assert got == want  # the delays are the independent prices
    assert len(set(delay.tolist())) > 10  # delays vary from state to state
    states = [tuple(int(v) for v in s) for s in np.argwhere(space.free)]
    goal = min(states, key=lambda s: (abs(s[0] - 6) + abs(s[1] - 7), s))
    goals = [flat_index(space, goal, g) for g in range(space.gears)]
    dist = dijkstra_to(n, src, dst, delay, goals)
    finite = dist[np.isfinite(dist)]
    assert finite.size > 20
    ticks = int(finite.max()) + 3
    out = reference_field(n, src, dst, delay, goals, ticks)
    for t in range(ticks + 1):
        expect = np.where(np.isfinite(dist), np.maximum(0.0, t - dist), 0.0)
        assert np.array_equal(out["lta"][t], expect), t
    # the compiled wave's firing ticks are the same D
    d = space.cost_to_goal(space.pose(goal)) * space.ticks_per_cell / space.resolution
    by_state = dist.reshape(space.gears, *space.free.shape).min(axis=0)
    assert np.array_equal(np.isinf(d), np.isinf(by_state))
    assert np.allclose(d[np.isfinite(d)], by_state[np.isfinite(by_state)], rtol=0, atol=1e-9)


@pytest.mark.parametrize("reverse", [False, True])
def test_the_astar_bounds_are_admissible_and_consistent_on_a_cost_grid(reverse):
    rng = np.random.default_rng(7)
    free = rng.random((20, 24)) > 0.03
    cost = np.ones((20, 24))
    cost[:, 8:16] = 10.0 + rng.random((20, 8))  # a dear band across the map
    car = Vehicle(**SMALL, reverse=reverse, headings=16)
    space = car.cspace(free, resolution=0.05, cost=cost, ticks_per_cell=10)
    assert 0.3 < space.kappa_cost <= 1.0
    goal = min(
        (tuple(int(v) for v in s) for s in np.argwhere(space.free)),
        key=lambda s: (abs(s[0] - 10) + abs(s[1] - 20), s),
    )
    flat = space.flat_bound([goal[:2]])  # cells, its kappas and the least cost included
    # the cost-distance part is what lifts it beyond the band
    plain = car.cspace(free, resolution=0.05, ticks_per_cell=10).flat_bound([goal[:2]])
    left = np.isfinite(plain[:, :4])
    assert left.sum() > 60 and np.all(flat[:, :4][left] > 2 * plain[:, :4][left])
    assert flat[goal[:2]] == 0.0
    q = space.ticks_per_cell
    src, dst, delay, n = lattice_edges(space)
    h, w, b = space.free.shape
    cell_of = (np.arange(n) % (h * w * b)) // b
    hs = flat.reshape(-1)[cell_of] * q
    ok = np.isfinite(hs[dst])
    assert np.all(hs[src][ok] <= delay[ok] + hs[dst][ok] + 1e-6)  # consistent on every move
    dist = space.cost_to_goal(space.pose(goal)) * q / space.resolution
    reach = np.isfinite(dist)
    assert np.all((flat[:, :, None] * q).repeat(b, 2)[reach] <= dist[reach] + 1e-6)
    # the obstacle-free bound, scaled by the least cost, is below the cost too
    gx, gy, gth = space.pose(goal)
    r = car.turning_radius
    least = float(cost[free].min())
    for s in np.argwhere(reach)[::5]:
        x, y, th = space.pose(s)
        f = reeds_shepp_length if reverse else dubins_length
        bound = f(x, y, th, gx, gy, gth, r) * least
        assert bound <= dist[tuple(s)] * space.resolution / q + 1e-9


def test_a_dear_strip_the_car_must_cross_costs_what_its_centre_pays():
    """Exact: a straight move of one cell pays half of each cell's cost; a 3-wide strip of
    cost 3 across the map makes the straight run from column 1 to 9 cost 14 cells."""
    free = np.ones((9, 11), bool)
    cost = np.ones((9, 11))
    cost[:, 4:7] = 3.0
    car = Vehicle(**SMALL, headings=16)
    space = car.cspace(free, resolution=0.05, cost=cost)
    start, goal = space.pose((4, 1, 0)), space.pose((4, 9, 0))
    for engine in ("exact", "astar", "field"):
        r = space.plan(start, goal, engine=engine)
        assert r.cost == pytest.approx(14 * 0.05, abs=1e-12), engine
        assert r.length == pytest.approx(8 * 0.05)
        assert [m["word"] for m in r.primitives] == ["S"] * 8
    plain = car.cspace(free, resolution=0.05).plan(start, goal)
    assert plain.cost == pytest.approx(8 * 0.05)


def test_a_car_goes_round_a_dear_patch_when_that_is_cheaper():
    free = np.ones((30, 40), bool)
    cost = np.ones((30, 40))
    cost[8:22, 12:28] = 20.0
    car = Vehicle(length=0.2, width=0.1, turning_radius=0.3, headings=16)
    start, goal = (0.25, 0.75, 0.0), (1.75, 0.75, 0.0)  # the patch lies between them
    dear = car.cspace(free, resolution=0.05, cost=cost)
    plain = car.cspace(free, resolution=0.05)
    costs = {e: dear.plan(start, goal, engine=e).cost for e in ("exact", "astar", "field")}
    assert len(set(costs.values())) == 1
    r = dear.plan(start, goal)
    through = plain.plan(start, goal)
    assert r.length > through.length + 0.1  # a detour
    assert r.cost == pytest.approx(r.length, abs=1e-9 + 0.05 * len(r.primitives) / 100)
    rows = [dear.snap(p)[0] for p in r.poses]
    cols = [dear.snap(p)[1] for p in r.poses]
    assert not any(8 <= a < 22 and 12 <= c < 28 for a, c in zip(rows, cols, strict=True))


def test_a_cost_grid_of_ones_costs_what_no_cost_grid_costs():
    rng = np.random.default_rng(2)
    free = rng.random((40, 50)) > 0.05
    car = Vehicle(length=0.2, width=0.1, turning_radius=0.3, reverse=True, headings=16)
    a = car.cspace(free, resolution=0.05)
    b = car.cspace(free, resolution=0.05, cost=np.ones(free.shape))
    assert np.array_equal(lattice_edges(a)[2], lattice_edges(b)[2])
    assert a.cost is None and b.cost is not None and not b.cost.flags.writeable


def test_infinite_cost_is_an_obstacle():
    free = np.ones((10, 20), bool)
    cost = np.ones((10, 20))
    cost[:, 9:11] = np.inf
    space = Vehicle(**SMALL, headings=8).cspace(free, resolution=0.05, cost=cost)
    assert not space.grid[:, 9:11].any() and space.grid[:, :9].all()
    for engine in ("exact", "astar", "field"):
        assert not space.plan((0.1, 0.25, 0.0), (0.9, 0.25, 0.0), engine=engine).reached


def test_bad_cost_grids_are_refused_naming_cost():
    free = np.ones((6, 8), bool)
    car = Vehicle(**SMALL, headings=8)
    cases = [
        (np.ones((6, 7)), r"^cost must have the grid's shape \(6, 8\), got \(6, 7\)"),
        (np.full((6, 8), 0.5), r"^cost must be >= 1 \(or inf = blocked\) on free cells"),
        (np.full((6, 8), np.nan), r"^cost must not be NaN on a free cell"),
        (np.full((6, 8), 2 * MAX_COST), r"^cost must be <= 1000000 on free cells"),
        ("dear", r"^cost must be an array of numbers"),
        (np.ones((6, 8), bool), r"^cost must be an array of real numbers"),
    ]
    for cost, pattern in cases:
        with pytest.raises(ValueError, match=pattern):
            car.cspace(free, resolution=0.05, cost=cost)


def test_the_field_refuses_delays_its_ring_cannot_hold_naming_cost():
    free = np.ones((8, 8), bool)
    space = Vehicle(**SMALL, headings=8).cspace(free, resolution=0.05, cost=np.full((8, 8), 9e4))
    start, goal = space.pose((4, 2, 0)), space.pose((4, 5, 0))
    with pytest.raises(ValueError, match=r"^cost: the field's longest conduction delay"):
        space.plan(start, goal, engine="field")
    assert space.plan(start, goal, engine="astar").cost == pytest.approx(3 * 0.05 * 9e4)
