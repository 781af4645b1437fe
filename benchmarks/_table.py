"""What the engine benchmarks share: the best-of timer and the ratio table."""

from __future__ import annotations

import math
import time


def best_time(fn, repeat):
    """Best wall time of ``repeat`` calls after one warm-up call; returns (seconds, result)."""
    out = fn()
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def print_table(rows, *, name=12, what=58, target=9):
    """Rows ``(map, measure, ratio, target, ours seconds or None)`` as a fixed-width table
    (``name``, ``what``, ``target``: column widths)."""
    head = f"{'map':<{name}} {'measure':<{what}} {'ratio':>9} {'target':>{target}}"
    print(f"{head} {'ours [ms]':>10}")
    for label, measure, ratio, goal, ours in rows:
        ms = "" if ours is None else f"{ours * 1e3:.1f}"
        print(f"{label:<{name}} {measure:<{what}} {ratio:>9.2f} {goal:>{target}} {ms:>10}")
