"""noise_scaling.csv and noise_scaling_fit.csv: thresholds per run length and the law.

``bits_free`` of a (model, side) cell is the smallest bits from which the mean spurious
count over all its runs is 0, i.e. the largest critical bits of its runs.  A percentile
bootstrap of a largest value can never exceed it (every resample's largest value is one of
the values), so ``bits_free`` gets no bootstrap interval; what it means is said by an exact
binomial bound instead: at ``bits_free`` none of the ``N`` runs has a spurious maximum, so
the chance that a run has one there is at most ``p_spurious_hi = 1 - 0.025**(1/N)`` (the
upper end of the two-sided 95 % Clopper-Pearson interval for 0 of ``N``; the runs count
as independent trials).  ``bits_p99``, the bits from which 99 % of the runs are clean (the
99th percentile of the critical bits), and ``bits_median`` have 95 % percentile-bootstrap
intervals that resample maps (each with all its noise seeds); a high quantile's upper
bound can exceed its estimate.  The fits' intervals come from the same resamples; for
``bits_free`` only the slope's, the intercept's and the offset between models are given
(the fitted value at a run length inherits the cap of the maxima).
"""

from __future__ import annotations

import math

import numpy as np

PAPER_TICKS = 81  # the paper's demo run: core.paper_setup, robot (10, 90), goal (70, 10)
PAPER_BITS = 3.0
GROWING = ("state", "state_positive")  # per-tick models, whose threshold grows with n


def _ci(values) -> tuple[float | None, float | None]:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (None, None)
    lo, hi = np.percentile(v, [2.5, 97.5])
    return (float(lo), float(hi))


def _per_map(runs: list[dict]) -> list[np.ndarray]:
    """Critical bits grouped by map (a bootstrap resamples these groups)."""
    by_map: dict[int, list[float]] = {}
    for r in runs:
        by_map.setdefault(r["map"], []).append(r["critical_bits"])
    return [np.array(v) for _, v in sorted(by_map.items())]


STATISTICS = ("bits_free", "bits_p99", "bits_median")
# the statistics whose bootstrap intervals are honest (not capped at the estimate)
BOOTSTRAPPED = ("bits_p99", "bits_median")


def clopper_pearson_zero(n: int, level: float = 0.95) -> float:
    """Upper end of the two-sided exact binomial (Clopper-Pearson) interval for 0 events in
    ``n`` trials: ``1 - ((1 - level) / 2) ** (1 / n)``.

    >>> round(clopper_pearson_zero(1000), 5)
    0.00368
    """
    return float(1.0 - ((1.0 - level) / 2.0) ** (1.0 / int(n)))


def _stats(groups: list[np.ndarray]) -> tuple[float, float, float]:
    allv = np.concatenate(groups)
    return float(allv.max()), float(np.percentile(allv, 99)), float(np.median(allv))


def _resample(groups, rng, n_boot: int) -> np.ndarray:
    """(n_boot, 3) bootstrap replicates of (bits_free, bits_p99, bits_median)."""
    k = len(groups)
    out = np.empty((n_boot, 3))
    for b in range(n_boot):
        pick = rng.integers(0, k, size=k)
        out[b] = _stats([groups[i] for i in pick])
    return out


def fit_line(x, y) -> tuple[float, float]:
    """Least-squares ``y = intercept + slope * x``; returns ``(slope, intercept)``."""
    slope, intercept = np.polyfit(np.asarray(x, float), np.asarray(y, float), 1)
    return float(slope), float(intercept)


def scaling_rows(models, sides, runs_by_key, rng_for, *, n_boot: int):
    """Rows of noise_scaling.csv and noise_scaling_fit.csv.

    ``runs_by_key[(model, side)]`` holds that cell's per-run dicts (``_scaling.scaling_runs``).
    """
    rows, fits, replicates, points = [], [], {}, {}
    for mi, model in enumerate(models):
        reps, xs, point = [], [], []
        for si, side in enumerate(sides):
            runs = runs_by_key[(model, side)]
            groups = _per_map(runs)
            bits_free, bits_p99, bits_median = _stats(groups)
            boot = _resample(groups, rng_for(mi * 1000 + si), n_boot)
            ticks = np.array([r["ticks"] for r in runs])
            crit = np.array([r["critical_bits"] for r in runs])
            lo_q, hi_q = _ci(boot[:, 1])
            lo_m, hi_m = _ci(boot[:, 2])
            rows.append(
                {
                    "model": model,
                    "side": side,
                    "ticks": float(np.median(ticks)),
                    "ticks_min": int(ticks.min()),
                    "ticks_max": int(ticks.max()),
                    "maps": len(groups),
                    "runs": len(runs),
                    "cells_mean": float(np.mean([r["cells"] for r in runs])),
                    "bits_free": bits_free,
                    "p_spurious_hi": clopper_pearson_zero(len(runs)),
                    "bits_p99": bits_p99,
                    "bits_p99_lo": lo_q,
                    "bits_p99_hi": hi_q,
                    "bits_median": bits_median,
                    "bits_median_lo": lo_m,
                    "bits_median_hi": hi_m,
                    "free_rate_3bits": float(np.mean(crit < PAPER_BITS)),
                    "spurious_at_3_mean": float(np.mean([r["spurious_at_3"] for r in runs])),
                }
            )
            reps.append(boot)
            xs.append(math.log2(float(np.median(ticks))))
            point.append((bits_free, bits_p99, bits_median))
        reps = np.stack(reps, axis=1)  # (n_boot, sides, 3)
        replicates[model], points[model] = reps, np.array(point)
        for j, statistic in enumerate(STATISTICS):
            slope, intercept = fit_line(xs, [p[j] for p in point])
            boot_fits = np.array([fit_line(xs, reps[b, :, j]) for b in range(n_boot)])
            at_paper = boot_fits[:, 1] + boot_fits[:, 0] * math.log2(PAPER_TICKS)
            with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
                ticks_3 = 2.0 ** ((PAPER_BITS - boot_fits[:, 1]) / boot_fits[:, 0])
            grows = model in GROWING  # readout's law is flat: it never reaches 3 bits
            ticks_3 = np.where(boot_fits[:, 0] > 0, ticks_3, np.nan)
            t3 = 2.0 ** ((PAPER_BITS - intercept) / slope) if grows and slope > 0 else None
            honest = statistic in BOOTSTRAPPED  # a fitted value of maxima: no interval
            fits.append(
                {
                    "model": model,
                    "statistic": statistic,
                    "slope": slope,
                    "slope_lo": _ci(boot_fits[:, 0])[0],
                    "slope_hi": _ci(boot_fits[:, 0])[1],
                    "intercept": intercept,
                    "intercept_lo": _ci(boot_fits[:, 1])[0],
                    "intercept_hi": _ci(boot_fits[:, 1])[1],
                    "bits_at_paper_ticks": intercept + slope * math.log2(PAPER_TICKS),
                    "bits_at_paper_ticks_lo": _ci(at_paper)[0] if honest else None,
                    "bits_at_paper_ticks_hi": _ci(at_paper)[1] if honest else None,
                    "ticks_at_3_bits": t3,
                    "ticks_at_3_bits_lo": _ci(ticks_3)[0] if t3 is not None and honest else None,
                    "ticks_at_3_bits_hi": _ci(ticks_3)[1] if t3 is not None and honest else None,
                    "residual_max": float(
                        np.max(
                            np.abs(
                                np.array([p[j] for p in point]) - (intercept + slope * np.array(xs))
                            )
                        )
                    ),
                }
            )
    for f in fits:  # state vs state_positive: the derivation says exactly 1 bit apart
        f["offset_to_state"] = f["offset_to_state_lo"] = f["offset_to_state_hi"] = None
        if f["model"] == "state_positive" and "state" in points and f["model"] in points:
            j = STATISTICS.index(f["statistic"])
            gap = points["state"][:, j] - points[f["model"]][:, j]
            boot = (replicates["state"][:, :, j] - replicates[f["model"]][:, :, j]).mean(axis=1)
            f["offset_to_state"] = float(gap.mean())
            f["offset_to_state_lo"], f["offset_to_state_hi"] = _ci(boot)
    return rows, fits
