"""The oscillatory field: Eq. 4-5 facts (docs/design.md §1), fast path, corner rule, bounds on A."""

import itertools
import math

import numpy as np
import pytest
from coresupport import grids, hop_distance, literal_tick, nd_cases
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import (
    NeuralField,
    coupling_masks,
    default_inhibition,
    inhibition_bound,
    period_two_holds,
    plan,
    reference_step,
)

SETTINGS = settings(max_examples=30, deadline=None)


def expected_lta(rho, n):
    return np.where(np.isfinite(rho), np.maximum(0.0, n - rho), 0.0)


def expected_active(rho, n):
    with np.errstate(invalid="ignore"):
        return np.isfinite(rho) & (rho < n) & (np.mod(n - 1 - rho, 2) == 0)


@SETTINGS
@given(
    grid=grids(),
    inhibition=st.sampled_from([18.0, 40.0]),
    disturbance=st.sampled_from([1.0, 0.3]),
    corner_cutting=st.booleans(),
)
def test_lta_and_sta_follow_the_hop_distance_closed_form(
    grid, inhibition, disturbance, corner_cutting
):
    free, goal = grid
    rho = hop_distance(free, goal, corner_cutting)
    field = NeuralField(
        free,
        goal,
        inhibition=inhibition,
        disturbance=disturbance,
        corner_cutting=corner_cutting,
        implementation="reference",
    )
    last = int(np.max(rho[np.isfinite(rho)])) + 3
    for n in range(1, min(last, 90) + 1):
        field.step()
        assert field.tick == n
        np.testing.assert_array_equal(field.lta, expected_lta(rho, n))
        np.testing.assert_array_equal(field.active, expected_active(rho, n))
        np.testing.assert_array_equal(field.sta > 0, field.active)
        assert np.all(field.sta <= 8 + disturbance)  # the bound behind A >= 18


@SETTINGS
@given(case=nd_cases(), disturbance=st.sampled_from([1.0, 0.3]), corner_cutting=st.booleans())
def test_lta_and_sta_follow_the_closed_form_in_n_d_and_on_tori(case, disturbance, corner_cutting):
    free, periodic, goal = case
    rho = hop_distance(free, goal, corner_cutting, periodic)
    field = NeuralField(
        free,
        goal,
        disturbance=disturbance,
        corner_cutting=corner_cutting,
        periodic=periodic,
        implementation="reference",
    )
    assert field.inhibition == 2 * 3**free.ndim and field.warnings == []
    last = int(np.max(rho[np.isfinite(rho)])) + 3
    for n in range(1, min(last, 60) + 1):
        field.step()
        np.testing.assert_array_equal(field.lta, expected_lta(rho, n))
        np.testing.assert_array_equal(field.active, expected_active(rho, n))
        assert np.all(field.sta <= 3**free.ndim - 1 + disturbance)


@settings(max_examples=15, deadline=None)
@given(
    case=nd_cases(ndims=(1, 2, 3), max_cells=60),
    corner_cutting=st.booleans(),
    inhibition=st.sampled_from([None, 2.5, 9.0]),
)
def test_reference_step_is_eq_4_and_5_cell_by_cell(case, corner_cutting, inhibition):
    # the numpy tick against a per-cell loop written from docs/design.md §1.2, above and below
    # the bound
    free, periodic, goal = case
    kw = dict(corner_cutting=corner_cutting, periodic=periodic, implementation="reference")
    field = NeuralField(free, goal, inhibition=inhibition, disturbance=0.5, **kw)
    x = np.zeros(free.shape)
    w = np.zeros(free.shape)
    for _ in range(12):
        field.step()
        x, w = literal_tick(x, w, free, goal, field.inhibition, 0.5, corner_cutting, periodic)
        np.testing.assert_array_equal(field.sta, x)
        np.testing.assert_array_equal(field.lta, w)


@settings(max_examples=40, deadline=None)
@given(
    case=nd_cases(ndims=(1, 3, 4), max_cells=500),
    above=st.sampled_from([0.0, 0.5, 3.0, None]),
    disturbance=st.sampled_from([1.0, 0.5, 0.25]),
    corner_cutting=st.booleans(),
)
def test_binary_fast_path_equals_the_literal_loop_at_every_tick_in_n_d_and_on_tori(
    case, above, disturbance, corner_cutting
):
    # from the tight bound itself (dyadic y: exact in float) up to the default
    free, periodic, goal = case
    bound = inhibition_bound(free.ndim, disturbance)
    inhibition = None if above is None else bound + above
    kw = dict(
        inhibition=inhibition,
        disturbance=disturbance,
        corner_cutting=corner_cutting,
        periodic=periodic,
    )
    ref = NeuralField(free, goal, implementation="reference", **kw)
    fast = NeuralField(free, goal, **kw)
    assert fast.implementation == "binary" and fast.warnings == []
    for _ in range(sum(free.shape) + 4):
        ref.step()
        fast.step()
        assert fast.tick == ref.tick
        np.testing.assert_array_equal(fast.sta, ref.sta)
        np.testing.assert_array_equal(fast.active, ref.active)
        np.testing.assert_array_equal(fast.lta, ref.lta)
        np.testing.assert_array_equal(fast.reached, ref.reached)


@settings(max_examples=20, deadline=None)
@given(case=nd_cases(ndims=(1, 3), max_cells=300, cells=2), corner_cutting=st.booleans())
def test_run_until_active_in_n_d_and_on_tori(case, corner_cutting):
    free, periodic, goal, start = case
    rho = hop_distance(free, goal, corner_cutting, periodic)
    for impl in ("reference", "binary"):
        field = NeuralField(
            free, goal, corner_cutting=corner_cutting, periodic=periodic, implementation=impl
        )
        ok = field.run_until_active(start)
        if math.isfinite(rho[start]):
            assert ok and field.tick == rho[start] + 1
            np.testing.assert_array_equal(field.lta, expected_lta(rho, field.tick))
        else:
            assert not ok and field.tick == 0


@SETTINGS
@given(
    grid=grids(),
    inhibition=st.sampled_from([18.0, 25.0, 10.0, 9.5]),
    disturbance=st.sampled_from([1.0, 0.3, 0.05, 0.75]),
    corner_cutting=st.booleans(),
)
def test_binary_fast_path_equals_reference_kernel_at_every_tick(
    grid, inhibition, disturbance, corner_cutting
):
    free, goal = grid
    kw = dict(inhibition=inhibition, disturbance=disturbance, corner_cutting=corner_cutting)
    ref = NeuralField(free, goal, implementation="reference", **kw)
    fast = NeuralField(free, goal, **kw)
    if not period_two_holds(inhibition, disturbance, 2):  # below the bound: the numpy loop
        assert fast.implementation == "reference" and fast.warnings
        return
    assert fast.implementation == "binary"
    for _ in range(sum(free.shape) + 4):
        ref.step()
        fast.step()
        assert fast.tick == ref.tick
        np.testing.assert_array_equal(fast.sta, ref.sta)
        np.testing.assert_array_equal(fast.active, ref.active)
        np.testing.assert_array_equal(fast.lta, ref.lta)
        np.testing.assert_array_equal(fast.reached, ref.reached)


@SETTINGS
@given(grid=grids(cells=2), corner_cutting=st.booleans())
def test_run_until_active_stops_when_the_wave_arrives(grid, corner_cutting):
    free, goal, start = grid
    rho = hop_distance(free, goal, corner_cutting)
    for impl in ("reference", "binary"):
        field = NeuralField(free, goal, corner_cutting=corner_cutting, implementation=impl)
        ok = field.run_until_active(start)
        if math.isfinite(rho[start]):
            assert ok and field.tick == rho[start] + 1
            np.testing.assert_array_equal(field.lta, expected_lta(rho, field.tick))
        else:
            assert not ok and field.tick == 0


def test_fast_path_with_lta_state_noise_matches_reference_for_the_same_seed():
    free = np.random.default_rng(3).random((30, 25)) >= 0.3
    free[5, 5] = True
    kw = dict(lta_noise_bits=2, seed=11)
    ref = NeuralField(free, (5, 5), implementation="reference", **kw)
    fast = NeuralField(free, (5, 5), **kw)
    for _ in range(40):
        ref.step()
        fast.step()
    np.testing.assert_array_equal(fast.lta, ref.lta)
    np.testing.assert_array_equal(fast.sta, ref.sta)


def test_corner_cutting_false_blocks_the_diagonal_coupling():
    # two free cells touching only at a corner; the other diagonal is blocked
    free = np.array([[True, False], [False, True]])
    cut = NeuralField(free, (0, 0), corner_cutting=True)
    no_cut = NeuralField(free, (0, 0), corner_cutting=False)
    assert cut.run_until_active((1, 1)) and cut.tick == 2
    assert not no_cut.run_until_active((1, 1))
    no_cut.run(6)
    assert no_cut.lta.tolist() == [[6.0, 0.0], [0.0, 0.0]]


def test_first_ticks_on_a_corridor_exactly():
    field = NeuralField(
        np.ones((1, 4), dtype=bool), (0, 0), disturbance=0.5, implementation="reference"
    )
    seen = []
    for _ in range(4):
        field.step()
        seen.append(field.sta.tolist()[0])
    assert seen == [[0.5, 0, 0, 0], [0, 1, 0, 0], [1.5, 0, 1, 0], [0, 2, 0, 1]]
    assert field.lta.tolist() == [[4, 3, 2, 1]]


def test_inhibition_9_gives_a_wrong_lta_at_an_open_goal():
    # open 3 x 3, goal in the centre: after 3 ticks the goal holds x = y + 8 = 9 and
    # 9 + y - 9 > 0 keeps it on at tick 4, so its LTA stops counting
    free = np.ones((3, 3), dtype=bool)
    field = NeuralField(free, (1, 1), inhibition=9.0)
    field.run(4)
    assert field.lta[1, 1] == 3.0
    assert field.lta[1, 1] != expected_lta(hop_distance(free, (1, 1)), 4)[1, 1]
    ok = NeuralField(free, (1, 1), inhibition=18.0)
    ok.run(4)
    np.testing.assert_array_equal(ok.lta, expected_lta(hop_distance(free, (1, 1)), 4))


@pytest.mark.parametrize("disturbance", [1.0, 0.5])
def test_the_tight_2d_bound_is_8_plus_2y_at_an_open_goal(disturbance):
    free = np.ones((3, 3), dtype=bool)
    bound = inhibition_bound(2, disturbance)
    assert bound == 8 + 2 * disturbance
    right = expected_lta(hop_distance(free, (1, 1)), 6)
    at = NeuralField(free, (1, 1), inhibition=bound, disturbance=disturbance)
    below = NeuralField(free, (1, 1), inhibition=bound - 0.25, disturbance=disturbance)
    at.run(6)
    below.run(6)
    np.testing.assert_array_equal(at.lta, right)
    assert not np.array_equal(below.lta, right)


@pytest.mark.parametrize(
    ("shape", "periodic"),
    [((3,), False), ((3, 3), False), ((3, 3, 3), False), ((3, 3, 3), True), ((5, 4), True)],
)
@pytest.mark.parametrize("disturbance", [1.0, 0.5])
def test_the_tight_bound_is_3_to_the_n_minus_1_plus_2y_in_every_ndim_and_on_tori(
    shape, periodic, disturbance
):
    # a goal whose whole Moore neighbourhood is free reaches a = K, b = 0 (the proof's
    # extreme case): at the bound the LTA is right, a quarter below it the goal stays on
    free = np.ones(shape, dtype=bool)
    goal = tuple(1 for _ in shape)
    bound = inhibition_bound(len(shape), disturbance)
    assert bound == 3 ** len(shape) - 1 + 2 * disturbance
    right = expected_lta(hop_distance(free, goal, True, periodic), 6)
    kw = dict(disturbance=disturbance, periodic=periodic)
    at = NeuralField(free, goal, inhibition=bound, **kw)
    below = NeuralField(free, goal, inhibition=bound - 0.25, **kw)
    assert at.implementation == "binary" and at.warnings == []
    assert below.implementation == "reference" and below.warnings[0].startswith(
        f"inhibition: A = {bound - 0.25:g} is below the period-2 bound 3^{len(shape)} - 1 + 2y"
    )
    at.run(6)
    below.run(6)
    np.testing.assert_array_equal(at.lta, right)
    assert not np.array_equal(below.lta, right)
    assert below.lta[goal] < right[goal]  # stuck on: it stopped counting toggles


def test_the_default_inhibition_is_safe_in_every_ndim_and_18_in_2d():
    assert [default_inhibition(n) for n in (1, 2, 3, 4)] == [6.0, 18.0, 54.0, 162.0]
    for n in (1, 2, 3, 4):
        assert default_inhibition(n) >= inhibition_bound(n, 1.0)
        assert period_two_holds(default_inhibition(n), 1.0, n)
    assert NeuralField(np.ones((4, 4), dtype=bool), (0, 0)).inhibition == 18.0
    cube = np.ones((3, 3, 3), dtype=bool)
    low = NeuralField(cube, (1, 1, 1), inhibition=18.0)  # the 2-D default is too low in 3-D
    assert low.implementation == "reference" and "below the period-2 bound" in low.warnings[0]
    low.run(4)
    assert low.lta[1, 1, 1] != 4.0


@pytest.mark.parametrize(("ndim", "disturbance"), [(2, 0.3), (1, 0.7), (3, 0.1)])
def test_at_the_bound_float_rounding_can_keep_the_goal_on_and_the_field_knows(ndim, disturbance):
    # A = K + 2y exactly, y not a binary fraction: ((y + K) + y) - A rounds above 0
    free = np.ones((3,) * ndim, dtype=bool)
    goal = (1,) * ndim
    bound = inhibition_bound(ndim, disturbance)
    assert not period_two_holds(bound, disturbance, ndim)
    field = NeuralField(free, goal, inhibition=bound, disturbance=disturbance)
    assert field.implementation == "reference" and "float rounding" in field.warnings[0]
    field.run(4)
    assert field.active[goal]  # on at tick 3 and, by a rounding error, still on at tick 4
    assert period_two_holds(bound + 1e-9, disturbance, ndim)


def test_reference_step_wraps_periodic_axes():
    free = np.ones(5, dtype=bool)
    masks = coupling_masks(free, periodic=True)
    sta = np.array([1.0, 0, 0, 0, 0])
    lam = np.ones(5)
    sta, lta = reference_step(sta, np.zeros(5), lam, np.zeros(5), 6.0, masks, periodic=True)
    assert sta.tolist() == [0, 1, 0, 0, 1] and lta.tolist() == [1, 1, 0, 0, 1]


@pytest.mark.parametrize("inhibition", [1.0, 4.0, 8.0])
@pytest.mark.parametrize("disturbance", [1.0, 0.3])
def test_inhibition_at_most_8_breaks_the_goal_period_two_oscillation(inhibition, disturbance):
    field = NeuralField(
        np.ones((5, 5), dtype=bool), (2, 2), inhibition=inhibition, disturbance=disturbance
    )
    assert field.implementation == "reference"
    goal_on = []
    for _ in range(8):
        field.step()
        goal_on.append(bool(field.active[2, 2]))
    assert any(a and b for a, b in itertools.pairwise(goal_on))


@SETTINGS
@given(grid=grids(max_side=25), disturbance=st.sampled_from([1.0, 0.3]))
def test_inhibition_18_keeps_every_reached_neuron_at_period_two(grid, disturbance):
    free, goal = grid
    field = NeuralField(free, goal, disturbance=disturbance, implementation="reference")
    previous = field.active
    for _ in range(2 * sum(free.shape)):
        field.step()
        now = field.active
        assert not np.any(now & previous)  # on at tick n means off at n + 1
        previous = now


def test_sta_noise_is_seeded_and_40_bits_changes_nothing_visible():
    free = np.random.default_rng(5).random((20, 20)) >= 0.25
    free[0, 0] = True
    clean = NeuralField(free, (0, 0))
    a = NeuralField(free, (0, 0), sta_noise_bits=40, seed=1)
    assert a.implementation == "reference"
    for _ in range(30):
        clean.step()
        a.step()
        np.testing.assert_array_equal(a.active, clean.active)
        np.testing.assert_allclose(a.sta, clean.sta, atol=1e-9)
    np.testing.assert_array_equal(a.lta, clean.lta)
    b = NeuralField(free, (0, 0), sta_noise_bits=-2, seed=1)
    c = NeuralField(free, (0, 0), sta_noise_bits=-2, seed=1)
    b.run(30)
    c.run(30)
    np.testing.assert_array_equal(b.sta, c.sta)
    np.testing.assert_array_equal(b.lta, c.lta)
    # amplitude 4 beats the coupling: waves stall or neurons stay on, the LTA goes wrong
    assert not np.array_equal(b.lta, clean.lta)


def test_lta_state_noise_is_additive_zero_mean_and_readout_model_leaves_the_field_clean():
    free = np.ones((40, 40), dtype=bool)
    clean = NeuralField(free, (0, 0))
    noisy = NeuralField(free, (0, 0), lta_noise_bits=3, seed=2)
    readout = NeuralField(free, (0, 0), lta_noise_bits=3, lta_noise_model="readout", seed=2)
    for f in (clean, noisy, readout):
        f.run(50)
    diff = noisy.lta - clean.lta
    # the sum of 50 draws of U[-1/8, 1/8]: std = sqrt(50 / 3) / 8 ~ 0.51
    assert abs(diff.mean()) < 0.05
    assert 0.4 < diff.std() < 0.62
    assert np.abs(diff).max() <= 50 / 8
    np.testing.assert_array_equal(noisy.active, clean.active)
    np.testing.assert_array_equal(readout.lta, clean.lta)
    huge = NeuralField(free, (0, 0), lta_noise_bits=40, seed=2)
    huge.run(50)
    np.testing.assert_allclose(huge.lta, clean.lta, atol=1e-9)


def test_positive_lta_state_noise_is_the_papers_u_0_a_added_at_every_tick():
    free = np.ones((40, 40), dtype=bool)
    free[10:30, 20] = False
    clean = NeuralField(free, (0, 0))
    noisy = NeuralField(free, (0, 0), lta_noise_bits=3, lta_noise_model="state_positive", seed=2)
    ref = NeuralField(
        free,
        (0, 0),
        lta_noise_bits=3,
        lta_noise_model="state_positive",
        seed=2,
        implementation="reference",
    )
    for f in (clean, noisy, ref):
        f.run(50)
    np.testing.assert_array_equal(noisy.lta, ref.lta)  # fast path = literal loop, same seed
    diff = (noisy.lta - clean.lta)[free]
    # the sum of 50 draws of U[0, 1/8]: mean 50/16 = 3.125, std = sqrt(50 / 12) / 8 ~ 0.255
    assert diff.min() > 0 and diff.max() <= 50 / 8
    assert abs(diff.mean() - 50 / 16) < 0.05
    assert 0.2 < diff.std() < 0.31
    assert np.all(noisy.lta[~free] == 0)
    np.testing.assert_array_equal(noisy.active, clean.active)


def test_plan_with_positive_state_noise_runs_the_field():
    free = np.ones((12, 12), dtype=bool)
    r = plan(free, (0, 0), (11, 11), lta_noise_bits=8, lta_noise_model="state_positive", seed=1)
    assert r.engine == "field" and r.reached and r.cost == 11


def test_obstacle_neurons_never_change():
    free = np.random.default_rng(8).random((15, 15)) >= 0.4
    free[7, 7] = True
    field = NeuralField(free, (7, 7), sta_noise_bits=0, lta_noise_bits=0, seed=3)
    field.run(20)
    assert np.all(field.sta[~free] == 0) and np.all(field.lta[~free] == 0)


@pytest.mark.parametrize("implementation", ["binary", "reference"])
def test_a_dropped_field_is_freed_without_the_cyclic_garbage_collector(implementation):
    import gc
    import weakref

    free = np.ones((20, 20), dtype=bool)
    gc.disable()
    try:
        field = NeuralField(free, (3, 3), implementation=implementation)
        field.run(5)
        _ = field.sta, field.lta, field.active  # build every lazy cache
        ref = weakref.ref(field)
        del field
        assert ref() is None  # freed by reference counting alone: no cycle
    finally:
        gc.enable()


@settings(max_examples=40, deadline=None)
@given(
    case=nd_cases(ndims=(1, 2, 3), max_cells=500),
    corner_cutting=st.booleans(),
    strides=st.lists(st.integers(0, 7), min_size=1, max_size=30),
)
def test_active_packed_is_the_packbits_of_active_whatever_the_ticks_between_reads(
    case, corner_cutting, strides
):
    free, periodic, goal = case
    field = NeuralField(free, goal, corner_cutting=corner_cutting, periodic=periodic)
    for ticks in strides:  # reads after 0..7 ticks: the planes catch up on every cell
        bits, count = field.active_packed()
        active = field.active
        np.testing.assert_array_equal(bits, np.packbits(active.ravel(), bitorder="little"))
        assert count == np.count_nonzero(active)
        field.run(ticks)


def test_active_packed_of_the_literal_loop_and_of_delays_is_packbits_too():
    free = np.ones((5, 7), dtype=bool)
    free[2, 1:6] = False
    for field in (
        NeuralField(free, (0, 0), sta_noise_bits=30, seed=1),  # literal Eq. 4-5
        NeuralField(free, (0, 0), metric="manhattan"),  # conduction delays (diagonal 2)
    ):
        for _ in range(12):
            field.step()
            bits, count = field.active_packed()
            active = field.active
            np.testing.assert_array_equal(bits, np.packbits(active.ravel(), bitorder="little"))
            assert count == np.count_nonzero(active)


def test_active_packed_follows_an_edit_of_the_running_field():
    free = np.ones((30, 40), dtype=bool)
    field = NeuralField(free, (0, 0))
    field.run(25)
    field.active_packed()  # the planes exist before the edit
    walled = free.copy()
    walled[10, :35] = False
    assert field.edit(free=walled)
    for _ in range(40):
        field.step()
        bits, count = field.active_packed()
        active = field.active
        np.testing.assert_array_equal(bits, np.packbits(active.ravel(), bitorder="little"))
        assert count == np.count_nonzero(active)


def _block_max(lta, factor):
    h, w = lta.shape
    out = np.zeros((-(-h // factor), -(-w // factor)))
    for (r, c), v in np.ndenumerate(lta):
        out[r // factor, c // factor] = max(out[r // factor, c // factor], v)
    return out


@settings(max_examples=40, deadline=None)
@given(
    grid=grids(max_side=30),
    factor=st.integers(1, 9),
    ticks=st.integers(0, 40),
    kind=st.sampled_from(["binary", "noise", "delays", "literal"]),
)
def test_lta_block_max_is_the_largest_lta_of_each_block(grid, factor, ticks, kind):
    free, goal = grid
    kwargs = {
        "binary": {},
        "noise": {"lta_noise_bits": 6, "seed": 3},
        "delays": {"metric": "manhattan"},
        "literal": {"sta_noise_bits": 30, "seed": 1},
    }[kind]
    field = NeuralField(free, goal, **kwargs)
    field.run(ticks)
    np.testing.assert_array_equal(
        field.lta_block_max(factor), _block_max(np.maximum(field.lta, 0.0), factor)
    )


def test_lta_block_max_names_its_bad_arguments():
    with pytest.raises(ValueError, match="factor: must be >= 1, got 0"):
        NeuralField(np.ones((4, 4), dtype=bool), (0, 0)).lta_block_max(0)
    with pytest.raises(ValueError, match="lta_block_max: the field must be 2-D, got 3 axes"):
        NeuralField(np.ones((3, 3, 3), dtype=bool), (0, 0, 0)).lta_block_max(2)
