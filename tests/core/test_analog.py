"""neurofield.core.analog: the physical field reduces to Eq. 4-5 and each non-ideality does
what it says."""

import doctest

import numpy as np
import pytest
from coresupport import grids, hop_distance
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from neurofield.core import NeuralField, inhibition_bound, period_two_holds, plan
from neurofield.core.analog import AnalogField, climb, quantize

from neurofield import core

SETTINGS = settings(max_examples=30, deadline=None)


def _ticks(rho) -> int:
    return min(int(np.max(rho[np.isfinite(rho)])) + 3, 60)


def _assert_same_every_tick(analog, ideal, ticks):
    for _ in range(ticks):
        analog.step()
        ideal.step()
        assert analog.tick == ideal.tick
        np.testing.assert_array_equal(analog.sta, ideal.sta)
        np.testing.assert_array_equal(analog.active, ideal.active)
        np.testing.assert_array_equal(analog.lta, ideal.lta)


def test_docstring_examples_hold():
    assert doctest.testmod(core.analog, optionflags=doctest.NORMALIZE_WHITESPACE).failed == 0


@SETTINGS
@given(
    grid=grids(max_side=24),
    disturbance=st.floats(0.05, 1.0),
    margin=st.floats(0.0, 15.0),
    theta_fraction=st.floats(0.01, 0.99),
    leak=st.sampled_from([0.0, 0.2, 0.9]),
    corner_cutting=st.booleans(),
)
def test_ideal_circuit_is_eq_4_5_float_for_float(
    grid, disturbance, margin, theta_fraction, leak, corner_cutting
):
    # zero spread, no noise, exact registers, 0 < theta < min(1, y), A at or above the
    # period-2 bound: every positive x is y + k or k >= 1, so x > theta iff x > 0; a leak
    # only ever scales x = 0 (active neurons reset to 0 the tick after they fire)
    free, goal = grid
    a = inhibition_bound(2, disturbance) + margin
    # exactly at the bound, float rounding can leave the ideal goal at x = 1e-15 > 0 (on)
    # where the circuit's threshold sees it off (docs/inhibition_nd.md, "In floating point")
    assume(period_two_holds(a, disturbance, 2))
    theta = theta_fraction * min(1.0, disturbance)
    kw = dict(inhibition=a, disturbance=disturbance, corner_cutting=corner_cutting)
    analog = AnalogField(free, goal, threshold=theta, leak=leak, **kw)
    ideal = NeuralField(free, goal, implementation="reference", **kw)
    _assert_same_every_tick(analog, ideal, _ticks(hop_distance(free, goal, corner_cutting)))


@SETTINGS
@given(grid=grids(max_side=24), inhibition=st.integers(1, 20), theta=st.floats(0.01, 0.99))
def test_ideal_circuit_matches_eq_4_5_for_any_whole_inhibition_with_unit_disturbance(
    grid, inhibition, theta
):
    # y = 1 and whole A keep every x a whole number, even where A is too small for period 2
    free, goal = grid
    analog = AnalogField(free, goal, inhibition=float(inhibition), threshold=theta)
    ideal = NeuralField(free, goal, inhibition=float(inhibition), implementation="reference")
    _assert_same_every_tick(analog, ideal, _ticks(hop_distance(free, goal)))


@SETTINGS
@given(
    grid=grids(max_side=24),
    inhibition=st.floats(1.0, 20.0),
    disturbance=st.floats(0.05, 1.0),
    theta=st.floats(0.01, 1.5),
    noise_bits=st.one_of(st.none(), st.floats(-1.0, 10.0)),
    spread=st.sampled_from([0.0, 0.05, 0.3, 2.0]),
    leak=st.sampled_from([0.0, 0.1, 0.9]),
    sta_bits=st.one_of(st.none(), st.integers(1, 10)),
    lta_bits=st.one_of(st.none(), st.integers(1, 8)),
    lta_full_scale=st.one_of(st.none(), st.floats(0.5, 300.0)),
    seeds=st.tuples(st.integers(0, 2**32 - 1), st.integers(0, 2**32 - 1)),
)
def test_compiled_tick_is_the_numpy_reference_float_for_float(
    grid, inhibition, disturbance, theta, noise_bits, spread, leak, sta_bits, lta_bits,
    lta_full_scale, seeds,
):  # fmt: skip
    free, goal = grid
    kw = dict(
        inhibition=inhibition,
        disturbance=disturbance,
        threshold=theta,
        noise_bits=noise_bits,
        spread=spread,
        leak=leak,
        sta_bits=sta_bits,
        lta_bits=lta_bits,
        lta_full_scale=lta_full_scale,
        seed=seeds[0],
        mismatch_seed=seeds[1],
    )
    fast, reference = AnalogField(free, goal, **kw), AnalogField(free, goal, **kw)
    for _ in range(25):
        fast.step()
        reference.reference_step()
        assert fast.tick == reference.tick
        np.testing.assert_array_equal(fast.sta, reference.sta)
        np.testing.assert_array_equal(np.signbit(fast.sta), np.signbit(reference.sta))
        np.testing.assert_array_equal(fast.lta, reference.lta)
        np.testing.assert_array_equal(fast.first_active, reference.first_active)


def test_a_device_drawn_from_an_integer_seed_is_the_one_of_its_generator():
    free, _, goal = core.paper_setup(seed=2)
    kept = AnalogField(free, goal, spread=0.1, mismatch_seed=5)  # drawn once, then reused
    again = AnalogField(free, goal, spread=0.2, mismatch_seed=5)
    fresh = AnalogField(free, goal, spread=0.1, mismatch_seed=np.random.default_rng(5))
    for name in ("coupling", "inhibition_map", "rate", "goal_disturbance"):
        np.testing.assert_array_equal(getattr(kept, name), getattr(fresh, name))
    np.testing.assert_allclose(again.rate[free] - 1.0, 2 * (kept.rate[free] - 1.0))


def test_ideal_circuit_on_the_paper_map_gives_the_papers_lta_and_the_optimal_path():
    free, start, goal = core.paper_setup(seed=0)
    field = AnalogField(free, goal)
    assert field.run_until_active(start) and field.tick == 81
    rho = hop_distance(free, goal)
    expected = np.where(np.isfinite(rho), np.maximum(0.0, 81 - rho), 0.0)
    np.testing.assert_array_equal(field.lta, expected)
    np.testing.assert_array_equal(field.first_active, np.where(rho < 81, rho + 1, -1))
    path, reached = climb(field.lta, free, goal, start)
    assert reached and len(path) - 1 == 80 == plan(free, start, goal).cost


def test_ungated_noise_fires_a_silent_neuron_that_gated_sta_noise_never_touches():
    free = np.ones((1, 12), dtype=bool)
    rho = np.arange(12)
    analog = AnalogField(free, (0, 0), noise_bits=-1.0, seed=3)  # amplitude 2 > theta
    gated = NeuralField(free, (0, 0), sta_noise_bits=-1.0, seed=3)
    for _ in range(3):
        analog.step()
        gated.step()
        assert not np.any(gated.reached & (rho >= gated.tick))  # nothing ahead of the wave
    early = analog.first_active[0] >= 0
    assert np.any(early & (analog.first_active[0] < rho + 1))  # fired before the wave came


@pytest.mark.parametrize("noise_bits", [3.0, 5.0])
def test_noise_too_small_to_reach_the_threshold_leaves_the_wave_exact(noise_bits):
    # a silent, undriven neuron integrates at most t * a by tick t: below theta it stays off,
    # and a driven one (one current = 1) still fires while a < 1 - theta
    free, _, goal = core.paper_setup(seed=1)
    theta = 0.5
    ticks = int(theta / 2.0**-noise_bits)  # t * a <= theta
    field = AnalogField(free, goal, threshold=theta, noise_bits=noise_bits, seed=0)
    for _ in range(ticks):
        field.step()
    rho = hop_distance(free, goal)
    first = field.first_active
    np.testing.assert_array_equal(first, np.where(rho < ticks, rho + 1, -1))


def test_mismatch_draws_each_parameter_around_nominal_and_scales_with_the_spread():
    free, _, goal = core.paper_setup(seed=2)
    one = AnalogField(free, goal, inhibition=12.0, spread=0.05, mismatch_seed=9)
    two = AnalogField(free, goal, inhibition=12.0, spread=0.10, mismatch_seed=9)
    again = AnalogField(free, goal, inhibition=12.0, spread=0.05, mismatch_seed=9, seed=4)
    np.testing.assert_array_equal(one.coupling, again.coupling)  # the device is the seed's
    np.testing.assert_allclose(two.inhibition_map - 12.0, 2 * (one.inhibition_map - 12.0))
    np.testing.assert_allclose(two.rate[free] - 1.0, 2 * (one.rate[free] - 1.0))
    assert np.all(one.rate[~free] == 0)  # obstacles stay obstacles
    coupled = one.coupling > 0
    assert np.all(one.coupling[~coupled] == 0)
    for values, nominal in (
        (one.inhibition_map[free], 12.0),
        (one.rate[free], 1.0),
        (one.coupling[coupled], 1.0),
    ):
        assert abs(values.mean() / nominal - 1) < 0.005
        assert abs(values.std() / nominal - 0.05) < 0.005
    assert one.goal_disturbance != 1.0 and two.goal_disturbance - 1 == pytest.approx(
        2 * (one.goal_disturbance - 1)
    )
    other = AnalogField(free, goal, spread=0.05, mismatch_seed=10)
    assert not np.array_equal(other.coupling, one.coupling)
    wide = AnalogField(free, goal, spread=3.0, mismatch_seed=9)
    assert wide.coupling.min() == 0 and wide.rate.min() == 0  # clipped, never negative


def test_registers_hold_levels_and_the_lta_register_saturates():
    free = np.ones((1, 8), dtype=bool)
    field = AnalogField(free, (0, 0), sta_bits=3, lta_bits=2)  # LTA: one level per toggle
    step = 10.0 / 7
    for _ in range(7):
        field.step()
        x = field.sta
        np.testing.assert_allclose(x / step, np.round(x / step), atol=1e-12)
        assert x.max() <= 10.0
    # toggles per cell after 7 ticks: 7 - rho; a 2-bit register of step 1 stops at 3
    np.testing.assert_array_equal(field.lta[0], np.minimum(np.maximum(7 - np.arange(8), 0), 3))
    assert field.lta_full_scale == 3.0
    coarse = AnalogField(free, (0, 0), lta_bits=3, lta_full_scale=2.1)  # step 0.3: 3 per toggle
    for _ in range(3):
        coarse.step()
    # a toggle adds round(1 / 0.3) = 3 steps (0.9, a gain error); the register stops at 2.1
    np.testing.assert_allclose(coarse.lta[0, :4], [2.1, 1.8, 0.9, 0.0])
    frozen = AnalogField(free, (0, 0), lta_bits=1, lta_full_scale=4.0)  # step 4 > 2
    frozen.run_until_active((0, 7))
    assert frozen.tick == 8 and np.all(frozen.lta == 0)
    np.testing.assert_array_equal(quantize(np.array([0.4, 0.6]), None, 1.0), [0.4, 0.6])


def test_a_charge_at_or_below_the_threshold_is_not_activity():
    free = np.ones((1, 4), dtype=bool)
    field = AnalogField(free, (0, 0), threshold=1.5)
    field.step()  # the goal holds y = 1 <= theta
    assert field.sta[0, 0] == 1.0 and not field.active.any()
    field.step()
    assert field.active[0].tolist() == [True, False, False, False]
    assert not field.run_until_active((0, 3), max_ticks=0)


def test_climb_stops_on_a_spurious_maximum():
    free = np.ones((1, 4), dtype=bool)
    path, reached = climb(np.array([[4.0, 3.0, 3.5, 1.0]]), free, (0, 0), (0, 3))
    assert path.tolist() == [[0, 3], [0, 2]] and not reached


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"threshold": 0.0}, "threshold must be > 0"),
        ({"spread": -0.1}, "spread must be >= 0"),
        ({"leak": 1.0}, r"leak must be in \[0, 1\)"),
        ({"sta_bits": 0}, r"sta_bits must be in \[1, 52\]"),
        ({"lta_bits": 2.5}, "lta_bits must be None or an integer"),
        ({"sta_bits": True}, "sta_bits must be None or an integer"),
        ({"noise_bits": "x"}, "noise_bits must be a real number"),
        ({"disturbance": 0.0}, r"disturbance must be in \(0, 1\]"),
        ({"inhibition": -1.0}, "inhibition must be > 0"),
        ({"lta_full_scale": 0}, "lta_full_scale must be > 0"),
        ({"mismatch_seed": -1}, "mismatch_seed must be None"),
    ],
)
def test_bad_arguments_raise_value_errors_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AnalogField(np.ones((2, 2), dtype=bool), (0, 0), **kwargs)


def test_bad_grids_and_cells_are_refused():
    with pytest.raises(ValueError, match="free must be a 2-D array"):
        AnalogField(np.ones((2, 2, 2), dtype=bool), (0, 0))
    free = np.array([[True, False]])
    with pytest.raises(ValueError, match=r"goal .* is on an obstacle"):
        AnalogField(free, (0, 1))
    with pytest.raises(ValueError, match="max_ticks must be an integer"):
        AnalogField(free, (0, 0)).run_until_active((0, 0), max_ticks=-1)
    with pytest.raises(ValueError, match="lta must have the shape"):
        climb(np.zeros((2, 2)), free, (0, 0), (0, 0))


@SETTINGS
@given(grid=grids(max_side=30, cells=2))
def test_climb_of_the_ideal_lta_is_an_optimal_path_like_the_controllers(grid):
    free, goal, start = grid
    rho = hop_distance(free, goal)
    field = AnalogField(free, goal)
    fired = field.run_until_active(start)
    path, reached = climb(field.lta, free, goal, start)
    r = plan(free, start, goal)
    assert fired == reached == r.reached == bool(np.isfinite(rho[start]))
    if reached:
        assert len(path) - 1 == r.cost == rho[start]
        steps = np.abs(np.diff(path, axis=0)).max(axis=1)
        assert np.all(steps == 1) and np.all(free[path[:, 0], path[:, 1]])
