"""Costs realised by the field's own dynamics: conduction delays (docs/cost_field.md).

Neuron m's output reaches a neighbour k after base(m - k) * cost[m] ticks; the theorem is
LTA = max(0, n - D) with D the cost to the nearest goal, checked here at every tick
against an independent Dijkstra (coresupport), for the numpy reference and the compiled
bucket queue, in 1-D to 3-D and on tori, and at and below the inhibition it needs.
"""

import itertools
import math

import numpy as np
import pytest
from coresupport import (
    as_periodic,
    cell_costs,
    cost_to_goal,
    move_ok,
    nd_cases,
    neighbour,
    preset_kernel,
    steps,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import NeuralField, exact_distance, inhibition_bound, plan

SETTINGS = settings(max_examples=25, deadline=None)

# integer metrics the field realises as delays
WHOLE_METRICS = ("chebyshev", "diagonal", "manhattan")


def expected_lta(dist, n):
    return np.where(np.isfinite(dist), np.maximum(0.0, n - dist), 0.0)


def expected_active(dist, n):
    with np.errstate(invalid="ignore"):
        return np.isfinite(dist) & (dist < n) & (np.mod(n - 1 - dist, 2) == 0)


def literal_delayed_tick(history, x, w, free, goals, inhibition, y, kernel, cost, periodic):
    """One tick of the delayed Eq. 4-5, neuron by neuron, written from docs/design.md §10.4: k's
    neighbourhood sum reads f_m(t - delay + 1), delay = kernel[m - k] * cost[m];
    ``history[t]`` is f at tick t (t = len(history) - 1 now)."""
    t = len(history) - 1
    f = history[t]
    periodic = as_periodic(periodic, free.ndim)
    new_x = np.zeros_like(x)
    for k in itertools.product(*(range(n) for n in free.shape)):
        if not free[k]:
            continue
        total = -inhibition * float(f[k])
        for d in steps(free.ndim):
            base = kernel[tuple(1 + v for v in d)]
            if not math.isfinite(base) or not move_ok(free, k, d, True, periodic):
                continue
            m = neighbour(k, d, free.shape, periodic)
            sent = t - int(base * cost[m]) + 1
            if sent >= 0 and history[sent][m]:
                total += 1.0
        new_x[k] = max(x[k] + (y if k in goals else 0.0) + total, 0.0)
    new_w = w + np.abs((new_x > 0).astype(float) - f.astype(float))
    return new_x, new_w


@settings(max_examples=15, deadline=None)
@given(case=nd_cases(ndims=(1, 2), max_cells=60), metric=st.sampled_from(WHOLE_METRICS))
def test_the_reference_loop_is_the_delayed_eq_4_cell_by_cell(case, metric):
    free, periodic, goal = case
    rng = np.random.default_rng(free.size)
    cost = rng.integers(1, 4, free.shape).astype(float)
    kernel = preset_kernel(metric, free.ndim)
    field = NeuralField(
        free,
        goal,
        metric=metric,
        cost=cost,
        periodic=periodic,
        inhibition=7.5,
        implementation="reference",
    )
    x = np.zeros(free.shape)
    w = np.zeros(free.shape)
    history = [x > 0]
    for _ in range(25):
        x, w = literal_delayed_tick(history, x, w, free, [goal], 7.5, 1.0, kernel, cost, periodic)
        history.append(x > 0)
        field.step()
        np.testing.assert_array_equal(field.sta, x)
        np.testing.assert_array_equal(field.lta, w)


@SETTINGS
@given(
    case=nd_cases(ndims=(1, 2, 3), max_cells=400, cells=2),
    metric=st.sampled_from(WHOLE_METRICS),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_lta_is_n_minus_the_cost_to_the_goal_at_every_tick_in_both_implementations(
    case, metric, corner_cutting, data
):
    free, periodic, goal, second = case
    cost = data.draw(cell_costs(free.shape, whole=True, top=4, blocked=0.08))
    cost[goal] = data.draw(st.sampled_from([1.0, 3.0]))
    goals = [goal] if data.draw(st.booleans()) or not np.isfinite(cost[second]) else [goal, second]
    kernel = preset_kernel(metric, free.ndim)
    dist = cost_to_goal(free, None, kernel, corner_cutting, periodic, cell_cost=cost, goals=goals)
    options = dict(metric=metric, cost=cost, corner_cutting=corner_cutting, periodic=periodic)
    ref = NeuralField(free, goals, implementation="reference", **options)
    fast = NeuralField(free, goals, **options)
    assert fast.implementation == "binary" and ref.warnings == fast.warnings == []
    last = int(np.max(dist[np.isfinite(dist)])) + 4
    for n in range(1, min(last, 70) + 1):
        ref.step()
        fast.step()
        np.testing.assert_array_equal(ref.lta, expected_lta(dist, n))
        np.testing.assert_array_equal(ref.active, expected_active(dist, n))
        np.testing.assert_array_equal(fast.lta, ref.lta)
        np.testing.assert_array_equal(fast.active, ref.active)
        np.testing.assert_array_equal(fast.sta, ref.sta)
        np.testing.assert_array_equal(fast.reached, ref.reached)


@SETTINGS
@given(case=nd_cases(ndims=(2, 3), max_cells=900, cells=2), data=st.data())
def test_run_until_active_jumps_to_the_tick_the_cost_says(case, data):
    free, periodic, goal, start = case
    cost = data.draw(cell_costs(free.shape, whole=True, top=6, blocked=0.05))
    cost[goal] = cost[start] = 2.0
    dist = exact_distance(free, goal, cost=cost, periodic=periodic)
    field = NeuralField(free, goal, cost=cost, periodic=periodic)
    fired = field.run_until_active(start)
    assert fired == bool(np.isfinite(dist[start]))
    if fired:
        assert field.tick == dist[start] + 1
        np.testing.assert_array_equal(field.lta, expected_lta(dist, field.tick))
    else:
        assert field.tick == 0  # an unreachable cell returns without ticking


def test_the_wave_pays_the_cost_as_it_leaves_a_cell():
    # docs/design.md §10.4's direction rule: D(goal's neighbour) = cost[goal]
    free = np.ones(5, dtype=bool)
    cost = np.array([1.0, 1.0, 3.0, 1.0, 2.0])
    field = NeuralField(free, (2,), cost=cost)
    field.run(12)
    # D = [4, 3, 0, 3, 4]: the robot pays 3 to enter the goal, 1 to enter (1,) or (3,)
    assert field.lta.tolist() == [8.0, 9.0, 12.0, 9.0, 8.0]
    assert exact_distance(free, (2,), cost=cost).tolist() == [4.0, 3.0, 0.0, 3.0, 4.0]


def test_fig_6_s_diagonal_metric_comes_out_of_the_field_itself():
    # the paper's fig. 6 (straight moves 3, diagonal 1), per-direction delays
    free = np.ones((9, 9), dtype=bool)
    free[2:7, 4] = False
    field = NeuralField(free, (4, 0), metric="diagonal")
    dist = exact_distance(free, (4, 0), metric="diagonal")
    assert field.run_until_active((4, 8))
    np.testing.assert_array_equal(field.lta, expected_lta(dist, field.tick))
    r = plan(free, (4, 8), (4, 0), metric="diagonal", engine="field")
    exact = plan(free, (4, 8), (4, 0), metric="diagonal", engine="exact")
    assert r.reached and r.cost == exact.cost == dist[4, 8] and r.ticks == dist[4, 8] + 1
    moves = np.abs(np.diff(r.path, axis=0)).sum(axis=1)
    assert (moves == 2).sum() > (moves == 1).sum()  # it prefers diagonal moves


def _ring_block(ndim, cost_ring):
    """An open 3^N block around the goal, its neighbours at cost ``cost_ring``: at the
    goal a + b reaches K, the tight case of docs/cost_field.md."""
    free = np.ones((5,) * ndim, dtype=bool)
    goal = (2,) * ndim
    cost = np.ones(free.shape)
    for d in steps(ndim):
        cost[tuple(2 + v for v in d)] = cost_ring
    return free, goal, cost


@pytest.mark.parametrize("ndim", [1, 2, 3])
@pytest.mark.parametrize("cost_ring", [1.0, 2.0, 3.0])
@pytest.mark.parametrize("y", [1.0, 0.5])
def test_the_inhibition_needed_is_still_3_to_the_n_minus_1_plus_2y(ndim, cost_ring, y):
    free, goal, cost = _ring_block(ndim, cost_ring)
    dist = exact_distance(free, goal, cost=cost)
    bound = inhibition_bound(ndim, y)
    last = int(dist[np.isfinite(dist)].max()) + 6
    at = NeuralField(free, goal, cost=cost, disturbance=y, inhibition=bound)
    ref = NeuralField(
        free, goal, cost=cost, disturbance=y, inhibition=bound, implementation="reference"
    )
    below = NeuralField(
        free, goal, cost=cost, disturbance=y, inhibition=bound - 0.25, implementation="reference"
    )
    assert at.implementation == "binary" and at.warnings == [] and below.warnings != []
    wrong = False
    for n in range(1, last):
        at.step()
        ref.step()
        below.step()
        np.testing.assert_array_equal(at.lta, expected_lta(dist, n))
        np.testing.assert_array_equal(ref.lta, expected_lta(dist, n))
        wrong |= not np.array_equal(below.lta, expected_lta(dist, n))
    assert wrong  # a quarter below the bound the goal stays on and its LTA falls behind


@settings(max_examples=40, deadline=None)
@given(case=nd_cases(ndims=(2,), max_cells=100), data=st.data())
def test_mixed_delays_never_need_more_than_the_bound(case, data):
    # inputs of both parities can arrive together from different neighbours, but each
    # neighbour's two consecutive arrivals are two consecutive outputs of one period-2
    # neuron: a + b <= K still holds, so A = K + 2y is enough (docs/cost_field.md)
    free, periodic, goal = case
    cost = data.draw(cell_costs(free.shape, whole=True, top=3, blocked=0.0))
    kernel = np.array(data.draw(st.lists(st.sampled_from([1, 2, 3]), min_size=9, max_size=9)))
    kernel = kernel.reshape(3, 3).astype(float)
    dist = cost_to_goal(free, goal, kernel, True, periodic, cell_cost=cost)
    field = NeuralField(
        free,
        goal,
        metric=kernel,
        cost=cost,
        periodic=periodic,
        inhibition=10.0,
        implementation="reference",
    )
    for n in range(1, min(int(dist[np.isfinite(dist)].max()) + 4, 60)):
        field.step()
        np.testing.assert_array_equal(field.lta, expected_lta(dist, n))


def test_the_field_refuses_what_it_cannot_realise_naming_the_argument():
    free = np.ones((3, 3), dtype=bool)
    with pytest.raises(ValueError, match=r"^cost: the field realises costs as conduction delays"):
        NeuralField(free, (0, 0), cost=np.full((3, 3), 1.5))
    # the advice is what would work: a NeuralField has no other engine, plan() has
    with pytest.raises(ValueError, match=r"1\.5\); round the costs \(a NeuralField has no"):
        NeuralField(free, (0, 0), cost=np.full((3, 3), 1.5))
    with pytest.raises(ValueError, match=r"1\.5\); use engine='exact' or 'relaxation', or"):
        plan(free, (0, 0), (2, 2), cost=np.full((3, 3), 1.5), engine="field")
    with pytest.raises(ValueError, match=r"^metric: the field realises move costs"):
        NeuralField(free, (0, 0), metric="octile")
    with pytest.raises(ValueError, match=r"^metric: the field realises move costs"):
        plan(free, (0, 0), (2, 2), metric="octile", engine="field")
    with pytest.raises(ValueError, match=r"^metric: the field realises move costs"):
        plan(free, (0, 0), (2, 2), metric="octile", lta_noise_bits=3)  # noise needs the field
    # non-integer costs are fine for the other engines, and whole ones for the field
    assert plan(free, (0, 0), (2, 2), cost=np.full((3, 3), 1.5)).cost == 3.0
    assert plan(free, (0, 0), (2, 2), cost=np.full((3, 3), 2.0), engine="field").ticks == 5


@pytest.mark.parametrize("seed", [0, 1])
def test_state_lta_noise_in_the_delayed_fast_path_equals_the_reference(seed):
    free = np.random.default_rng(seed).random((12, 14)) > 0.2
    free[0, 0] = True
    cost = np.random.default_rng(seed + 9).integers(1, 4, free.shape).astype(float)
    options = dict(cost=cost, metric="diagonal", lta_noise_bits=3, seed=seed)
    ref = NeuralField(free, (0, 0), implementation="reference", **options)
    fast = NeuralField(free, (0, 0), **options)
    for _ in range(40):
        ref.step()
        fast.step()
        np.testing.assert_array_equal(fast.lta, ref.lta)
