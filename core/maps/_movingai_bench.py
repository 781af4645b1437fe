"""Our optimal lengths against a MovingAI scenario file's, timed per query (private; the
public names are re-exported by `core.maps`; ``neurofield bench movingai`` prints them)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ._movingai import length_matches, read_movingai_map, read_movingai_scen


def sample_evenly(n: int, limit: int | None) -> list[int]:
    """Indices of at most ``limit`` of ``n`` items, evenly spaced, first and last included."""
    if limit is None or limit >= n:
        return list(range(n))
    if limit < 1:
        return []
    if limit == 1:
        return [0]
    return sorted({round(i * (n - 1) / (limit - 1)) for i in range(limit)})


def _map_for(scen_path: Path) -> Path:
    map_path = scen_path.with_name(scen_path.name.removesuffix(".scen"))
    if not map_path.is_file():
        raise ValueError(f"{scen_path.name}: map file {map_path.name} not found beside it")
    return map_path


def bench_movingai_scen(
    scen_path: Path,
    *,
    metric: str,
    engine: str,
    corner_cutting: bool,
    limit: int | None,
    progress=None,
) -> dict:
    """Run one ``NAME.map.scen`` against the ``NAME.map`` beside it.

    ``engine="exact"`` computes one distance field per distinct goal (its time shared by
    that goal's queries); ``engine="astar"`` prepares one ``core.PathFinder`` for the map
    (its time shared by all queries) and asks it once per scenario; else ``core.plan``
    runs once per scenario. ``limit`` samples that
    many scenarios evenly (`sample_evenly`); ``progress.update(n)`` is called as they go.

    Returns
    -------
    dict with ``map``, ``scenarios`` (run), ``of`` (in the file), ``matches``, ``mean_ms``
    and ``p99_ms`` per query, and ``mismatches`` (line, start, goal, ours, printed).
    """
    # the engines measured, from their own modules (the package's front door would make
    # core -> maps -> core a circle)
    from neurofield.core._exact import exact_distance
    from neurofield.core._pathfinder import PathFinder
    from neurofield.core._plan import plan

    map_path = _map_for(scen_path)
    free = read_movingai_map(map_path)
    scenarios = read_movingai_scen(scen_path)
    chosen = [(i, scenarios[i]) for i in sample_evenly(len(scenarios), limit)]
    height, width = free.shape
    times = np.zeros(len(chosen))
    lengths = np.full(len(chosen), np.inf)
    mismatches = []
    for i, s in chosen:
        if (s.height, s.width) != (height, width):
            raise ValueError(
                f"{scen_path.name}: line {i + 2}: scenario is for a {s.width} x "
                f"{s.height} map, {map_path.name} is {width} x {height}"
            )
        for label, cell in (("start", s.start), ("goal", s.goal)):
            if not free[cell]:
                raise ValueError(
                    f"{scen_path.name}: line {i + 2}: {label} {cell} is blocked in {map_path.name}"
                )
    if engine == "exact":
        # One distance field per distinct goal; its time is shared by that goal's queries.
        by_goal: dict[tuple[int, int], list[int]] = {}
        for k, (_, s) in enumerate(chosen):
            by_goal.setdefault(s.goal, []).append(k)
        for goal, ks in by_goal.items():
            t0 = time.perf_counter()
            dist = exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
            elapsed = time.perf_counter() - t0
            for k in ks:
                lengths[k] = dist[chosen[k][1].start]
                times[k] = elapsed / len(ks)
            if progress is not None:
                progress.update(len(ks))
    else:
        finder = None
        if engine == "astar":
            t0 = time.perf_counter()
            finder = PathFinder(free, metric=metric, corner_cutting=corner_cutting)
            times += (time.perf_counter() - t0) / max(len(chosen), 1)
        for k, (_, s) in enumerate(chosen):
            t0 = time.perf_counter()
            if finder is not None:
                result = finder.plan(s.start, s.goal)
            else:
                result = plan(
                    free,
                    s.start,
                    s.goal,
                    metric=metric,
                    engine=engine,
                    corner_cutting=corner_cutting,
                )
            times[k] += time.perf_counter() - t0
            lengths[k] = result.cost if result.reached else np.inf
            if progress is not None:
                progress.update(1)
    for k, (i, s) in enumerate(chosen):
        if not length_matches(lengths[k], s):
            mismatches.append(
                {
                    "line": i + 2,
                    "start": list(s.start),
                    "goal": list(s.goal),
                    "ours": float(lengths[k]),
                    "printed": s.length_text,
                }
            )
    return {
        "map": map_path.name,
        "scenarios": len(chosen),
        "of": len(scenarios),
        "matches": len(chosen) - len(mismatches),
        "mean_ms": float(times.mean() * 1e3) if len(chosen) else 0.0,
        "p99_ms": float(np.percentile(times, 99) * 1e3) if len(chosen) else 0.0,
        "mismatches": mismatches,
    }
