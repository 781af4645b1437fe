"""Car-like planning in nav2 Smac's terms: a 384 x 384 map with 72 headings, and nav2's
planner-benchmark style random maps, in one run.

Run: ``.venv/bin/python -m benchmarks.bench_car_smac [--seeds 50] [--quick]`` (no peer to
install: the Smac figures are published C++ numbers, compared on paper).

1. **Smac's size.** nav2's Smac Hybrid-A* documentation quotes 2-20 ms for a plan on
   147,456 cells (384 x 384) with 72 headings, in C++.  Ours on the same size: a warehouse-like
   map at 0.05 m per cell (19.2 m square; racks as blocked rectangles with 1 m aisles), a 0.5 x
   0.3 m car turning at 1 m, forward only (Smac's default Dubins model) and forward and
   reverse (Reeds-Shepp), start and goal in opposite corners; and the same racks with 2 m
   aisles.  Printed: the lattice build (the C-space: a footprint test per state), then for
   the exact A* and the ``"hybrid"`` engine (weighted A*, with and without analytic
   expansions, Smac's two shortcuts) the cold plan (its 2-D heuristic computed, as Smac
   computes its obstacle heuristic per goal; the kernels compiled beforehand) and the warm
   plan (the 2-D heuristic cached: what a second plan to the same goal costs, min of 3),
   the states expanded, the curves tried and the length over the exact one.
2. **nav2's planner benchmark style.** Random 100 x 100 maps at 0.1 m per cell with 10 / 15
   / 20 % of the cells blocked (blocks of 3 x 3 cells, so the corridors are a car's size),
   ``--seeds`` maps each, a 0.3 x 0.2 m car turning at 0.5 m (forward only), start and goal
   random free poses at least 5 m apart.  For each map the exact search (Dijkstra) says
   whether a lattice path exists; A* must find one exactly then (success rate against that
   proof: 100 % is the target), with the same cost.  Printed: solvable maps, A* success,
   cost equality, mean length, mean and worst A* time.

Timings are CPU time of this process (``time.process_time``), which a shared machine's load
disturbs less than the wall clock (see ``cpus`` and ``load`` in the header).  Nothing here
asserts a time.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from neurofield.core.vehicle import Vehicle


def warehouse(h: int = 384, w: int = 384, res: float = 0.05, aisle_m: float = 1.0) -> np.ndarray:
    """Racks (1.5 x 0.4 m blocked rectangles) in rows with ``aisle_m`` aisles, walls around."""
    free = np.ones((h, w), bool)
    free[:2, :] = free[-2:, :] = False
    free[:, :2] = free[:, -2:] = False
    rack_h, rack_w = int(0.4 / res), int(1.5 / res)
    aisle = int(aisle_m / res)
    for r0 in range(int(1.5 / res), h - int(1.5 / res), rack_h + aisle):
        for c0 in range(int(1.5 / res), w - int(1.5 / res) - rack_w, rack_w + aisle // 2):
            free[r0 : r0 + rack_h, c0 : c0 + rack_w] = False
    return free


def random_blocks(rng, h: int, w: int, density: float, block: int = 3) -> np.ndarray:
    """Blocked ``block`` x ``block`` squares at random until ``density`` of the cells are."""
    free = np.ones((h, w), bool)
    while (~free).mean() < density:
        r, c = rng.integers(0, h - block + 1), rng.integers(0, w - block + 1)
        free[r : r + block, c : c + block] = False
    return free


def random_free_pose(rng, space):
    states = np.argwhere(space.free)
    return space.pose(states[rng.integers(len(states))])


def timed(fn):
    """``fn()`` and the CPU time it took (``time.process_time``: on a shared machine the
    wall clock also counts other processes' turns; the searches are single-threaded)."""
    t = time.process_time()
    out = fn()
    return out, time.process_time() - t


#: The options compared with the exact A*: ``(heuristic_weight, analytic_expansion)``.
HYBRID = ((1.0, True), (1.5, False), (1.5, True), (2.0, False), (2.0, True), (3.0, True))


def warm_kernels() -> None:
    """Compile (or load from numba's cache) every kernel on a small map, so that "cold"
    below means the 2-D heuristic not yet cached, not the JIT."""
    for reverse in (False, True):
        small = Vehicle(0.5, 0.3, 1.0, reverse=reverse, headings=72)
        space = small.cspace(np.ones((40, 60), bool), resolution=0.05)
        for engine in ("astar", "hybrid"):
            space.plan((0.5, 0.5, 0.0), (2.5, 1.5, math.pi / 2), engine)


def cold_warm(space, start, goal, engine, warm_runs, **kw):
    """``(result, cold, warm)``: the plan with the 2-D heuristic computed (the cache
    emptied first, as a new goal finds it) and the best of ``warm_runs`` with it cached."""
    space._flat_cache.clear()
    r, cold = timed(lambda: space.plan(start, goal, engine, **kw))
    warm = min(timed(lambda: space.plan(start, goal, engine, **kw))[1] for _ in range(warm_runs))
    return r, cold, warm


def smac_size(quick: bool, aisles=(1.0, 2.0)) -> None:
    res = 0.05
    start, goal = (1.0, 1.0, 0.0), (18.2, 18.2, math.pi / 2)
    warm_kernels()
    for aisle in aisles:
        free = warehouse(aisle_m=aisle)
        print(
            f"## 384 x 384 warehouse, {aisle:g} m aisles ({free.size:,} cells, "
            f"{(~free).mean():.0%} blocked), 72 headings, 0.5 x 0.3 m car turning at 1 m; "
            "Smac's published Hybrid-A* figure is 2-20 ms (C++)"
        )
        print(
            f"{'model':<12} {'engine':<22} {'cold ms':>9} {'warm ms':>9} {'expanded':>10} "
            f"{'curves':>7} {'length m':>9} {'/ exact':>8} {'warm / 20 ms':>13}"
        )
        for reverse in (False, True):
            car = Vehicle(0.5, 0.3, 1.0, reverse=reverse, headings=72)
            space, build = timed(lambda car=car, free=free: car.cspace(free, resolution=res))
            model = "reeds-shepp" if reverse else "dubins"
            print(f"{model:<12} lattice build {build:.3f} s")
            ex, cold, warm = cold_warm(space, start, goal, "astar", 1 if quick else 3)
            if not ex.reached:
                print(f"{model:<12} no lattice path ({ex.reason})")
                continue
            rows = [("astar (exact)", ex, cold, warm)]
            for weight, analytic in HYBRID:
                kw = dict(heuristic_weight=weight, analytic_expansion=analytic)
                r, cold, warm = cold_warm(space, start, goal, "hybrid", 1 if quick else 3, **kw)
                name = f"hybrid w={weight:g}" + (" +curve" if analytic else "")
                rows.append((name, r, cold, warm))
            for name, r, cold, warm in rows:
                print(
                    f"{model:<12} {name:<22} {1e3 * cold:>9.1f} {1e3 * warm:>9.1f} "
                    f"{r.expansions:>10,} {r.analytic_tries:>7} {r.length:>9.2f} "
                    f"{r.length / ex.length:>8.3f} {warm / 0.020:>13.2f}"
                )
            if quick:
                break
        if quick:
            break


def planner_benchmark(seeds: int, quick: bool) -> None:
    print(f"## random 100 x 100 maps at 0.1 m, {seeds} seeds per density, 0.3 x 0.2 m car, r 0.5 m")
    print(
        f"{'density':>8} {'solvable':>9} {'A* found':>9} {'same cost':>10} {'length m':>9} "
        f"{'A* ms mean':>11} {'A* ms max':>10} {'exact ms mean':>14}"
    )
    car = Vehicle(0.3, 0.2, 0.5, headings=72)
    for density in (0.10, 0.15, 0.20):
        rng = np.random.default_rng(int(density * 100))
        solvable = found = same = 0
        lengths, t_astar, t_exact = [], [], []
        for _ in range(seeds):
            space = car.cspace(random_blocks(rng, 100, 100, density), resolution=0.1)
            for _attempt in range(100):
                start, goal = random_free_pose(rng, space), random_free_pose(rng, space)
                if math.hypot(goal[0] - start[0], goal[1] - start[1]) >= 5.0:
                    break
            ex, dt_e = timed(lambda s=space, a=start, b=goal: s.plan(a, b, "exact"))
            ast, dt_a = timed(lambda s=space, a=start, b=goal: s.plan(a, b, "astar"))
            t_exact.append(dt_e)
            t_astar.append(dt_a)
            if ex.reached:
                solvable += 1
                found += ast.reached
                same += ast.reached and ast.cost == ex.cost
                lengths.append(ast.length)
            else:
                same += not ast.reached  # no path: A* must say so too
        print(
            f"{density:>8.0%} {solvable:>4}/{seeds:<4} {found:>4}/{solvable:<4} "
            f"{same:>5}/{seeds:<4} {np.mean(lengths) if lengths else math.nan:>9.2f} "
            f"{1e3 * np.mean(t_astar):>11.1f} {1e3 * np.max(t_astar):>10.1f} "
            f"{1e3 * np.mean(t_exact):>14.1f}"
        )
        if quick:
            break


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--quick", action="store_true", help="3 seeds, one density, one model")
    args = ap.parse_args(argv)
    if args.quick:
        args.seeds = 3
    load = os.getloadavg()[0]
    print(f"# bench_car_smac: seeds={args.seeds} cpus={os.cpu_count()} load={load:.1f}")
    smac_size(args.quick)
    planner_benchmark(args.seeds, args.quick)


if __name__ == "__main__":
    main()
