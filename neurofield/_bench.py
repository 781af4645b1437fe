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
    from neurofield.core import METRIC_PRESETS  # constants only: no numba is loaded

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
        choices=METRIC_PRESETS,
        help="move costs (default: octile, MovingAI's metric)",
    )
    p.add_argument(
        "--engine",
        default="exact",
        choices=("exact", "astar", "relaxation"),
        help="exact: one Dijkstra field per distinct goal; astar: A* (jump point search for "
        "MovingAI's rule) via one core.PathFinder per map, one search per scenario; "
        "relaxation: the paper's section-4 network via core.plan, one run per scenario "
        "(default: exact)",
    )
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        default=None,
        help="spread the maps over an existing Dask cluster (its workers need neurofield "
        "installed); default: run here",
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


def run_movingai(args: argparse.Namespace) -> int:
    directory = Path(args.dir)
    if not directory.is_dir():
        raise ValueError(f"DIR {args.dir!r} is not a directory")
    if args.limit is not None and args.limit < 1:
        raise ValueError(f"--limit must be >= 1, got {args.limit}")
    scen_paths = sorted(directory.glob("*.map.scen"), key=lambda p: p.name.lower())
    if not scen_paths:
        raise ValueError(f"DIR {args.dir!r} has no *.map.scen files")

    from neurofield.core.maps import bench_movingai_scen, read_movingai_scen, sample_evenly

    counts = [len(sample_evenly(len(read_movingai_scen(p)), args.limit)) for p in scen_paths]
    show = args.progress
    if show is None:
        show = sum(counts) >= PROGRESS_MIN_SCENARIOS and sys.stderr.isatty()
    wall0 = time.perf_counter()
    if args.scheduler is not None:
        results = _run_on_cluster(args, scen_paths, show)
    else:
        _warm_up(_options(args))
        results = _run_here(args, scen_paths, sum(counts) if show else None, bench_movingai_scen)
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
                    "scheduler": args.scheduler,
                    "wall_s": wall,
                    "maps": results,
                }
            )
        )
    else:
        _print_table(results, args, wall)
    return 0 if all(r["matches"] == r["scenarios"] for r in results) else 1


def _options(args) -> dict:
    return {"metric": args.metric, "engine": args.engine, "corner_cutting": args.corner_cutting}


def _run_here(args, scen_paths, total, bench) -> list[dict]:
    progress = None
    if total is not None:
        from tqdm import tqdm

        progress = tqdm(total=total, unit="query", file=sys.stderr, dynamic_ncols=True)
    results = []
    try:
        for scen_path in scen_paths:
            if progress is not None:
                progress.set_description(scen_path.name.removesuffix(".map.scen"))
            results.append(bench(scen_path, **_options(args), limit=args.limit, progress=progress))
    finally:
        if progress is not None:
            progress.close()
    return results


def map_task(params: dict) -> dict:
    """One map's benchmark on a Dask worker (compiles the kernels there first)."""
    from neurofield.core.maps import bench_movingai_scen

    options = {k: params[k] for k in ("metric", "engine", "corner_cutting")}
    _warm_up(options)
    return bench_movingai_scen(Path(params["scen"]), **options, limit=params["limit"])


def _run_on_cluster(args, scen_paths, show: bool) -> list[dict]:
    """Every map as one task on the cluster at ``--scheduler`` (results in map order)."""
    from neurofield.experiments import RemoteDask, Task, run_tasks

    tasks = [
        Task(map_task, {**_options(args), "scen": str(p.resolve()), "limit": args.limit})
        for p in scen_paths
    ]

    def progress(done: int, total: int) -> None:
        if show:
            print(f"\r{done}/{total} maps", end="" if done < total else "\n", file=sys.stderr)

    with RemoteDask(args.scheduler) as client:
        return run_tasks(tasks, client=client, progress=progress)


def _warm_up(options: dict) -> None:
    """Compile the engines' kernels once so the first map's times are not JIT time."""
    import numpy as np

    from neurofield.core import PathFinder, exact_distance, plan

    free = np.ones((3, 3), dtype=bool)
    metric, cut = options["metric"], options["corner_cutting"]
    exact_distance(free, (0, 0), metric=metric, corner_cutting=cut)
    if options["engine"] == "astar":
        PathFinder(free, metric=metric, corner_cutting=cut, landmarks=1).plan((2, 2), (0, 0))
    elif options["engine"] != "exact":
        plan(free, (2, 2), (0, 0), metric=metric, engine=options["engine"], corner_cutting=cut)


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
