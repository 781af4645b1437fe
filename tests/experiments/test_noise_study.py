"""The noise study in the quick run: the run-length law, the paired trials, the circuit."""

from __future__ import annotations

import math

import pytest

from .conftest import QuickRun

pytestmark = pytest.mark.slow

MODELS = ("state", "state_positive", "readout")


def _f(v: str) -> float | None:
    return None if v == "" else float(v)


def _by_model(rows, model):
    return sorted((r for r in rows if r["model"] == model), key=lambda r: float(r["ticks"]))


def test_noise_scaling_has_every_model_and_run_lengths_from_10_to_200(quick_run: QuickRun):
    rows = quick_run.csv("noise_scaling.csv")
    assert {"model", "ticks", "bits_free", "p_spurious_hi", "bits_p99", "bits_p99_hi"} <= set(
        rows[0]
    )
    assert "bits_free_hi" not in rows[0]  # a bootstrap of a maximum is capped at it: none
    for model in MODELS:
        rs = _by_model(rows, model)
        assert float(rs[0]["ticks"]) <= 12 and float(rs[-1]["ticks"]) >= 200
        for r in rs:
            assert _f(r["bits_p99_lo"]) <= _f(r["bits_p99"]) <= _f(r["bits_p99_hi"])
            assert _f(r["bits_median"]) <= _f(r["bits_p99"]) <= _f(r["bits_free"])
            assert _f(r["p_spurious_hi"]) == pytest.approx(1 - 0.025 ** (1 / int(r["runs"])))


@pytest.mark.parametrize("model", ["state", "state_positive"])
def test_per_tick_noise_needs_about_half_a_bit_more_per_doubling_of_the_run(quick_run, model):
    rows = _by_model(quick_run.csv("noise_scaling.csv"), model)
    bits = [float(r["bits_free"]) for r in rows]
    assert bits == sorted(bits) and bits[-1] - bits[0] > 1.5  # grows with the run
    fit = next(
        r
        for r in quick_run.csv("noise_scaling_fit.csv")
        if r["model"] == model and r["statistic"] == "bits_free"
    )
    assert 0.4 < float(fit["slope"]) < 0.9  # 1/2 + an extreme-value term
    assert float(fit["slope_lo"]) <= float(fit["slope"]) <= float(fit["slope_hi"])
    t3 = float(fit["ticks_at_3_bits"])
    assert 2 ** ((3 - float(fit["intercept"])) / float(fit["slope"])) == pytest.approx(t3)


def test_positive_noise_needs_one_bit_less_and_readout_stays_below_one_bit(quick_run):
    rows = quick_run.csv("noise_scaling.csv")
    fits = {(r["model"], r["statistic"]): r for r in quick_run.csv("noise_scaling_fit.csv")}
    offset = float(fits[("state_positive", "bits_free")]["offset_to_state"])
    assert 0.5 < offset < 1.5
    assert all(float(r["bits_free"]) < 1.0 for r in rows if r["model"] == "readout")
    assert abs(float(fits[("readout", "bits_free")]["slope"])) < 0.2
    assert fits[("readout", "bits_free")]["ticks_at_3_bits"] == ""  # never reaches 3 bits


def test_fig4_trials_pair_the_second_trial_with_a_fresh_one(quick_run):
    rows = quick_run.csv("fig4_trials.csv")
    assert {(r["model"], float(r["bits"])) for r in rows} == {
        (m, 0.5 * i) for m in MODELS for i in range(17)
    }
    tested = 0
    for r in rows:
        stops, b, c = int(r["stops"]), int(r["second_only"]), int(r["fresh_only"])
        assert b + c <= stops <= int(r["runs"])
        assert 0 <= float(r["mcnemar_p"]) <= 1 and (b + c > 0 or float(r["mcnemar_p"]) == 1)
        if stops:
            diff = float(r["second_success"]) - float(r["fresh_success"])
            assert float(r["paired_diff"]) == pytest.approx(diff)
            assert float(r["paired_diff"]) == pytest.approx((b - c) / stops)
            tested += b + c > 0
        else:
            assert r["second_success"] == "" and r["paired_diff"] == ""
        assert float(r["first_success_lo"]) <= float(r["first_success"])
        assert float(r["replan_success"]) >= float(r["first_success"])
    assert tested > 0


def test_state_positive_threshold_on_paper_maps_matches_the_law_at_their_run_length(quick_run):
    # fig 4 measures state_positive on the paper's maps (~81 ticks) directly; the square-map
    # law predicts it there within a bit
    import json

    summary = json.loads((quick_run.out / "results.json").read_text())
    zero = summary["fig4"]["zero_from"]["state_positive"]
    fit = next(
        r
        for r in summary["noise_scaling"]["fits"]
        if r["model"] == "state_positive" and r["statistic"] == "bits_free"
    )
    ticks = summary["fig4"]["ticks"]["median"]
    predicted = fit["intercept"] + fit["slope"] * math.log2(ticks)
    assert abs(predicted - zero) <= 1.0


def test_analog_ideal_circuit_always_arrives_and_mismatch_without_margin_breaks_it(quick_run):
    rows = quick_run.csv("analog.csv")
    both = [r for r in rows if r["register"] == "both" and float(r["threshold"]) == 0.5]

    def cell(a, bits, spread, noise):
        return next(
            r
            for r in both
            if float(r["inhibition"]) == a
            and r["sta_bits"] == bits
            and float(r["spread"]) == spread
            and r["noise_bits"] == noise
            and float(r["leak"]) == 0
        )

    ideal = cell(18.0, "", 0.0, "")
    assert float(ideal["success_rate"]) == 1 and float(ideal["lta_right_rate"]) == 1
    assert float(cell(10.0, "", 0.0, "")["success_rate"]) == 1  # the bound itself
    assert float(cell(10.0, "", 0.3, "")["success_rate"]) == 0  # no margin for mismatch
    assert float(cell(18.0, "", 0.0, "6")["spontaneous_rate"]) == 1  # ungated noise fires
    for r in both:
        assert float(r["success_lo"]) <= float(r["success_rate"]) <= float(r["success_hi"])


def test_analog_theta_sweep_runs_the_same_circuits_at_another_threshold(quick_run):
    rows = [r for r in quick_run.csv("analog.csv") if float(r["threshold"]) == 0.25]
    # the quick sweep: theta 0.25 at A = 18, 7-bit registers, every spread x noise
    settings = {(float(r["inhibition"]), r["sta_bits"], float(r["leak"])) for r in rows}
    assert settings == {(18.0, "7", 0.0)} and len(rows) == 3 * 3
    cell = {(float(r["spread"]), r["noise_bits"]): r for r in rows}
    assert float(cell[(0.0, "")]["success_rate"]) == 1  # no noise, no mismatch: arrives
    assert float(cell[(0.0, "6")]["spontaneous_rate"]) == 1  # noise > theta fires early
    report = (quick_run.out / "report.md").read_text()
    assert "**The threshold** (theta sweep" in report and "| 18 | 0 | 7 | 0.25 |" in report
    assert '<img src="analog_threshold.png"' in (quick_run.out / "report.html").read_text()


def test_analog_lta_register_must_count_past_the_run_length(quick_run):
    rows = [r for r in quick_run.csv("analog.csv") if r["register"] == "lta"]
    by_bits = {int(r["lta_bits"]): float(r["success_rate"]) for r in rows}
    # paper maps run ~81 ticks: a 6-bit register saturates at 63 toggles, 7 bits hold 127
    assert by_bits[6] == 0 and by_bits[7] == 1


def test_report_explains_the_law_and_answers_the_analog_question(quick_run):
    report = (quick_run.out / "report.md").read_text()
    for text in (
        "half a bit per doubling",
        "Where the paper's 3 bits come from",
        "exactly one bit less than `state`",
        "Which real dynamic ranges suffice",
        "| noise_scaling |",
        "| analog |",
        "rests on",
        "McNemar",
    ):
        assert text in report, text
    html = (quick_run.out / "report.html").read_text()
    assert '<img src="noise_scaling.png"' in html and '<img src="analog.png"' in html
