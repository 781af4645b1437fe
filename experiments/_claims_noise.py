"""The noise study in the report: degradation below 3 bits, the second trial, the
run-length law behind the paper's 3 bits, and the analog circuit.

``claims(s)`` adds rows to the claims table; ``notes(s)`` gives each section its text.
Every number is read from the run's summary (the same rows as its CSV files).
"""

from __future__ import annotations

import math

from neurofield.experiments._claims_paper import f, fig4_basis

PAPER_BITS = 3.0
SUCCESS = 0.95  # "works" in the analog summaries: success rate at least this


def _ci(row: dict, key: str, digits: int = 2) -> str:
    v, lo, hi = row.get(key), row.get(f"{key}_lo"), row.get(f"{key}_hi")
    if v is None:
        return "n/a"
    if lo is None or hi is None:
        return f"{v:.{digits}f}"
    return f"{v:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _trials(s: dict, model: str) -> list[dict]:
    return sorted((r for r in s["fig4"]["trials"] if r["model"] == model), key=lambda r: r["bits"])


# ---------------------------------------------------------------- claims


def claims(s: dict) -> list[dict]:
    out: list[dict] = []
    if "fig4" in s and "trials" in s["fig4"]:
        out += _fig4_text_claims(s)
    if "noise_scaling" in s:
        out.append(_scaling_claim(s))
    if "analog" in s:
        out.append(_analog_claim(s))
    return out


def _below(s: dict, model: str) -> list[dict]:
    return [r for r in _trials(s, model) if r["bits"] < PAPER_BITS and r["bits"] >= 2.0]


def _fig4_text_claims(s: dict) -> list[dict]:
    models = s["config"]["fig4_models"]
    parts, graceful = [], {}
    for model in models:
        rows = _below(s, model)
        if not rows:
            continue
        graceful[model] = all((r["replan_success_lo"] or 0) >= 0.9 for r in rows)
        parts.append(
            f"`{model}`: "
            + "; ".join(
                f"{r['bits']:g} bits first trial {_ci(r, 'first_success')}, with replanning "
                f"{_ci(r, 'replan_success')}"
                for r in rows
            )
        )
    good = [m for m, ok in graceful.items() if ok]
    bad = [m for m, ok in graceful.items() if not ok]
    out = [
        {
            "figure": "fig 4 text",
            "paper": "Even with less than 3 bits of dynamic range, the performance degradation "
            "is not catastrophic.",
            "measured": ". ".join(parts)
            + ". Read 'not catastrophic' as: with replanning (<= 10 runs) the robot still "
            "reaches the goal in at least 90 % of runs (lower 95 % bound).",
            "basis": "2 and 2.5 bits; " + fig4_basis(s),
            "verdict": (
                "agrees"
                if not bad
                else (
                    "differs"
                    if not good
                    else f"agrees for {', '.join(good)}; differs for {', '.join(bad)}"
                )
            ),
        }
    ]
    to_go = [
        (m, r) for m in models for r in _trials(s, m) if r["stops"] > 0 and r["to_go"] is not None
    ]
    if to_go:
        closer = [x for x in to_go if (x[1]["to_go_hi"] or 1) < 1]
        worst = max(to_go, key=lambda x: x[1]["to_go"])
        out.append(
            {
                "figure": "fig 4 text",
                "paper": "LTA noise may cause the robot to stop early, but upon stopping the "
                "robot is closer to the desired terminal state.",
                "measured": f"In {len(closer)} of {len(to_go)} settings with early stops the "
                "distance still to go is below 1 (upper 95 % bound); the largest, "
                f"{_ci(worst[1], 'to_go')}, is `{worst[0]}` at {worst[1]['bits']:g} bits, "
                "where the robot stops within a few cells of the start.",
                "basis": fig4_basis(s),
                "verdict": "agrees"
                if len(closer) == len(to_go)
                else "partly: not at the noisiest settings",
            }
        )
    tested = [
        (m, r) for m in models for r in _trials(s, m) if r["second_only"] + r["fresh_only"] > 0
    ]
    better = [
        x for x in tested if x[1]["second_only"] > x[1]["fresh_only"] and x[1]["mcnemar_p"] < 0.05
    ]
    worse = [
        x for x in tested if x[1]["second_only"] < x[1]["fresh_only"] and x[1]["mcnemar_p"] < 0.05
    ]
    if any(r["stops"] for m in models for r in _trials(s, m)):
        best = max(tested, key=lambda x: x[1]["paired_diff"]) if tested else None
        out.append(
            {
                "figure": "fig 4 text",
                "paper": "Because the robot is closer to its goal there will be a greater "
                "probability of success in the second trial.",
                "measured": (
                    f"Paired test (after an early stop, a trial from the stop vs a fresh trial "
                    f"from the start with the same map and noise seed): the second trial is "
                    f"significantly better (McNemar p < 0.05) in {len(better)} of {len(tested)} "
                    f"settings with discordant pairs and significantly worse in {len(worse)}"
                    + (
                        f"; largest gain `{best[0]}` at {best[1]['bits']:g} bits: "
                        f"{_ci(best[1], 'second_success')} vs {_ci(best[1], 'fresh_success')}, "
                        f"difference {_ci(best[1], 'paired_diff')}"
                        if best
                        else ""
                    )
                    + ". Where both always fail the claim cannot show. Under per-tick noise "
                    "the second run is also shorter, so it accumulates less noise."
                ),
                "basis": "runs that stopped early; " + fig4_basis(s),
                "verdict": "agrees"
                if better and not worse
                else ("differs" if worse else "untested"),
            }
        )
    return out


def _fit(s: dict, model: str, statistic: str = "bits_free") -> dict | None:
    for r in s["noise_scaling"]["fits"]:
        if r["model"] == model and r["statistic"] == statistic:
            return r
    return None


def _scaling_basis(s: dict) -> str:
    c = s["config"]
    rows = s["noise_scaling"]["rows"]
    return (
        "`state`, `state_positive` and `readout` LTA noise; "
        f"{c['scaling_maps']} square maps x {c['scaling_seeds']} seeds per side and model "
        f"(20 % random obstacles), runs of {min(r['ticks_min'] for r in rows)}-"
        f"{max(r['ticks_max'] for r in rows)} ticks"
    )


def _p_spurious(s: dict, model: str) -> str:
    """The exact binomial bound at ``bits_free`` in words (largest over the run lengths)."""
    rows = [r for r in s["noise_scaling"]["rows"] if r["model"] == model]
    runs = min(r["runs"] for r in rows)
    return f"{max(r['p_spurious_hi'] for r in rows):.2%} (0 of {runs} runs)"


def _scaling_claim(s: dict) -> dict:
    st, pos, ro = (_fit(s, m) for m in ("state", "state_positive", "readout"))
    pos_med = _fit(s, "state_positive", "bits_median")
    st_med = _fit(s, "state", "bits_median")
    pos_q, st_q = _fit(s, "state_positive", "bits_p99"), _fit(s, "state", "bits_p99")
    return {
        "figure": "noise_scaling",
        "paper": "(not in the paper) Where do the paper's 3 bits come from, and why does the "
        "`state` model need more on the demo map?",
        "measured": (
            f"The worst run's bits (bits_free) grow like {_ci(st, 'slope')} bits per doubling "
            f"of the run length under `state` and {_ci(pos, 'slope')} under `state_positive`, "
            f"the median run's like {_ci(st_med, 'slope')} and {_ci(pos_med, 'slope')} "
            f"(prediction 1/2 plus a small extreme-value term, larger for one run); "
            f"`state_positive` needs {_ci(pos, 'offset_to_state')} bits less "
            f"(prediction: exactly 1); `readout` stays at {f(ro['bits_at_paper_ticks'])}"
            f" bits (slope {ro['slope']:.2f}; bound: < 1 always). The paper's positive noise "
            f"needs exactly 3 bits for runs of {_ticks_at_3(s, pos)} ticks (no spurious maximum "
            f"in any run) to {_ticks_at_3(s, pos_med)} ticks (in a typical run); the 81-tick "
            f"demo run needs {_ci(pos, 'bits_at_paper_ticks', 1)} bits for no spurious maximum "
            "in any run (there a run has one with probability at most "
            f"{_p_spurious(s, 'state_positive')}, exact binomial 95 % bound) and "
            f"{_ci(pos_q, 'bits_at_paper_ticks', 1)} for 99 % of the runs (`state`: "
            f"{_ci(st, 'bits_at_paper_ticks', 1)} and {_ci(st_q, 'bits_at_paper_ticks', 1)})."
        ),
        "basis": _scaling_basis(s),
        "verdict": "explains the 3 bits: positive per-tick noise on a short run",
    }


def _analog_claim(s: dict) -> dict:
    summary = analog_summary(s["analog"]["rows"], s["analog"]["threshold"])
    thetas = theta_summary(s["analog"]["rows"], s["config"])
    theta_text = _theta_sentence(thetas, s["analog"]["threshold"])
    parts = _spread_text(summary["spread_by_leak"])
    lta_parts = _spread_text(summary["lta_spread_by_leak"])
    noise = "; ".join(
        f"{f(v)} full-scale bits with leak {leak:g}" for leak, v in summary["noise_ok"].items()
    )
    return {
        "figure": "analog",
        "paper": "(conclusion) Low sensitivity to noise supports the feasibility of analog VLSI "
        "implementations; analog dynamic ranges are at most 6 to 8 bits.",
        "measured": (
            f"Largest mismatch spread at which the robot reaches the goal in >= {SUCCESS:.0%} "
            f"of runs (exact registers, no noise): {parts}; at which the LTA is also the ideal "
            f"field's in >= {SUCCESS:.0%} of runs: {lta_parts}{_arrives_wrong(s)}. Ungated "
            "noise (A = 18, "
            f"no mismatch, exact registers) needs {noise}. Registers: the STA needs "
            f"{f(summary['register_ok'].get('sta'))} bits, the LTA "
            f"{f(summary['register_ok'].get('lta'))} bits (it must count the ~81 toggles). "
            "Without a leak, ungated noise integrates on silent neurons until they fire on "
            f"their own.{theta_text}"
        ),
        "basis": f"`core.analog` circuit, threshold {s['analog']['threshold']:g}"
        + (
            f" (sweep: {', '.join(f'{t:g}' for t in s['config']['analog_thresholds'])})"
            if thetas
            else ""
        )
        + f"; {s['config']['analog_maps']} paper maps x {s['config']['analog_seeds']} device "
        "and noise seeds per setting; runs until the robot fires (ideally 81 ticks)",
        "verdict": summary["verdict"] + _theta_verdict(thetas, s["analog"]["threshold"]),
    }


def _spread_text(by_leak: dict) -> str:
    """``leak 0: A = 10: 0, A = 12: 0.05, ...; leak 0.1: ...``."""
    return "; ".join(
        f"leak {leak:g}: " + ", ".join(f"A = {a:g}: {f(v)}" for a, v in per_a.items())
        for leak, per_a in by_leak.items()
    )


def _arrives_wrong(s: dict) -> str:
    """The cell where the two criteria part most: the robot arrives, the LTA is wrong."""
    rows = [
        r
        for r in s["analog"]["rows"]
        if r["register"] == "both"
        and r.get("threshold", s["analog"]["threshold"]) == s["analog"]["threshold"]
        and r["sta_bits"] is None
        and r["noise_bits"] is None
        and r["success_rate"] >= SUCCESS
        and "lta_right_rate" in r
    ]
    if not rows:
        return ""
    r = min(rows, key=lambda r: (r["lta_right_rate"], r["leak"], -r["inhibition"]))
    if r["lta_right_rate"] >= SUCCESS:
        return ""
    right = round(r["lta_right_rate"] * r["runs"])
    return (
        f" (at A = {r['inhibition']:g}, leak {r['leak']:g}, spread {r['spread']:g} the robot "
        f"arrives in {r['success_rate']:.0%} of runs but the LTA is right in only {right} of "
        f"{r['runs']}: the robot needs an LTA that ascends to the goal, not the ideal one)"
    )


def _or_none(v) -> str:
    return "none" if v is None else f(v)


def _bits_list(values) -> str:
    return " or ".join(f"{v:g}" for v in values)


def _theta_sentence(thetas: list[dict], base: float) -> str:
    """The theta sweep in one sentence: which thresholds let 6-8-bit noise through."""
    others = [t for t in thetas if t["threshold"] != base]
    if not others:
        return ""
    bits = "/".join(sorted({f(t["bits"]) for t in thetas}))
    if any(t["robust"] is None for t in others):
        return f" Threshold sweep ({bits}-bit registers): mismatch 0.05 or 6-8-bit noise not run."
    works = [t for t in others if t["robust"]]
    parts = [
        f"theta {t['threshold']:g} at A = {t['inhibition']:g}, leak {t['leak']:g}: "
        f"{_bits_list(t['robust'])}-bit noise (without mismatch from {_or_none(t['noise_ok'])} "
        "bits)"
        for t in works
    ]
    rest = len(others) - len(works)
    return (
        f" Threshold sweep ({bits}-bit registers; 6-8-bit noise with >= {SUCCESS:.0%} success "
        "at mismatch 0 and 0.05): "
        + ("; ".join(parts) if parts else "none")
        + (f"; none of the other {rest} (A, leak, theta) settings" if rest and parts else "")
        + "."
    )


def _theta_verdict(thetas: list[dict], base: float) -> str:
    known = [t for t in thetas if t["threshold"] != base and t["robust"] is not None]
    better = [t for t in known if t["robust"]]
    if not better:
        return "; no other threshold adds a 6-8-bit circuit" if known else ""
    return "; other thresholds: " + ", ".join(
        f"theta {t['threshold']:g} (A = {t['inhibition']:g}, leak {t['leak']:g}, "
        f"{f(t['bits'])}-bit registers) with {_bits_list(t['robust'])}-bit noise"
        for t in better
    )


def theta_summary(rows: list[dict], cfg: dict) -> list[dict]:
    """Per (A, leak, register bits, theta) of the theta sweep: what the circuit tolerates.

    ``noise_ok``: smallest noise bits from which every noise level has success >= SUCCESS
    without mismatch; ``spread_ok``: the largest spread up to which every one has it
    without noise; ``robust``: the 6-8-bit noises with it at spreads 0 and 0.05 (``None``
    when the grid lacks one of those cells).
    """
    thresholds = cfg.get("analog_thresholds") or ()
    if not thresholds:
        return []
    thetas = sorted({cfg["analog_threshold"], *thresholds})
    out = []
    for a in cfg["analog_threshold_inhibition"]:
        for leak in cfg["analog_leak"]:
            for bits in cfg["analog_threshold_bits"]:
                for theta in thetas:
                    index = {
                        (r["spread"], r["noise_bits"]): r
                        for r in rows
                        if r["register"] == "both"
                        and r["threshold"] == theta
                        and r["inhibition"] == a
                        and r["leak"] == leak
                        and r["sta_bits"] == bits
                    }
                    if not index:
                        continue

                    def ok(spread, noise, index=index):
                        r = index.get((spread, noise))
                        return r is not None and r["success_rate"] >= SUCCESS

                    noise_ok = None
                    finite = {n for _, n in index if n is not None}
                    for nb in sorted(finite, reverse=True):  # the finite noises, least first
                        if not ok(0.0, nb):
                            break
                        noise_ok = nb
                    spread_ok = None
                    for sp in sorted({s for s, _ in index}):
                        if not ok(sp, None):
                            break
                        spread_ok = sp
                    cells = [(sp, nb) for sp in (0.0, 0.05) for nb in (6.0, 7.0, 8.0)]
                    robust = None  # not known unless the grid has every one of these cells
                    if all(c in index for c in cells):
                        robust = [nb for nb in (6.0, 7.0, 8.0) if ok(0.0, nb) and ok(0.05, nb)]
                    out.append(
                        {
                            "threshold": theta,
                            "inhibition": a,
                            "leak": leak,
                            "bits": bits,
                            "noise_ok": noise_ok,
                            "spread_ok": spread_ok,
                            "robust": robust,
                            "index": index,
                        }
                    )
    return out


# ---------------------------------------------------------------- analog summary


def _bits_key(b):
    return math.inf if b is None else b


def _tolerated(ok: set, spreads: list[float]) -> float | None:
    """The largest spread up to which every spread of the grid is in ``ok`` (None: not 0)."""
    best = None
    for sp in spreads:
        if sp not in ok:
            break
        best = sp
    return best


def _real_ranges(both: list[dict], a: float) -> dict[float, list[str]]:
    """Per leak, the (register, noise) pairs within 6-8 bits that work at ``A = a``.

    "Works" means success >= SUCCESS up to mismatch 0.05 (robust) or at least without
    mismatch; a pair that works only below 0.05 says up to which spread ("up to mismatch
    0.02", "no mismatch" when only at 0).
    """
    spreads = sorted({r["spread"] for r in both})
    out: dict[float, list[str]] = {}
    for leak in sorted({r["leak"] for r in both}):
        pairs = []
        for bits in (6, 7, 8):
            robust, weak = [], {}
            for noise in (6.0, 7.0, 8.0):
                ok = {
                    r["spread"]
                    for r in both
                    if r["leak"] == leak
                    and r["inhibition"] == a
                    and r["sta_bits"] == bits
                    and r["noise_bits"] == noise
                    and r["success_rate"] >= SUCCESS
                }
                upto = _tolerated(ok, spreads)
                if upto is not None and upto >= 0.05:
                    robust.append(f"{noise:g}")
                elif upto is not None:
                    weak.setdefault(upto, []).append(f"{noise:g}")
            if robust:
                pairs.append(f"{bits}-bit registers with {' or '.join(robust)}-bit noise")
            for upto, noises in sorted(weak.items()):
                limit = "no mismatch" if upto == 0 else f"mismatch up to {upto:g}"
                noise = " or ".join(noises)
                pairs.append(f"{bits}-bit registers with {noise}-bit noise and {limit}")
        if pairs:
            out[leak] = pairs
    return out


def analog_summary(rows: list[dict], threshold: float) -> dict:
    """The phase diagram in numbers (at ``threshold``): what each margin, leak and register
    tolerates."""
    both = [
        r for r in rows if r["register"] == "both" and r.get("threshold", threshold) == threshold
    ]
    index = {
        (r["inhibition"], r["leak"], r["sta_bits"], r["spread"], r["noise_bits"]): r for r in both
    }
    a_values = sorted({r["inhibition"] for r in both})
    leaks = sorted({r["leak"] for r in both})
    spreads = sorted({r["spread"] for r in both})
    noises = sorted({r["noise_bits"] for r in both}, key=_bits_key)

    def ok(a, leak, bits, spread, noise):
        r = index.get((a, leak, bits, spread, noise))
        return r is not None and r["success_rate"] >= SUCCESS

    def lta_ok(a, leak, spread):
        r = index.get((a, leak, None, spread, None))
        return r is not None and r.get("lta_right_rate", 0.0) >= SUCCESS

    # mismatch tolerance (exact registers, no noise) per leak: the robot reaches the goal,
    # and (stricter) the LTA is the ideal one
    spread_by_leak, lta_spread_by_leak = {}, {}
    for leak in leaks:
        spread_by_leak[leak], lta_spread_by_leak[leak] = {}, {}
        for a in a_values:
            arrive = {sp for sp in spreads if ok(a, leak, None, sp, None)}
            right = {sp for sp in spreads if lta_ok(a, leak, sp)}
            spread_by_leak[leak][a] = _tolerated(arrive, spreads)
            lta_spread_by_leak[leak][a] = _tolerated(right, spreads)
    spread_ok = spread_by_leak.get(0.0, {a: None for a in a_values})
    noise_ok = {}
    a_top = max(a_values) if a_values else None
    for leak in leaks:
        best = None
        for nb in reversed(noises):
            if not ok(a_top, leak, None, 0.0, nb):
                break
            best = nb
        noise_ok[leak] = best
    register_ok = {}
    for register in ("sta", "lta"):
        rs = sorted(
            (r for r in rows if r["register"] == register), key=lambda r: r[f"{register}_bits"]
        )
        best = None
        for r in reversed(rs):
            if r["success_rate"] < 1:
                break
            best = r[f"{register}_bits"]
        register_ok[register] = best
    real = _real_ranges(both, a_top)
    if not real:
        verdict = "differs: no circuit with 6-8 bits of registers and noise reaches the goal"
    else:
        verdict = "partly: inside 6-8 bits only " + "; ".join(
            f"{'with' if leak else 'without'} a leak: {', '.join(pairs)}"
            for leak, pairs in real.items()
        )
    return {
        "spread_ok": spread_ok,
        "spread_by_leak": spread_by_leak,
        "lta_spread_by_leak": lta_spread_by_leak,
        "noise_ok": noise_ok,
        "register_ok": register_ok,
        "real": real,
        "verdict": verdict,
    }


# ---------------------------------------------------------------- section notes


def notes(s: dict) -> dict[str, list]:
    out: dict[str, list] = {}
    if "fig4" in s and "trials" in s["fig4"]:
        out["fig4"] = _fig4_notes(s)
    if "noise_scaling" in s:
        out["noise_scaling"] = _scaling_notes(s)
    if "analog" in s:
        out["analog"] = _analog_notes(s)
    return out


def _fig4_notes(s: dict) -> list:
    rows = [
        r
        for m in s["config"]["fig4_models"]
        for r in _trials(s, m)
        if r["stops"] > 0 and r["bits"] <= 4.5
    ]
    table = [
        [
            f"`{r['model']}`",
            f"{r['bits']:g}",
            _ci(r, "first_success"),
            str(r["stops"]),
            _ci(r, "to_go"),
            _ci(r, "second_success"),
            _ci(r, "fresh_success"),
            _ci(r, "paired_diff"),
            f"{r['second_only']} / {r['fresh_only']}",
            f"{r['mcnemar_p']:.2g}",
            _ci(r, "replan_success"),
        ]
        for r in rows
    ]
    return [
        (
            "p",
            "The paper's two claims about early stops, as a paired comparison. For every run "
            "that stopped early, a second trial starts from the stop and a fresh first trial "
            "from the start, both with the same noise seed on the same map: they differ only "
            "in where the robot starts. `second / fresh only` counts the discordant pairs "
            "(McNemar's exact test); intervals resample maps.",
        ),
        (
            "table",
            [
                "model",
                "bits",
                "first trial",
                "stops",
                "still to go",
                "second trial",
                "fresh trial",
                "second - fresh",
                "second / fresh only",
                "McNemar p",
                "with replanning",
            ],
            table,
        ),
    ]


def _corrections(s: dict) -> dict:
    """The extreme-value term 1/ln M of the law, for the worst of all runs and for one run."""
    rows = [r for r in s["noise_scaling"]["rows"] if r["model"] == "state"]
    many = [math.log(r["cells_mean"] * r["runs"]) for r in rows]
    one = [math.log(r["cells_mean"]) for r in rows if r["cells_mean"] > 1]
    return {
        "bits_free": (1 / max(many), 1 / min(many)),
        "bits_median": (1 / max(one), 1 / min(one)),
    }


def _consistent(fit: dict, lo: float, hi: float) -> str:
    overlap = fit["slope_lo"] <= 0.5 + hi and fit["slope_hi"] >= 0.5 + lo
    return "consistent with" if overlap else "outside"


def _both(a: dict, b: dict, corr: tuple[float, float]) -> str:
    x, y = _consistent(a, *corr), _consistent(b, *corr)
    return f"both {x}" if x == y else f"{x} / {y}"


def _ticks_at_3(s: dict, fit: dict) -> str:
    t = fit["ticks_at_3_bits"]
    if not t:
        return "never (flat)"
    shortest = min(r["ticks"] for r in s["noise_scaling"]["rows"])
    lo, hi = fit["ticks_at_3_bits_lo"], fit["ticks_at_3_bits_hi"]
    text = f"{t:.0f}" if lo is None or hi is None else f"{t:.0f} [{lo:.0f}, {hi:.0f}]"
    return text + (" (extrapolated below the shortest runs)" if t < shortest else "")


def _scaling_notes(s: dict) -> list:
    fits = s["noise_scaling"]["fits"]
    st, pos, ro = (_fit(s, m) for m in ("state", "state_positive", "readout"))
    pos_med, st_med = _fit(s, "state_positive", "bits_median"), _fit(s, "state", "bits_median")
    pos_q = _fit(s, "state_positive", "bits_p99")
    rows = s["noise_scaling"]["rows"]
    corr = _corrections(s)
    c_free, c_med = corr["bits_free"], corr["bits_median"]
    table = [
        [
            f"`{r['model']}`",
            r["statistic"],
            _ci(r, "slope"),
            _ci(r, "intercept"),
            f"{r['residual_max']:.2f}",
            _ci(r, "bits_at_paper_ticks", 1),
            _ticks_at_3(s, r),
            _ci(r, "offset_to_state") if r["offset_to_state"] is not None else "",
        ]
        for r in fits
    ]
    runs = next(r["runs"] for r in rows if r["model"] == "state_positive")
    single_gap = pos["bits_at_paper_ticks"] - pos_med["bits_at_paper_ticks"]
    readout_max = max(r["bits_free"] for r in rows if r["model"] == "readout")
    return [
        (
            "p",
            "**The measurement.** On square maps of side 10 to 200 (20 % random obstacles, goal "
            "top-left, robot bottom-right) each run's noise is drawn once at unit amplitude; "
            "since noise of `2**-bits` scales it exactly, the bits above which that run has no "
            "spurious maximum follow in closed form (each cell is a spurious maximum on an "
            "interval of amplitudes; tested against `core.count_spurious_maxima`). "
            "`bits_free` is the largest of these over all runs of a side - the smallest bits "
            "from which the mean spurious count is 0 - and `bits_median` the median run's; the "
            "fits are least squares on `log2 n` (n = median run length of the side). A "
            "percentile bootstrap of a largest value can never exceed it, so `bits_free` and "
            "what the fit predicts from it carry no bootstrap interval; instead, at "
            "`bits_free` none of a side's runs has a spurious maximum, so a run has one there "
            "with probability at most `1 - 0.025**(1/N)` for N runs (the exact binomial, "
            f"Clopper-Pearson, 95 % bound: {_p_spurious(s, 'state')} here; the runs count as "
            "independent trials). `bits_p99`, the bits from which 99 % of the runs are clean, "
            "has an interval that can exceed it (95 % percentile bootstrap over maps, each "
            "with all its seeds), and so have `bits_median` and every slope and offset.",
        ),
        (
            "p",
            "**The law.** After `n` ticks a neuron holds `w_i = max(0, n - rho_i) + a S_i`, "
            "`S_i` the sum of the `n` unit noises it received (every free neuron gets all `n`). "
            "A reached cell is a spurious maximum only if it beats its uphill neighbour `j` "
            "(one LTA step higher): `a (S_i - S_j) >= 1`. `S_i - S_j` has mean 0 and variance "
            "`2 n sigma^2` (`sigma^2 = 1/3` for U[-1, 1], `1/12` for U[0, 1]; the positive "
            "model's mean `n a / 2` is the same on every neuron and cancels), so by the central "
            "limit theorem a cell fails with probability `P(Z >= 1 / (a sigma sqrt(2n)))`. Over "
            "`M` candidate cells the first failure appears when that argument is "
            "`z_M ~ sqrt(2 ln M)`: `bits_free = (1/2) log2 n + log2(sigma sqrt(2) z_M)`. "
            "Predictions: (1) **half a bit per doubling** of the run length, plus `1/ln M` "
            "from `z_M`, since `M` grows like `n^2` on square maps: "
            f"{c_free[0]:.2f}-{c_free[1]:.2f} for `bits_free` (M = cells x {runs} runs), "
            f"{c_med[0]:.2f}-{c_med[1]:.2f} for one run (M = its cells); (2) **`state_positive` "
            "needs exactly one bit less than `state`**: a U[0, a] draw is a U[-a/2, a/2] draw "
            "plus `a/2`, and the constant cancels, so positive noise at b bits is zero-mean "
            "noise at b + 1 bits; (3) **`readout`** adds one draw, `|u_i - u_j| < 2`, so a "
            "spurious maximum needs `2a > 1`: `bits_free < 1` at every run length.",
        ),
        (
            "table",
            [
                "model",
                "statistic",
                "slope [bits per doubling]",
                "intercept",
                "max residual",
                "bits at 81 ticks",
                "ticks at 3 bits",
                "bits less than `state`",
            ],
            table,
        ),
        (
            "p",
            f"**Check against the law.** `bits_free` slopes {_ci(st, 'slope')} (`state`) and "
            f"{_ci(pos, 'slope')} (`state_positive`) are {_both(st, pos, c_free)} 1/2 + "
            f"{c_free[0]:.2f}-{c_free[1]:.2f}; the median run's slopes {_ci(st_med, 'slope')} / "
            f"{_ci(pos_med, 'slope')} are {_both(st_med, pos_med, c_med)} 1/2 + "
            f"{c_med[0]:.2f}-{c_med[1]:.2f} (a single run has fewer cells, so its extreme-value "
            f"term is larger). `state_positive` needs {_ci(pos, 'offset_to_state')} bits less "
            f"than `state` (`bits_median`: {_ci(pos_med, 'offset_to_state')}) against exactly 1. "
            f"`readout`: slope {_ci(ro, 'slope')} against 0, every `bits_free` below 1 "
            f"(largest {readout_max:.4f}).",
        ),
        (
            "p",
            "**Where the paper's 3 bits come from.** Under the literal model of the paper "
            "(positive noise entering the LTA at every tick), 3 bits is the measured threshold "
            f"for runs of {_ticks_at_3(s, pos)} ticks when no run of {runs} may have a spurious "
            f"maximum, and of {_ticks_at_3(s, pos_med)} ticks for a typical single run - a robot "
            "that many cells from the goal. The 81-tick demo run needs "
            f"{_ci(pos, 'bits_at_paper_ticks', 1)} bits when none of {runs} runs may have a "
            f"spurious maximum ({_ci(pos_q, 'bits_at_paper_ticks', 1)} for 99 % of the runs, "
            f"{_ci(pos_med, 'bits_at_paper_ticks', 1)} for the median run), "
            f"the zero-mean `state` model {_ci(st, 'bits_at_paper_ticks', 1)}; "
            "fig. 4 measures both on the paper's maps directly. The paper does not say how far "
            "its noisy runs went or how many it made: its 3 bits fit positive per-tick noise on "
            "runs of a few tens of ticks, or readout-like noise at any length (which needs less "
            "than 1 bit), but not per-tick noise over the demo's 81 ticks. How many runs count "
            f"matters too: at 81 ticks the worst of {runs} runs needs {single_gap:.1f} bits more "
            "than the median one.",
        ),
    ]


def _analog_notes(s: dict) -> list:
    rows = s["analog"]["rows"]
    threshold = s["analog"]["threshold"]
    summary = analog_summary(rows, threshold)
    both = [
        r for r in rows if r["register"] == "both" and r.get("threshold", threshold) == threshold
    ]
    leaks = sorted({r["leak"] for r in both})
    real_table = []
    for leak in leaks:
        for a in sorted({r["inhibition"] for r in both}):
            for spread in (0.0, 0.05):
                cells = []
                for bits in (6, 7, 8, None):
                    for noise in (6.0, 7.0, 8.0):
                        r = next(
                            (
                                x
                                for x in both
                                if x["leak"] == leak
                                and x["inhibition"] == a
                                and x["spread"] == spread
                                and x["sta_bits"] == bits
                                and x["noise_bits"] == noise
                            ),
                            None,
                        )
                        cells.append("" if r is None else f"{r['success_rate']:.2f}")
                if any(cells):
                    real_table.append([f"{leak:g}", f"{a:g}", f"{spread:g}", *cells])
    header = ["leak", "A", "spread"] + [
        f"reg {'exact' if b is None else b} / noise {n:g}"
        for b in (6, 7, 8, None)
        for n in (6, 7, 8)
    ]
    return [
        (
            "p",
            "**The model** (`core.analog.AnalogField`): a neuron is active when `x > theta` "
            f"(theta = {threshold:g} coupling currents); noise `U[-a, a]` enters every free "
            "neuron's input at every tick, whether a current flows or not (the gated "
            "`sta_noise_bits` never reaches a silent neuron); each neuron's `A`, each synapse's "
            "`D_kl`, the goal's `y` and each neuron's `lambda` are drawn once as "
            "`nominal (1 + spread N(0, 1))`; `x` and `w` are stored in registers of `2**bits` "
            "levels over their full scale after every tick (STA: `[0, 8 + 2y] = [0, 10]` "
            "currents; LTA: one level per toggle, a saturating counter of `2**bits - 1`); an "
            "optional leak takes a fraction of `x` each tick. With no "
            "spread, noise or leak, exact registers and `0 < theta < min(1, y)` it is Eq. 4-5 "
            "float for float (tested). Bits here are **full-scale bits**, what a circuit's "
            "dynamic range means: noise of B bits has amplitude `10 * 2**-B` currents, i.e. "
            "`B - 3.3` bits in the paper's units. Success = the robot's Eq. 7 ascent of the "
            "circuit's LTA reaches the goal.",
        ),
        (
            "ul",
            [
                "**Mismatch against the margin over A = 8 + 2y.** Largest spread with success "
                f"(the robot arrives) >= {SUCCESS:.0%} (no noise, exact registers): "
                + _spread_text(summary["spread_by_leak"])
                + f"; with the LTA right (the ideal field's) in >= {SUCCESS:.0%} of runs: "
                + _spread_text(summary["lta_spread_by_leak"])
                + _arrives_wrong(s)
                + ".",
                "**Ungated noise.** Smallest noise bits with success "
                f">= {SUCCESS:.0%} (A = {max(summary['spread_ok']):g}, no mismatch, exact "
                "registers): "
                + ", ".join(f"leak {k:g}: {f(v)}" for k, v in summary["noise_ok"].items())
                + ". Without a leak a silent neuron integrates its noise as a random walk and "
                "fires on its own once it passes theta, starting a wave of its own (a spurious "
                "maximum); a register coarser than twice the noise rounds the noise away.",
                "**Registers alone** (A = 18, no noise or mismatch): the STA register works from "
                f"{f(summary['register_ok'].get('sta'))} bits, the LTA register from "
                f"{f(summary['register_ok'].get('lta'))} bits - it counts one step per toggle "
                "and saturates after `2**bits - 1`, so it needs `2**bits > n` for a run of n "
                "ticks.",
            ],
        ),
        (
            "p",
            "**Which real dynamic ranges suffice** (success rate, the paper's 6-8 bits for "
            "both registers and noise):",
        ),
        ("table", header, real_table),
        *_theta_notes(s),
    ]


def _theta_notes(s: dict) -> list:
    thetas = theta_summary(s["analog"]["rows"], s["config"])
    if not thetas:
        return []
    base = s["analog"]["threshold"]
    table = []
    for t in thetas:
        cells = [
            f"{t['index'][(sp, nb)]['success_rate']:.2f}" if (sp, nb) in t["index"] else ""
            for sp in (0.0, 0.05)
            for nb in (6.0, 7.0, 8.0)
        ]
        table.append(
            [
                f"{t['inhibition']:g}",
                f"{t['leak']:g}",
                f(t["bits"]),
                f"{t['threshold']:g}" + (" (main grid)" if t["threshold"] == base else ""),
                _or_none(t["noise_ok"]),
                _or_none(t["spread_ok"]),
                *cells,
            ]
        )
    header = [
        "A",
        "leak",
        "registers",
        "theta",
        "noise bits needed (no mismatch)",
        "largest spread (no noise)",
    ] + [f"spread {sp:g} / noise {nb:g}" for sp in (0.0, 0.05) for nb in (6, 7, 8)]
    return [
        (
            "p",
            "**The threshold** (theta sweep, `analog_threshold.png`): a higher theta needs more "
            "integrated noise before a silent neuron fires on its own, but a weaker drawn "
            "synapse or rate (mismatch) must still lift a driven neuron above it (one current "
            "is 1 nominally, so theta must stay below 1). Success rates (robot reaches the "
            f"goal, >= {SUCCESS:.0%} counts as working):",
        ),
        ("table", header, table),
    ]
