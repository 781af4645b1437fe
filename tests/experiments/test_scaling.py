"""noise_scaling's closed form: one unit-noise run tells the spurious count at every bits."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest
from neurofield.experiments import _aggregate, _analog, _analog_rows, _config, _pipeline, _scaling
from neurofield.experiments._claims_noise import _real_ranges, analog_summary
from neurofield.experiments._scaling_rows import fit_line, scaling_rows

from neurofield import core


@pytest.mark.parametrize("model", _scaling.MODELS)
@pytest.mark.parametrize(("side", "map_seed"), [(9, 1), (16, 2)])
def test_closed_form_count_equals_core_count_at_every_bits(model, side, map_seed):
    free, start, goal, dist = _scaling.square_map(side, map_seed)
    for seed in range(3):
        n, unit, clean, reached = _scaling.unit_noise_run(free, start, goal, dist, model, seed)
        lo, hi = _scaling.spurious_intervals(unit, clean, free, goal, reached)
        b = _scaling.critical_bits(lo)
        assert math.isfinite(b)
        for bits in (b - 0.5, b - 1e-7, b + 1e-7, b + 0.3, 0.0, 1.0, 2.0, 3.5, 6.0):
            r = core.plan(free, start, goal, lta_noise_bits=bits, lta_noise_model=model, seed=seed)
            assert r.ticks == n
            expected = core.count_spurious_maxima(r.lta, free, goal, reached=reached)
            assert _scaling.spurious_count(lo, hi, bits) == expected, (bits, b)
        assert _scaling.spurious_count(lo, hi, b - 1e-7) > 0
        assert _scaling.spurious_count(lo, hi, b + 1e-7) == 0


@pytest.mark.parametrize("model", _scaling.MODELS)
@pytest.mark.parametrize(("side", "map_seed"), [(9, 1), (16, 2), (40, 5)])
def test_fast_unit_noise_and_intervals_are_the_reference_float_for_float(model, side, map_seed):
    # the per-tick models skip the field (their noise never touches the wave) and draw the
    # field's noise stream themselves; the intervals are compiled: same arrays, bit for bit
    free, start, goal, dist = _scaling.square_map(side, map_seed)
    for seed in range(3):
        fast = _scaling.unit_noise_run(free, start, goal, dist, model, seed)
        reference = _scaling.unit_noise_run_reference(free, start, goal, dist, model, seed)
        assert fast[0] == reference[0]
        for a, b in zip(fast[1:], reference[1:], strict=True):
            np.testing.assert_array_equal(a, b)
        args = (*fast[1:3], free, goal, fast[3])
        for a, b in zip(
            _scaling.spurious_intervals(*args),
            _scaling.spurious_intervals_reference(*args),
            strict=True,
        ):
            np.testing.assert_array_equal(a, b)


def test_compiled_intervals_treat_infinite_and_equal_noise_as_the_reference_does():
    free = np.ones((3, 4), dtype=bool)
    free[1, 2] = False
    clean = np.array([[3.0, 2.0, 1.0, 0.0], [3.0, 2.0, 0.0, 0.0], [2.0, 2.0, 1.0, 0.0]])
    unit = np.array([[0.5, -np.inf, 0.0, 0.2], [0.5, 0.5, 0.0, np.inf], [-0.5, 0.5, 0.5, 0.0]])
    reached = clean > 0
    for a, b in zip(
        _scaling.spurious_intervals(unit, clean, free, (0, 0), reached),
        _scaling.spurious_intervals_reference(unit, clean, free, (0, 0), reached),
        strict=True,
    ):
        np.testing.assert_array_equal(a, b)


def test_positive_noise_at_b_bits_is_zero_mean_noise_at_b_plus_one_bits():
    # U[0, a] = U[-a/2, a/2] + a/2 and the constant cancels: with the same draws the two
    # models have the same spurious maxima one bit apart, run for run
    free, start, goal, dist = _scaling.square_map(30, 3)
    for seed in range(4):
        crit = {}
        for model in ("state", "state_positive"):
            _, unit, clean, reached = _scaling.unit_noise_run(free, start, goal, dist, model, seed)
            crit[model] = _scaling.critical_bits(
                _scaling.spurious_intervals(unit, clean, free, goal, reached)[0]
            )
        assert crit["state"] - crit["state_positive"] == pytest.approx(1.0, abs=1e-9)


def test_readout_noise_never_makes_a_spurious_maximum_from_one_bit():
    # one draw each: |u_i - u_j| < 2, so beating an uphill neighbour needs amplitude > 1/2
    for side, map_seed in ((12, 4), (40, 5)):
        free, start, goal, dist = _scaling.square_map(side, map_seed)
        for seed in range(5):
            _, unit, clean, reached = _scaling.unit_noise_run(
                free, start, goal, dist, "readout", seed
            )
            lo, _ = _scaling.spurious_intervals(unit, clean, free, goal, reached)
            assert _scaling.critical_bits(lo) < 1.0


def test_square_maps_are_connected_and_seeded():
    free, start, goal, dist = _scaling.square_map(20, 11)
    assert free.shape == (20, 20) and start == (19, 19) and goal == (0, 0)
    assert np.isfinite(dist[start]) and 0.1 < 1 - free.mean() < 0.3
    assert np.array_equal(_scaling.square_map(20, 11)[0], free)
    assert not np.array_equal(_scaling.square_map(20, 12)[0], free)


def _rng_for(j):
    return np.random.default_rng(j)


def test_bits_free_is_the_worst_run_and_the_fit_recovers_a_known_law():
    sides = (10, 20, 40, 80)
    runs = {}
    for side in sides:
        # critical bits = 1 + 0.5 log2(side) exactly, minus 0.1 per map index
        runs[("state", side)] = [
            {
                "map": m,
                "ticks": side,
                "cells": 10,
                "critical_bits": 1 + 0.5 * math.log2(side) - 0.1 * m,
                "spurious_at_3": 0,
            }
            for m in range(4)
        ]
    rows, fits = scaling_rows(("state",), sides, runs, _rng_for, n_boot=50)
    for row, side in zip(rows, sides, strict=True):
        assert row["bits_free"] == pytest.approx(1 + 0.5 * math.log2(side))
        assert "bits_free_lo" not in row and "bits_free_hi" not in row  # no capped interval
        # 0 of 4 runs spurious at bits_free: the exact 95 % bound 1 - 0.025**(1/4)
        assert row["p_spurious_hi"] == pytest.approx(1 - 0.025**0.25)
        crit = [1 + 0.5 * math.log2(side) - 0.1 * m for m in range(4)]
        assert row["bits_p99"] == pytest.approx(np.percentile(crit, 99))
        assert row["bits_p99_lo"] <= row["bits_p99"] <= row["bits_p99_hi"]
        # a resample that repeats map 0 has a 99th percentile above the estimate's
        assert row["bits_p99_hi"] > row["bits_p99"]
        assert row["maps"] == 4 and row["runs"] == 4
    fit = next(f for f in fits if f["statistic"] == "bits_free")
    assert fit["slope"] == pytest.approx(0.5) and fit["intercept"] == pytest.approx(1.0)
    assert fit["ticks_at_3_bits"] == pytest.approx(16.0)  # 1 + 0.5 log2 16 = 3
    assert fit["ticks_at_3_bits_lo"] is None and fit["bits_at_paper_ticks_hi"] is None
    p99 = next(f for f in fits if f["statistic"] == "bits_p99")
    assert p99["slope"] == pytest.approx(0.5)
    lo, hi = p99["bits_at_paper_ticks_lo"], p99["bits_at_paper_ticks_hi"]
    assert lo <= p99["bits_at_paper_ticks"] <= hi
    assert fit_line([0, 1, 2], [1, 3, 5]) == pytest.approx((2.0, 1.0))


def test_mcnemar_and_wilson_match_their_definitions():
    assert _aggregate.mcnemar_p(9, 1) == pytest.approx(2 * 11 / 1024)
    assert _aggregate.mcnemar_p(3, 5) == _aggregate.mcnemar_p(5, 3)
    assert _aggregate.mcnemar_p(10, 10) == 1.0
    lo, hi = _analog_rows.wilson(0, 20)
    assert lo == 0 and 0.15 < hi < 0.17  # the rule of three's cousin
    lo, hi = _analog_rows.wilson(10, 20)
    assert lo == pytest.approx(1 - hi)


@pytest.mark.parametrize("module", [_aggregate, _analog, _analog_rows, _config, _pipeline])
def test_docstring_examples_hold(module):
    assert doctest.testmod(module).failed == 0


def _analog_row(leak, a, spread, success, lta_right, *, sta_bits=None, noise_bits=None):
    return {
        "register": "both",
        "threshold": 0.5,
        "inhibition": a,
        "leak": leak,
        "sta_bits": sta_bits,
        "lta_bits": sta_bits,
        "spread": spread,
        "noise_bits": noise_bits,
        "runs": 24,
        "success_rate": success,
        "lta_right_rate": lta_right,
    }


def test_the_analog_summary_says_how_much_mismatch_and_by_which_criterion():
    spreads = (0.0, 0.02, 0.05, 0.1, 0.15)
    rows = []
    for leak, arrive, right in ((0.0, (1, 1, 1, 1, 1), (1, 1, 1, 23 / 24, 9 / 24)),
                                (0.1, (1, 1, 1, 0.5, 0), (1, 1, 0.9, 0, 0))):  # fmt: skip
        rows += [
            _analog_row(leak, 18.0, sp, s, r)
            for sp, s, r in zip(spreads, arrive, right, strict=True)
        ]
    # 7-bit registers, 8-bit noise, no leak: 23 of 24 arrive at spread 0.02, 12 at 0.05
    rows += [
        _analog_row(0.0, 18.0, sp, s, s, sta_bits=7, noise_bits=8.0)
        for sp, s in zip(spreads, (1, 23 / 24, 0.5, 0, 0), strict=True)
    ]
    summary = analog_summary(rows, 0.5)
    assert summary["spread_by_leak"] == {0.0: {18.0: 0.15}, 0.1: {18.0: 0.05}}
    assert summary["lta_spread_by_leak"] == {0.0: {18.0: 0.1}, 0.1: {18.0: 0.02}}
    assert summary["spread_ok"] == {18.0: 0.15}
    both = [r for r in rows if r["sta_bits"] == 7]
    assert _real_ranges(both, 18.0) == {
        0.0: ["7-bit registers with 8-bit noise and mismatch up to 0.02"]
    }
