"""Benchmark: repairing the exact distances after an edit (``core.IncrementalDistance``,
the two-phase support/lower repair) against planning them again from scratch
(``core.exact_distance``), in one run.

Run: ``.venv/bin/python -m benchmarks.bench_repair [--side 1024] [--repeat 3] [--quick]
[--kinds box,block,blobs,scatter,sensor] [--fractions 0.01,0.1,0.5] [--seeds 1]``
(``--seeds N``: the maps and edits of seeds ``0 .. N-1``, one row each; a seed ``s`` is the
map's and ``s + 1`` the edit's)

Maps, ``side``²: ``random`` (20 % seeded random obstacles, ``core.random_map``) and
``building`` (a floor plan of rooms, doors and pillars: a storey of
``core.random_building``); the goal is the free cell nearest the centre.  An edit changes
a fraction (1 %, 10 %, 50 %) of the map's cells, in three kinds:

* ``block``: one rectangle of that area, half the map wide, blocked in the half without
  the goal (a region closed);
* ``blobs``: 8 x 8 squares at seeded random places, each blocked or freed (people, boxes,
  doors: many local changes);
* ``scatter``: single cells anywhere, each flipped (noise in a costmap: the worst case for
  a repair, every flip touches a different neighbourhood);
* ``sensor``: boxes of 2-8 cells a side blocked, all inside one square window at a
  seeded random place, four times the edit's area (a fifth of the map wide for 1 %, the
  whole map for 50 %): what a robot's sensor update adds — people, boxes — within its
  range (walls do not open, so nothing is freed).

``box`` rows are one 4 x 4 box blocked a quarter of the way from the goal to the edge (a
person stepping in the way: what one sensor update of a robot usually changes).

How much a repair saves depends on how many *distances* the edit changes, not on how many
cells: the table gives both (``changed``: cells whose distance changed; ``popped``: the
cells the repair visited, ``IncrementalDistance.popped``).  Every changed distance costs
the repair about two neighbourhood scans (some 6 BFS visits), so 10x over a BFS needs
``changed`` under a fiftieth of the map.  A repair whose first phase checks more than 1/6
(BFS metrics) or 2/3 (Dijkstra) of the free cells, or projects it will check 1.5 times
that, or an edit changing half as many cells, searches from scratch instead
(``IncrementalDistance.repair_limit``): ``searched`` rows cost a search plus the abandoned
start (``wasted``: the support checks done before giving up).

Timed in CPU seconds of this process (``time.process_time``: on a shared machine wall
time mostly measures the neighbours; both sides run on one thread), best of ``--repeat``
after one warm-up (numba compilation excluded): the repair ``update(free=edited)`` from
the field of the original map (the edit is undone, untimed, between repeats; the update
includes finding the changed cells in the whole grid), and ``exact_distance(edited,
goal)`` from scratch.  Every repair is checked equal to the search from scratch.  Target
(issue 14): >= 10x for the 1 % edit.  The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np
from neurofield.core import IncrementalDistance, exact_distance, random_building, random_map

FRACTIONS = (0.01, 0.10, 0.50)
METRICS = ("chebyshev", "octile")
MAPS = ("random", "building")
KINDS = ("block", "blobs", "scatter", "sensor")
BLOB = 8


def edited_map(free, goal, fraction, kind, seed):
    """``free`` with about ``fraction`` of its cells flipped (see the module docstring)."""
    rng = np.random.default_rng(seed)
    out = free.copy()
    want = int(fraction * free.size)
    if kind == "box":
        r, c = goal[0] + free.shape[0] // 4, goal[1]
        out[r : r + 4, c : c + 4] = False
    elif kind == "block":
        # one rectangle, half the map wide, in the half of the map without the goal
        h, w = free.shape
        bw = w // 2 - 1
        bh = min(h, max(1, round(want / bw)))
        r = int(rng.integers(0, h - bh + 1))
        c = 0 if rng.random() < 0.5 else w - bw
        out[r : r + bh, c : c + bw] = False
    elif kind == "scatter":
        idx = rng.choice(free.size, size=want, replace=False)
        flat = out.reshape(-1)
        flat[idx] = ~flat[idx]
    elif kind == "sensor":
        h, w = free.shape
        side = min(h, w, math.ceil(math.sqrt(4 * want)))
        r0, c0 = int(rng.integers(0, h - side + 1)), int(rng.integers(0, w - side + 1))
        flipped = np.zeros(free.shape, dtype=bool)
        while np.count_nonzero(flipped) < want:
            bh, bw = (int(v) for v in rng.integers(2, 9, size=2))
            r = r0 + int(rng.integers(0, side - bh + 1))
            c = c0 + int(rng.integers(0, side - bw + 1))
            out[r : r + bh, c : c + bw] = False
            flipped[r : r + bh, c : c + bw] = True
    else:
        flipped = np.zeros(free.shape, dtype=bool)
        h, w = free.shape
        while np.count_nonzero(flipped) < want:
            r, c = int(rng.integers(0, h - BLOB)), int(rng.integers(0, w - BLOB))
            out[r : r + BLOB, c : c + BLOB] = rng.random() < 0.5  # freed or blocked
            flipped[r : r + BLOB, c : c + BLOB] = True
    out[goal] = True
    return out


def best(fn, repeat, before=None):
    """Best wall time of ``repeat`` calls of ``fn`` (``before()`` untimed before each)."""
    times = []
    out = None
    for _ in range(repeat):
        if before is not None:
            before()
        t = time.process_time()
        out = fn()
        times.append(time.process_time() - t)
    return min(times), out


def make_map(name, side, seed=0):
    """``(free, goal)``: the map and its free cell nearest the centre."""
    if name == "random":
        free = random_map((side, side), 0.2, seed=seed)
    else:
        free = np.ascontiguousarray(random_building((4, side, side), seed=seed, storey=4)[1])
    cells = np.argwhere(free)
    centre = np.array(free.shape) // 2
    goal = tuple(int(v) for v in cells[np.abs(cells - centre).sum(axis=1).argmin()])
    return free, goal


def case(name, side, metric, fraction, kind, repeat, seed=0):
    free, goal = make_map(name, side, seed)
    edited = edited_map(free, goal, fraction, kind, seed + 1)
    field = IncrementalDistance(free, goal, metric=metric)
    field.update(free=edited)  # warm-up (compiles)
    field.update(free=free)
    exact_distance(edited, goal, metric=metric)
    t_repair, popped = best(
        lambda: field.update(free=edited), repeat, before=lambda: field.update(free=free)
    )
    searched, wasted = field.searched, field.wasted
    want = exact_distance(edited, goal, metric=metric)
    old = exact_distance(free, goal, metric=metric)
    assert np.array_equal(field.distance, want), "repair differs from the search from scratch"
    t_full, _ = best(lambda: exact_distance(edited, goal, metric=metric), repeat)
    changed = int(np.count_nonzero((old != want) & ~(np.isinf(old) & np.isinf(want))))
    return {
        "map": name,
        "metric": metric,
        "changed": changed,
        "searched": searched,
        "wasted": wasted,
        "kind": kind,
        "fraction": fraction,
        "flipped": int(np.count_nonzero(edited != free)),
        "popped": popped,
        "repair_ms": 1e3 * t_repair,
        "full_ms": 1e3 * t_full,
        "speedup": t_full / t_repair if t_repair > 0 else math.inf,
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=1024)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="256², one repeat")
    parser.add_argument("--kinds", default=",".join(("box", *KINDS)), help="comma-separated")
    parser.add_argument(
        "--fractions", default=",".join(map(str, FRACTIONS)), help="comma-separated, e.g. 0.001"
    )
    parser.add_argument("--seeds", type=int, default=1, help="maps and edits of seeds 0..N-1")
    args = parser.parse_args(argv)
    side, repeat = (256, 1) if args.quick else (args.side, args.repeat)
    kinds = [k for k in args.kinds.split(",") if k]
    unknown = sorted(set(kinds) - {"box", *KINDS})
    if unknown:
        parser.error(f"--kinds: unknown {unknown}; choose from box, {', '.join(KINDS)}")
    fractions = [float(f) for f in args.fractions.split(",") if f]
    load = " ".join(f"{v:.1f}" for v in os.getloadavg())
    print(f"repair vs exact_distance from scratch, {side}², best of {repeat}; load {load}")
    head = "map       metric     kind     edit  flipped  changed   popped   wasted"
    head += "  repair ms  full ms  speedup" + ("  seed" if args.seeds > 1 else "")
    print(head)
    for name in MAPS:
        for metric in METRICS:
            for kind in kinds:
                for fraction in (0.0,) if kind == "box" else fractions:
                    for seed in range(args.seeds):
                        r = case(name, side, metric, fraction, kind, repeat, seed)
                        popped = "searched" if r["searched"] else str(r["popped"])
                        edit = "box" if kind == "box" else f"{100 * r['fraction']:.3g} %"
                        print(
                            f"{r['map']:<9} {r['metric']:<10} {r['kind']:<8} {edit:>4} "
                            f"{r['flipped']:>8} {r['changed']:>8} {popped:>8} {r['wasted']:>8} "
                            f"{r['repair_ms']:>10.2f} {r['full_ms']:>8.2f} {r['speedup']:>7.1f}x"
                            + (f"  {seed:>4}" if args.seeds > 1 else ""),
                            flush=True,
                        )
    print("load average after:", " ".join(f"{v:.1f}" for v in os.getloadavg()))


if __name__ == "__main__":
    main()
