"""NeuralField.edit: the running field follows a changed map (core._field_living). Once it
has settled its LTA is max(0, n - D) with D the repaired exact distances
(core.IncrementalDistance), the very state a field that always had the new map is in: with
unit delays, and with conduction delays (integer metrics, custom kernels, cost layers and
cost edits), in N-D and on tori; with state LTA noise the clean part is."""

import math

import numpy as np
import pytest
from coresupport import cell_costs, grids, nd_cases
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import IncrementalDistance, NeuralField
from test_repair import apply, edits

from neurofield import core


def settle(field, limit):
    for _ in range(limit):
        if field.settled:
            return
        field.step()
    assert field.settled, "the field did not settle"


def theorem_lta(d, n):
    """The LTA after ``n`` ticks of a field whose neurons are ``d`` from the goal:
    ``max(0, n - d)`` (0 where unreached, ``d`` inf)."""
    return np.where(d < n, n - d, 0.0)


def check_right(
    field, free, goal, corner_cutting=True, periodic=False, metric="chebyshev", cost=None
):
    dist = IncrementalDistance(
        free, goal, corner_cutting=corner_cutting, periodic=periodic, metric=metric, cost=cost
    )
    d = dist.distance
    np.testing.assert_array_equal(field.lta, theorem_lta(d, field.tick))
    fresh = NeuralField(
        free, goal, corner_cutting=corner_cutting, periodic=periodic, metric=metric, cost=cost
    )
    fresh.run(field.tick)
    np.testing.assert_array_equal(field.active, fresh.active)
    np.testing.assert_array_equal(field.lta, fresh.lta)
    np.testing.assert_array_equal(field.sta, fresh.sta)
    # and it goes on as the new map's field: tick for tick, up to the end of the wave
    for _ in range(3):
        field.step()
        fresh.step()
        np.testing.assert_array_equal(field.sta, fresh.sta)
        np.testing.assert_array_equal(field.lta, fresh.lta)


def never_closer(field, free, goal, corner_cutting, periodic, metric, cost):
    """No neuron reads closer to the goal than it is (the robot's climb is a real way)."""
    d = IncrementalDistance(
        free, goal, corner_cutting=corner_cutting, periodic=periodic, metric=metric, cost=cost
    ).distance
    assert (field.lta <= theorem_lta(d, field.tick)).all()


@settings(max_examples=150, deadline=None)
@given(
    grid=grids(cells=1, max_side=20, max_density=0.4),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_after_edits_the_settled_field_is_the_new_maps_field(grid, corner_cutting, data):
    free, goal = grid
    field = NeuralField(free, goal, corner_cutting=corner_cutting)
    field.run(data.draw(st.integers(0, 30)))
    for mask, blocked in data.draw(edits(free.shape, [goal], count=4)):
        free = apply(free, mask, blocked, [goal])
        assert field.edit(free=free)
        if data.draw(st.booleans()):  # sometimes edit again before it has settled
            continue
        settle(field, 4 * free.size + 8)
        check_right(field, free, goal, corner_cutting)
    settle(field, 4 * free.size + 8)
    check_right(field, free, goal, corner_cutting)


@settings(max_examples=80, deadline=None)
@given(grid=grids(cells=3, max_side=16, max_density=0.3), data=st.data())
def test_the_goal_moves_and_multiplies(grid, data):
    free, a, b, c = grid
    field = NeuralField(free, a)
    for goal in (b, [a, c], c):
        field.run(data.draw(st.integers(0, 20)))
        assert field.edit(goal=goal)
        settle(field, 4 * free.size + 8)
        check_right(field, free, goal)


@settings(max_examples=60, deadline=None)
@given(case=nd_cases(cells=1, ndims=(1, 3), max_cells=300), data=st.data())
def test_edits_in_n_d_and_on_tori(case, data):
    free, periodic, goal = case
    corner_cutting = data.draw(st.booleans())
    field = NeuralField(free, goal, corner_cutting=corner_cutting, periodic=periodic)
    field.run(data.draw(st.integers(0, 20)))
    for mask, blocked in data.draw(edits(free.shape, [goal], count=3)):
        free = apply(free, mask, blocked, [goal])
        field.edit(free=free)
        settle(field, 4 * free.size + 8)
        check_right(field, free, goal, corner_cutting, periodic)


def test_a_wall_behind_the_wave_is_followed_in_a_few_ticks():
    free = np.ones((40, 40), dtype=bool)
    field = NeuralField(free, (0, 0))
    field.run(60)  # the wave is over
    free[10, :30] = False  # a wall: every cell below it is farther now
    field.edit(free=free)
    assert not field.settled and field.purged > 0
    ticks = 0
    while not field.settled:
        field.step()
        ticks += 1
    # the refill is as deep as the region the wall cut off, far less than the wave's 40
    assert ticks <= 32
    check_right(field, free, (0, 0))


#: integer kernels the field realises as delays (whole move costs, some moves forbidden)
INT_KERNELS = (
    st.lists(st.one_of(st.integers(1, 3), st.just(math.inf)), min_size=8, max_size=8)
    .filter(lambda xs: any(math.isfinite(x) for x in xs))
    .map(lambda xs: np.array([*xs[:4], 0.0, *xs[4:]], dtype=float).reshape(3, 3))
)
#: the presets the field realises (octile's sqrt 2 is no whole number of ticks: the field
#: refuses it, test_cost_field) and integer custom kernels
FIELD_METRICS = st.one_of(st.sampled_from(["chebyshev", "manhattan", "diagonal"]), INT_KERNELS)


@st.composite
def delayed_edits(draw, shape, count=4):
    """A few edits of a field with delays: ``("free", mask, blocked)``, ``("cost", mask,
    value)`` (value inf = blocked by the cost layer) or ``("goal", seed)``."""
    out = []
    for _ in range(draw(st.integers(1, count))):
        kind = draw(st.sampled_from(["free", "cost", "cost", "goal"]))
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        if kind == "goal":
            out.append(("goal", rng))
            continue
        if draw(st.booleans()):
            lo = [int(rng.integers(0, n)) for n in shape]
            hi = [int(rng.integers(a, n)) + 1 for a, n in zip(lo, shape, strict=True)]
            mask = np.zeros(shape, dtype=bool)
            mask[tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))] = True
        else:
            mask = rng.random(shape) < draw(st.floats(0.0, 0.4))
        value = (
            draw(st.booleans())
            if kind == "free"
            else draw(st.sampled_from([1.0, 2.0, 3.0, 5.0, math.inf]))
        )
        out.append((kind, mask, value))
    return out


def run_delayed_edits(field, free, goal, cost, edits, data, corner_cutting, periodic, metric):
    for edit in edits:
        if edit[0] == "goal":
            ok = free if cost is None else free & np.isfinite(cost)
            cells = np.argwhere(ok)
            goal = tuple(int(v) for v in cells[edit[1].integers(len(cells))])
            assert field.edit(goal=goal)
        elif edit[0] == "free":
            free = apply(free, edit[1], edit[2], [goal])
            assert field.edit(free=free)
        else:
            cost = np.ones(free.shape) if cost is None else cost.copy()
            cost[edit[1]] = edit[2]
            cost[goal] = 1.0 if not np.isfinite(cost[goal]) else cost[goal]
            assert field.edit(cost=cost)
        args = (free, goal, corner_cutting, periodic, metric, cost)
        never_closer(field, *args)
        for _ in range(data.draw(st.integers(0, 6))):  # sometimes edit again mid-way
            field.step()
            never_closer(field, *args)
        if data.draw(st.booleans()):
            continue
        settle(field, 8 * free.size * field.max_delay + 16)
        check_right(field, *args)
    settle(field, 8 * free.size * field.max_delay + 16)
    check_right(field, free, goal, corner_cutting, periodic, metric, cost)


@settings(max_examples=150, deadline=None)
@given(
    grid=grids(cells=1, max_side=14, max_density=0.4),
    metric=FIELD_METRICS,
    corner_cutting=st.booleans(),
    layer=st.booleans(),
    data=st.data(),
)
def test_with_delays_the_settled_field_is_the_new_maps_field(
    grid, metric, corner_cutting, layer, data
):
    """Metrics as conduction delays, cost layers, cost paints (the first on a unit field
    turns it into a delayed one), walls, goal moves: once settled it is the new map's
    field (and IncrementalDistance's distances); at every tick no neuron reads closer."""
    free, goal = grid
    cost = data.draw(cell_costs(free.shape, top=4, blocked=0.1)) if layer else None
    if cost is not None:
        cost[goal] = 1.0
    field = NeuralField(free, goal, corner_cutting=corner_cutting, metric=metric, cost=cost)
    field.run(data.draw(st.integers(0, 40)))
    edits = data.draw(delayed_edits(free.shape))
    run_delayed_edits(field, free, goal, cost, edits, data, corner_cutting, False, metric)


@settings(max_examples=60, deadline=None)
@given(case=nd_cases(cells=1, ndims=(1, 3), max_cells=300), data=st.data())
def test_with_delays_in_n_d_and_on_tori(case, data):
    free, periodic, goal = case
    corner_cutting = data.draw(st.booleans())
    metric = data.draw(st.sampled_from(["chebyshev", "manhattan", "diagonal"]))
    cost = (
        data.draw(cell_costs(free.shape, top=3, blocked=0.05)) if data.draw(st.booleans()) else None
    )
    if cost is not None:
        cost[goal] = 1.0
    field = NeuralField(
        free, goal, corner_cutting=corner_cutting, periodic=periodic, metric=metric, cost=cost
    )
    field.run(data.draw(st.integers(0, 30)))
    edits = data.draw(delayed_edits(free.shape, count=3))
    run_delayed_edits(field, free, goal, cost, edits, data, corner_cutting, periodic, metric)


def test_a_cost_painted_behind_the_wave_is_followed_at_the_delays_speed():
    free = np.ones((30, 30), dtype=bool)
    cost = np.ones(free.shape)
    field = NeuralField(free, (0, 0), metric="diagonal", cost=cost)
    field.run(200)  # the wave is over
    cost[10:12, :25] = 4.0  # a slow band: everything below it is farther now
    assert field.edit(cost=cost)
    assert not field.settled and field.purged > 0
    ticks = 0
    while not field.settled:
        field.step()
        ticks += 1
    restart = NeuralField(free, (0, 0), metric="diagonal", cost=cost)
    assert restart.run_until_active((29, 29))
    assert ticks < restart.tick  # the refill is shallower than the whole wave
    check_right(field, free, (0, 0), metric="diagonal", cost=cost)


def test_a_cost_longer_than_any_delay_so_far_is_followed():
    rng = np.random.default_rng(4)
    free = rng.random((12, 12)) > 0.2
    free[0, 0] = True
    field = NeuralField(free, (0, 0), metric="manhattan")
    field.run(9)  # mid-wave, every delay one tick
    cost = rng.integers(1, 12, size=free.shape).astype(float)
    assert field.edit(cost=cost) and field.max_delay == 11
    field.run(7)
    cost = rng.integers(1, 30, size=free.shape).astype(float)
    assert field.edit(cost=cost) and field.max_delay == 29
    settle(field, 8 * free.size * 29)
    check_right(field, free, (0, 0), metric="manhattan", cost=cost)


def test_a_door_closed_on_a_delayed_field_goes_quiet_with_the_far_side_unreached():
    free = np.ones((5, 9), dtype=bool)
    free[:, 4] = False
    free[2, 4] = True  # the only door
    field = NeuralField(free, (2, 8), cost=np.full(free.shape, 2.0))
    field.run(5)  # the wave is at the door
    assert not field.quiet
    shut = free.copy()
    shut[2, 4] = False
    assert field.edit(free=shut)
    field.run(40)
    assert field.settled and field.quiet  # the robot's "blocked": nothing new will fire
    assert not field.reached[:, :4].any()
    check_right(field, shut, (2, 8), cost=np.full(free.shape, 2.0))


def noise_suffixes(seed, bits, shape, ticks, positive=False):
    """The state LTA noise the field draws, one array a tick, summed over every suffix of
    ticks: ``out[t0]`` = the noise a neuron gathers from tick ``t0`` to ``ticks``."""
    rng = np.random.default_rng(seed)
    amp = 2.0**-bits
    draws = [rng.uniform(0.0 if positive else -amp, amp, size=shape) for _ in range(ticks)]
    out = np.zeros((ticks + 1, *shape))
    for t in range(ticks - 1, -1, -1):
        out[t] = out[t + 1] + draws[t]
    return out


@settings(max_examples=60, deadline=None)
@given(
    grid=grids(cells=2, max_side=12, max_density=0.3),
    model=st.sampled_from(["state", "state_positive"]),
    layer=st.booleans(),
    data=st.data(),
)
def test_with_state_lta_noise_the_clean_part_settles_and_the_noise_goes_on(
    grid, model, layer, data
):
    """The noise keeps being added at every tick; a re-initialised neuron (and a blocked
    one) starts its w again from 0.  So once settled the LTA is the new map's clean field
    plus, on each neuron, the noise of a suffix of the ticks (all of them where nothing was
    re-initialised)."""
    free, goal, other = grid
    cost = data.draw(cell_costs(free.shape, top=3, blocked=0.0)) if layer else None
    kw = {"lta_noise_bits": 6, "lta_noise_model": model, "seed": 7, "cost": cost}
    field = NeuralField(free, goal, **kw)
    field.run(data.draw(st.integers(1, 25)))
    for mask, blocked in data.draw(edits(free.shape, [goal, other], count=3)):
        free = apply(free, mask, blocked, [goal, other])
        assert field.edit(free=free)
        settle(field, 8 * free.size * field.max_delay + 16)
    assert field.edit(goal=other)
    settle(field, 8 * free.size * field.max_delay + 16)
    clean = NeuralField(free, other, cost=cost)
    clean.run(field.tick)
    noise = field.lta - clean.lta
    sums = noise_suffixes(7, 6, free.shape, field.tick, positive=model == "state_positive")
    on = free if cost is None else free & np.isfinite(cost)
    assert (noise[~on] == 0).all()
    match = np.isclose(sums, noise[None], rtol=0, atol=1e-9).any(axis=0)
    assert match[on].all()
    lta = field.lta  # the robot's cheap read of one neuron agrees
    assert all(field.lta_at(c) == lta[c] for c in np.ndindex(free.shape))


def test_a_noisy_field_restarts_the_noise_of_re_initialised_neurons_only():
    free = np.ones((1, 8), dtype=bool)
    field = NeuralField(free, (0, 0), lta_noise_bits=4, seed=3)
    field.run(12)
    wall = free.copy()
    wall[0, 3] = False
    assert field.edit(free=wall)
    settle(field, 40)
    n = field.tick
    sums = noise_suffixes(3, 4, free.shape, n)
    noise = field.lta[0] - np.array([n, n - 1, n - 2, 0, 0, 0, 0, 0])
    np.testing.assert_allclose(noise[:3], sums[0][0, :3], atol=1e-9)  # gathered all along
    assert noise[3] == 0.0  # the wall's neuron: lambda = 0
    np.testing.assert_allclose(noise[4:], sums[12][0, 4:], atol=1e-9)  # from the edit on


def test_the_reference_implementation_restarts():
    free = np.ones((6, 6), dtype=bool)
    for kw in (
        {"sta_noise_bits": 4, "seed": 1},
        {"inhibition": 5.0},
        {"implementation": "reference"},
    ):
        field = NeuralField(free, (0, 0), **kw)
        field.run(5)
        blocked = free.copy()
        blocked[3, 3] = False
        assert field.edit(free=blocked) is False
        assert field.tick == 0 and field.settled and not field.free[3, 3]


def test_an_edit_at_tick_0_is_the_new_maps_field_at_rest():
    free = np.ones((5, 5), dtype=bool)
    field = NeuralField(free, (0, 0), metric="diagonal")
    assert field.edit(cost=np.full(free.shape, 2.0))
    assert field.tick == 0 and field.settled
    field.run(30)
    check_right(field, free, (0, 0), metric="diagonal", cost=np.full(free.shape, 2.0))


def test_bad_edits_change_nothing():
    free = np.ones((4, 4), dtype=bool)
    field = NeuralField(free, (0, 0))
    field.run(3)
    blocked = free.copy()
    blocked[0, 0] = False
    with pytest.raises(ValueError, match="goal"):
        field.edit(free=blocked)
    with pytest.raises(ValueError, match="free must have shape"):
        field.edit(free=np.ones((3, 3), dtype=bool))
    with pytest.raises(ValueError, match="cost"):
        field.edit(cost=np.full((4, 4), 1.5))  # no whole number of ticks
    with pytest.raises(ValueError, match="cost"):
        field.edit(cost=np.zeros((4, 4)))
    assert field.tick == 3 and field.free.all() and field.settled and field.cost is None


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 499), max_size=300))
def test_sorted_unique_is_np_unique(cells):
    from neurofield.core._field_binary import sorted_unique  # private, against numpy's

    got = sorted_unique(np.asarray(cells, dtype=np.int64), 500)
    assert got.dtype == np.int64
    np.testing.assert_array_equal(got, np.unique(np.asarray(cells, dtype=np.int64)))


@settings(max_examples=60, deadline=None)
@given(grid=grids(cells=2, max_side=14, max_density=0.3), data=st.data())
def test_climbing_a_settled_field_with_costs_walks_a_cheapest_way(grid, data):
    """NeuralField.climb is the controller's step (w_m - cost of the move): on a settled
    field with a cost layer, after edits, it walks a way of exactly the cost to the goal."""
    free, goal, start = grid
    metric = data.draw(st.sampled_from(["chebyshev", "diagonal"]))
    cost = data.draw(cell_costs(free.shape, top=5, blocked=0.0))
    field = NeuralField(free, goal, cost=cost, metric=metric)
    field.run(data.draw(st.integers(0, 30)))
    cost = data.draw(cell_costs(free.shape, top=5, blocked=0.0))
    assert field.edit(cost=cost)
    settle(field, 8 * free.size * field.max_delay + 16)
    d = IncrementalDistance(free, goal, cost=cost, metric=metric).distance
    if not np.isfinite(d[start]):
        return
    field.run(int(d[start]) + 1)  # the wave has passed the start
    kernel = core.metric_kernel(metric)
    cell, walked = start, 0.0
    while cell != goal:
        nxt = field.climb(cell)
        assert nxt is not None
        walked += kernel[tuple(1 + b - a for a, b in zip(cell, nxt, strict=True))] * cost[nxt]
        cell = nxt
    assert walked == d[start]
