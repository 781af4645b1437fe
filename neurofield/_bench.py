"""`neurofield bench movingai DIR`: our path lengths against the MovingAI benchmark's.

Every ``*.map.scen`` in DIR is run against the ``.map`` beside it. A scenario matches when
our optimal length equals the printed ``optimal_length`` within its printed precision
(`core.maps.length_matches`). Exit status 0 when every scenario matches, 1 on any
mismatch, 2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

PROGRESS_MIN_SCENARIOS = 500


def configure(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="suite", required=True, metavar="SUITE")
    p = sub.add_parser(
        "movingai",
        help="lengths vs the MovingAI grid benchmark's .map.scen files",
        description="Run every scenario of every .map.scen in DIR (MovingAI grid benchmark) "
        "and compare our optimal lengths with the published ones, within their printed "
        "precision. Prints per map: scenarios, matches, mean and p99 time per query.",
    )
    p.add_argument("dir", metavar="DIR", help="directory with NAME.map and NAME.map.scen files")
    p.add_argument(
        "--metric",
        default="octile",
        choices=("octile", "chebyshev", "manhattan", "diagonal"),
        help="move costs (default: octile, MovingAI's metric)",
    )
    p.add_argument(
        "--engine",
        default="exact",
        choices=("exact", "relaxation"),
        help="exact: one Dijkstra field per distinct goal; relaxation: the paper's "
        "section-4 network via core.plan, one run per scenario (default: exact)",
    )
    p.add_argument(
        "--corner-cutting",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="allow diagonal moves past blocked corners (default: no, as MovingAI)",
    )
    p.add_argument(
        "--limit",
        type=int,
        default=None,
        metavar="N",
        help="at most N scenarios per map, evenly spaced through the file so every "
        "bucket is sampled",
    )
    p.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar on stderr (default: on long runs in a terminal)",
    )
    p.add_argument("--json", action="store_true", help="print the per-map results as JSON")
    p.set_defaults(_bench=run_movingai)


def run(args: argparse.Namespace) -> int:
    return args._bench(args)


def sample(n: int, limit: int | None) -> list[int]:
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


def bench_map(
    scen_path: Path,
    *,
    metric: str,
    engine: str,
    corner_cutting: bool,
    limit: int | None,
    progress=None,
) -> dict:
    """Run one scenario file; returns counts, per-query times and the mismatches."""
    import numpy as np

    from core import exact_distance, plan
    from core.maps import length_matches, read_movingai_map, read_movingai_scen

    map_path = _map_for(scen_path)
    free = read_movingai_map(map_path)
    scenarios = read_movingai_scen(scen_path)
    chosen = [(i, scenarios[i]) for i in sample(len(scenarios), limit)]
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
        for k, (_, s) in enumerate(chosen):
            t0 = time.perf_counter()
            result = plan(
                free, s.start, s.goal, metric=metric, engine=engine, corner_cutting=corner_cutting
            )
            times[k] = time.perf_counter() - t0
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


def run_movingai(args: argparse.Namespace) -> int:
    directory = Path(args.dir)
    if not directory.is_dir():
        raise ValueError(f"DIR {args.dir!r} is not a directory")
    if args.limit is not None and args.limit < 1:
        raise ValueError(f"--limit must be >= 1, got {args.limit}")
    scen_paths = sorted(directory.glob("*.map.scen"), key=lambda p: p.name.lower())
    if not scen_paths:
        raise ValueError(f"DIR {args.dir!r} has no *.map.scen files")

    from core.maps import read_movingai_scen

    _warm_up(args)
    counts = [len(sample(len(read_movingai_scen(p)), args.limit)) for p in scen_paths]
    show = args.progress
    if show is None:
        show = sum(counts) >= PROGRESS_MIN_SCENARIOS and sys.stderr.isatty()
    progress = None
    if show:
        from tqdm import tqdm

        progress = tqdm(total=sum(counts), unit="query", file=sys.stderr, dynamic_ncols=True)
    results = []
    wall0 = time.perf_counter()
    try:
        for scen_path in scen_paths:
            if progress is not None:
                progress.set_description(scen_path.name.removesuffix(".map.scen"))
            results.append(
                bench_map(
                    scen_path,
                    metric=args.metric,
                    engine=args.engine,
                    corner_cutting=args.corner_cutting,
                    limit=args.limit,
                    progress=progress,
                )
            )
    finally:
        if progress is not None:
            progress.close()
    wall = time.perf_counter() - wall0
    for r in results:
        for m in r["mismatches"][:5]:
            print(
                f"mismatch: {r['map']} line {m['line']}: start {tuple(m['start'])} goal "
                f"{tuple(m['goal'])}: ours {m['ours']:.8g}, printed {m['printed']}",
                file=sys.stderr,
            )
        if len(r["mismatches"]) > 5:
            print(f"mismatch: {r['map']}: ... {len(r['mismatches']) - 5} more", file=sys.stderr)
    if args.json:
        print(
            json.dumps(
                {
                    "metric": args.metric,
                    "engine": args.engine,
                    "corner_cutting": args.corner_cutting,
                    "wall_s": wall,
                    "maps": results,
                }
            )
        )
    else:
        _print_table(results, args, wall)
    return 0 if all(r["matches"] == r["scenarios"] for r in results) else 1


def _warm_up(args) -> None:
    """Compile the engines' kernels once so the first map's times are not JIT time."""
    import numpy as np

    from core import exact_distance, plan

    free = np.ones((3, 3), dtype=bool)
    exact_distance(free, (0, 0), metric=args.metric, corner_cutting=args.corner_cutting)
    if args.engine != "exact":
        plan(
            free,
            (2, 2),
            (0, 0),
            metric=args.metric,
            engine=args.engine,
            corner_cutting=args.corner_cutting,
        )


def _print_table(results: list[dict], args, wall: float) -> None:
    print(
        f"MovingAI benchmark: metric={args.metric} engine={args.engine} "
        f"corner_cutting={args.corner_cutting}"
    )
    header = f"{'map':<24} {'scenarios':>9} {'matches':>8} {'mean [ms]':>10} {'p99 [ms]':>10}"
    print(header)
    print("-" * len(header))
    for r in results:
        sampled = "" if r["scenarios"] == r["of"] else f"  (sampled of {r['of']})"
        print(
            f"{r['map']:<24} {r['scenarios']:>9} {r['matches']:>8} {r['mean_ms']:>10.3f} "
            f"{r['p99_ms']:>10.3f}{sampled}"
        )
    total = sum(r["scenarios"] for r in results)
    matches = sum(r["matches"] for r in results)
    print("-" * len(header))
    print(f"{'total':<24} {total:>9} {matches:>8}   wall {wall:.1f} s")
    print("all scenarios match" if total == matches else f"{total - matches} MISMATCHES")
