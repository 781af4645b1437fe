"""analog.csv: success of the physical circuit per (registers, A, leak, spread, noise)."""

from __future__ import annotations

import math

import numpy as np

KEY = (
    "register",
    "threshold",
    "inhibition",
    "leak",
    "sta_bits",
    "lta_bits",
    "spread",
    "noise_bits",
)


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial rate.

    >>> [round(v, 3) for v in wilson(10, 10)]
    [0.722, 1.0]
    """
    if n == 0:
        return (float("nan"), float("nan"))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def analog_rows(tasks, results) -> list[dict]:
    """One row per setting, in the order the tasks built them."""
    cells: dict[tuple, list[dict]] = {}
    for task, result in zip(tasks, results, strict=True):
        p = task.params
        for r in result:
            key = (
                p["register"],
                p["threshold"],
                p["inhibition"],
                p["leak"],
                p["sta_bits"],
                p["lta_bits"],
                r["spread"],
                r["noise_bits"],
            )
            cells.setdefault(key, []).append(r)
    rows = []
    for key, runs in cells.items():
        n = len(runs)
        ok = sum(r["reached"] for r in runs)
        lo, hi = wilson(ok, n)
        rows.append(
            {
                **dict(zip(KEY, key, strict=True)),
                "margin": key[2] / 10.0 - 1.0,  # A over the period-2 bound 8 + 2y = 10
                "runs": n,
                "success_rate": ok / n,
                "success_lo": lo,
                "success_hi": hi,
                "optimal_rate": float(np.mean([r["optimal"] for r in runs])),
                "lta_right_rate": float(np.mean([r["lta_right_fraction"] == 1 for r in runs])),
                "lta_right_fraction": float(np.mean([r["lta_right_fraction"] for r in runs])),
                "spontaneous_rate": float(np.mean([r["spontaneous"] > 0 for r in runs])),
                "fired_rate": float(np.mean([r["fired"] for r in runs])),
                "ticks_ratio_mean": float(np.mean([r["ticks_ratio"] for r in runs])),
            }
        )
    return rows
