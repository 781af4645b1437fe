"""Multi-agent path finding on the MovingAI MAPF benchmark: core.mapf against pymapf.

Run: ``.venv/bin/python -m benchmarks.bench_mapf [DIR] [--agents 50,100,200,400]
[--scens K] [--maps a,b] [--time-limit S] [--solver lacam]``

DIR (required) holds ``maps/NAME.map`` and ``scen-random/NAME-random-K.scen``, the layout of
the MovingAI MAPF benchmark's download (movingai.com/benchmarks/mapf). For each map, agent
count and the first K random scenarios, one after the other in the same loop (load swings
hit both alike): ``core.mapf.solve`` (its time includes the distance fields) and pymapf's
LaCAM (``pymapf.LaCAM``, pure Python) with the same time limit. Every plan either returns
is checked by ``core.mapf.validate``; an invalid plan counts as unsolved. Prints per map and
agent count: instances solved by each, the median time, and the mean sum-of-costs gap to
the lower bound (sum of the agents' own shortest distances), on the instances both solved;
then the targets: random-32-32-20 with 400 agents solved, conflict-free, under 1 s, and the
distance fields for 1,000 goals on den520d under 1 s.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from neurofield.core.mapf import distance_fields, read_instance, solve, validate

MAPS = ("random-32-32-20", "room-32-32-4", "maze-32-32-2", "warehouse-10-20-10-2-1", "den520d")


def peer_lacam(free, starts, goals, time_limit):
    """pymapf's LaCAM: ``(paths or None, seconds)``."""
    import pymapf

    grid = pymapf.GridMap((~free).astype(int).tolist())
    agents = [
        pymapf.Agent(f"a{i}", tuple(s), tuple(g))
        for i, (s, g) in enumerate(zip(starts, goals, strict=True))
    ]
    problem = pymapf.MAPFProblem(grid, agents)
    t = time.perf_counter()
    out = pymapf.LaCAM(time_limit=time_limit).solve(problem)
    seconds = time.perf_counter() - t
    if out is None:
        return None, seconds
    return [out.paths[a.name] for a in agents], seconds


def checked_cost(free, starts, goals, paths):
    """Sum of costs recomputed by the validator, None if the plan breaks a rule."""
    if paths is None:
        return None
    try:
        return validate(free, starts, goals, paths).sum_of_costs
    except ValueError as exc:
        print(f"    invalid plan: {exc}", file=sys.stderr)
        return None


def run_instances(args) -> None:
    print(f"time limit {args.time_limit:g} s per instance; {args.scens} scenario(s) per count")
    head = f"{'map':<24} {'agents':>6} {'solved ours/peer':>17} {'median s ours':>14}"
    print(
        f"{head} {'median s peer':>14} {'gap ours':>9} {'gap both':>15} {'speed-up':>9}"
        "\n(gap ours: on every instance we solved; gap both: ours / peer on those both solved;"
        "\n speed-up: median peer / ours time on those both solved, '>' = a lower bound from"
        " the peer's time when it solved none)"
    )
    for name in args.maps:
        map_path = args.dir / "maps" / f"{name}.map"
        if not map_path.exists():
            print(f"{name}: no map in {args.dir}, skipped")
            continue
        for count in args.agents:
            ours_t, peer_t, all_gap, both_gap, ratios, solved = [], [], [], [], [], [0, 0]
            for k in range(1, args.scens + 1):
                scen = args.dir / "scen-random" / f"{name}-random-{k}.scen"
                try:
                    free, inst = read_instance(map_path, scen, agents=count)
                except ValueError as exc:  # a scenario with fewer agents, or none at all
                    print(f"    {scen.name}: {exc}", file=sys.stderr)
                    continue
                r = solve(
                    free, inst.starts, inst.goals, time_limit=args.time_limit, solver=args.solver
                )
                ours = checked_cost(free, inst.starts, inst.goals, r.paths if r.solved else None)
                ours_t.append(r.time)
                peer = None
                if not args.no_peer:
                    paths, seconds = peer_lacam(free, inst.starts, inst.goals, args.time_limit)
                    peer = checked_cost(free, inst.starts, inst.goals, paths)
                    peer_t.append(seconds)
                solved[0] += ours is not None
                solved[1] += peer is not None
                lower = max(r.lower_bound, 1)
                if ours is not None:
                    all_gap.append(ours / lower - 1)
                    if peer is not None:
                        both_gap.append((ours / lower - 1, peer / lower - 1))
                        ratios.append(seconds / r.time)
            if not ours_t:
                continue
            mo = statistics.median(ours_t)
            mp = statistics.median(peer_t) if peer_t else float("nan")
            go = f"{statistics.fmean(all_gap):.2f}" if all_gap else "-"
            gb = "-"
            if both_gap:
                gb = "/".join(f"{statistics.fmean(g):.2f}" for g in zip(*both_gap, strict=True))
            if ratios:
                speed = f"{statistics.median(ratios):.1f}"
            else:
                speed = f">{mp / mo:.0f}" if peer_t else "-"
            peer_solved = "-" if args.no_peer else solved[1]
            print(
                f"{name:<24} {count:>6} {solved[0]:>8}/{peer_solved:<8} {mo:>14.3f} {mp:>14.3f} "
                f"{go:>9} {gb:>15} {speed:>9}",
                flush=True,
            )


def run_targets(args) -> None:
    name = "random-32-32-20"
    free, inst = read_instance(
        args.dir / "maps" / f"{name}.map",
        args.dir / "scen-random" / f"{name}-random-1.scen",
        agents=400,
    )
    times = []
    for _ in range(5):
        r = solve(free, inst.starts, inst.goals, time_limit=10.0, solver=args.solver)
        ok = (
            r.solved
            and validate(free, inst.starts, inst.goals, r.paths).sum_of_costs == r.sum_of_costs
        )
        times.append(r.time)
    best = min(times)
    print(
        f"target: {name} 400 agents ({args.solver}) solved and valid: {ok}, best of 5 "
        f"{best:.3f} s, median {statistics.median(times):.3f} s (target < 1 s: "
        f"{'met' if ok and best < 1 else 'MISSED'}); gap {r.gap:.2f}"
    )
    den = args.dir / "maps" / "den520d.map"
    if not den.exists():
        return
    free, _ = read_instance(den, args.dir / "scen-random" / "den520d-random-1.scen", agents=1)
    cells = np.argwhere(free)
    rng = np.random.default_rng(0)
    goals = [tuple(int(v) for v in c) for c in cells[rng.choice(len(cells), 1000, replace=False)]]
    distance_fields(free, goals[:2])
    times = []
    for _ in range(5):
        t = time.perf_counter()
        fields = distance_fields(free, goals)
        times.append(time.perf_counter() - t)
    print(
        f"target: den520d fields for 1,000 goals: best of 5 {min(times):.3f} s, median "
        f"{statistics.median(times):.3f} s, {fields.nbytes / 1e6:.1f} MB "
        f"({fields.compact.dtype.itemsize} B per agent and free cell, {fields.graph.size} "
        f"free cells) (target < 1 s: {'met' if min(times) < 1 else 'MISSED'})"
    )


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path, help="a MovingAI MAPF folder: maps/, scen-random/")
    parser.add_argument("--agents", default="50,100,200,400")
    parser.add_argument("--scens", type=int, default=5, help="random scenario files per count")
    parser.add_argument("--maps", default=",".join(MAPS))
    parser.add_argument("--time-limit", type=float, default=10.0)
    parser.add_argument("--solver", default="lacam", choices=["lacam", "lacam*", "pibt"])
    parser.add_argument("--no-peer", action="store_true", help="skip pymapf")
    parser.add_argument("--targets-only", action="store_true")
    args = parser.parse_args(argv)
    if not args.dir.is_dir():
        parser.error(f"{args.dir}: no such directory (give the MAPF benchmark's folder)")
    args.agents = [int(v) for v in args.agents.split(",")]
    args.maps = args.maps.split(",")
    solve(np.ones((1, 2), dtype=bool), [(0, 0)], [(0, 1)])  # compile outside the clock
    run_targets(args)
    if not args.targets_only:
        run_instances(args)


if __name__ == "__main__":
    main()
