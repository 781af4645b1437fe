"""The compare view's figures, and what the expansion trace costs.

Run: ``.venv/bin/python -m benchmarks.bench_trace [--repeat N]``

On the paper's demo map (``core.paper_setup``) and the MovingAI maps of tests/data/movingai
that fit the trace limit (262,144 cells), each with the longest scenario of its
``.map.scen`` (chebyshev with corner cutting: every move 1, the metric the field runs):

- the work of each planner, as ``/compare`` shows it: the field's ticks (until the start
  fires) and neurons fired; A*'s and Dijkstra's cells expanded and largest open set;
- the time of A* untraced (``core._astar.astar_path``, the default path) against the same
  search traced (``core.search_trace``) in the same loop, and their ratio (> 1: the trace
  costs that factor; the arrays it fills are of the grid's size).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from neurofield.core._astar import astar_path
from neurofield.core._lattice import Lattice
from neurofield.core._metrics import metric_kernel, move_costs
from neurofield.core.maps import read_movingai_map, read_movingai_scen

from neurofield import core

DATA = Path(__file__).parents[1] / "tests" / "data" / "movingai"
LIMIT = 262_144


def cases():
    free, start, goal = core.paper_setup(seed=0)
    yield "paper-demo", free, start, goal
    for path in sorted(DATA.glob("*.map")):
        free = read_movingai_map(path)
        if free.size > LIMIT:
            continue
        scens = read_movingai_scen(path.with_name(path.name + ".scen"))
        scen = max(scens, key=lambda s: s.optimal_length)
        yield path.stem, free, tuple(scen.start), tuple(scen.goal)


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs per timing (the best kept)")
    args = parser.parse_args(argv)
    costs = move_costs(metric_kernel("chebyshev"))
    print(
        f"{'map':16} {'cells':>7} {'cost':>6} {'ticks':>6} {'fired':>7} {'A* exp':>7} "
        f"{'A* open':>7} {'Dij exp':>7} {'A* ms':>8} {'traced ms':>9} {'ratio':>6}"
    )
    for name, free, start, goal in cases():
        wave = core.wave_trace(free, start, goal)
        astar = core.search_trace(free, start, goal)
        dijkstra = core.search_trace(free, start, goal, algorithm="dijkstra")
        assert astar.cost == dijkstra.cost == wave.result.cost == wave.ticks - 1
        lat = Lattice(free, (False, False), corner_cutting=True)
        plain = best(lambda lat=lat, s=start, g=goal: astar_path(lat, s, [g], costs), args.repeat)
        traced = best(lambda f=free, s=start, g=goal: core.search_trace(f, s, g), args.repeat)
        print(
            f"{name:16} {free.size:7d} {astar.cost:6.0f} {wave.ticks:6d} {wave.fired:7d} "
            f"{astar.expanded:7d} {int(np.max(astar.open_sizes())):7d} {dijkstra.expanded:7d} "
            f"{plain * 1e3:8.3f} {traced * 1e3:9.3f} {traced / plain:6.1f}"
        )


if __name__ == "__main__":
    main()
