"""Benchmark: how long the running field needs to be right again after its map changes
(``NeuralField.edit``, ``core._field_living``) against restarting the wave, in one run.

Run: ``.venv/bin/python -m benchmarks.bench_living [--side 1024] [--quick] [--field ...]``

Map: ``side``² with 20 % seeded random obstacles, the goal at the centre; the field has run
until its wave is over.  Fields (``--field``, default all):

* ``chebyshev``: the paper's field, every delay one tick (the unit-delay kernel);
* ``octile23``: an octile session's metric as whole ticks, straight 2 and diagonal 3 (a
  custom kernel: octile's sqrt 2 is no whole number of ticks) — conduction delays;
* ``costmap``: a session's cost layer, nav2's inflation of the obstacles
  (``core.maps.inflate``, radius 6 cells, ``traversal_cost``: costs 1-11), chebyshev —
  conduction delays of up to 11 ticks.

Edits:

* ``box``: a 4 x 4 box blocked a quarter of the way from the goal to the edge;
* ``door``: the same box freed again (a door opening);
* ``wall``: a wall across 70 % of the map's width, a quarter of the way out;
* ``goal``: the goal moved by ``side / 8`` cells;
* ``cost box`` / ``cost band`` (delayed fields): the box, or the wall's cells, painted with
  cost 5 (a cost paint; on a field without a layer it starts one).

For each: ticks until ``settled`` (the field is exactly the new map's field at that tick:
checked against ``core.IncrementalDistance``), the neurons re-initialised at the edit,
and the CPU time (``time.process_time``) of the edit plus those ticks; against a restart,
a new field on the new map, which is right everywhere only once its wave has covered the
map (``max D + 1`` ticks: timed with ``run_until_active`` on the farthest cell).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from neurofield.core import IncrementalDistance, NeuralField, random_map
from neurofield.core._closed_form import closed_form_lta
from neurofield.core.maps import inflate, traversal_cost

OCTILE23 = np.array([[3.0, 2.0, 3.0], [2.0, 0.0, 2.0], [3.0, 2.0, 3.0]])
FIELDS = ("chebyshev", "octile23", "costmap")


def run_out(field, dist) -> None:
    far = np.unravel_index(np.argmax(np.where(np.isfinite(dist), dist, -1)), dist.shape)
    field.run_until_active(tuple(int(v) for v in far))


def setup(kind, free):
    """``(field keyword arguments, cost layer or None)`` of a field kind."""
    if kind == "octile23":
        return {"metric": OCTILE23}, None
    if kind == "costmap":
        costmap = inflate(free, 1.0, 0.0, 6.0, 1.0)
        cost = traversal_cost(costmap, factor=0.05)
        cost[~free] = 1.0
        return {}, cost
    return {}, None


def edits(free, goal, cost, delayed):
    side = free.shape[0]
    q = side // 4
    r, c = goal[0] + q, goal[1]
    box = free.copy()
    box[r : r + 4, c : c + 4] = False
    wall = free.copy()
    wall[goal[0] + q, int(0.15 * side) : int(0.85 * side)] = False
    moved = (goal[0] + side // 8, goal[1] + side // 8)
    yield "box", box, goal, cost, free
    yield "door", free, goal, cost, box
    yield "wall", wall, goal, cost, free
    yield "goal", free, moved, cost, free
    if delayed:
        layer = np.ones(free.shape) if cost is None else cost.copy()
        boxed = layer.copy()
        boxed[r : r + 4, c : c + 4] = 5.0
        yield "cost box", free, goal, boxed, free
        band = layer.copy()
        band[~wall & free] = 5.0
        yield "cost band", free, goal, band, free


def case(name, new_free, new_goal, new_cost, old_free, goal, kw, cost):
    new_free = new_free.copy()
    new_free[new_goal] = True
    field = NeuralField(old_free, goal, cost=cost, **kw)
    run_out(field, IncrementalDistance(old_free, goal, cost=cost, **kw).distance)
    t0 = time.process_time()
    field.edit(free=new_free, goal=new_goal, cost=new_cost)
    purged = field.purged
    ticks = 0
    while not field.settled:
        field.step()
        ticks += 1
    t_edit = time.process_time() - t0
    dist = IncrementalDistance(new_free, new_goal, cost=new_cost, **kw).distance
    rho = np.where(np.isfinite(dist), dist, -1).astype(np.int64)
    assert np.array_equal(field.lta, closed_form_lta(rho, field.tick)), "not right"
    t0 = time.process_time()
    fresh = NeuralField(new_free, new_goal, cost=new_cost, **kw)
    run_out(fresh, dist)
    t_restart = time.process_time() - t0
    restart_ticks = int(dist[np.isfinite(dist)].max()) + 1
    return {
        "edit": name,
        "purged": purged,
        "ticks": ticks,
        "ms": 1e3 * t_edit,
        "restart_ticks": restart_ticks,
        "restart_ms": 1e3 * t_restart,
    }


def warm_up() -> None:
    """Compile the kernels (numba) on a small map before anything is timed."""
    free = np.ones((16, 16), dtype=bool)
    for kw in ({}, {"metric": OCTILE23}):
        small = NeuralField(free, (0, 0), **kw)
        small.run(20)
        small.edit(free=free, goal=(5, 5))
        small.run(60)
        small.edit(free=free, goal=(3, 3), cost=np.full(free.shape, 2.0))
        small.run(60)
        small.edit(free=free, goal=(3, 3))
        small.run(60)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=int, default=1024)
    parser.add_argument("--quick", action="store_true", help="128²")
    parser.add_argument("--field", choices=FIELDS, action="append", help="default: all")
    args = parser.parse_args(argv)
    side = 128 if args.quick else args.side
    free = random_map((side, side), 0.2, seed=0)
    goal = (side // 2, side // 2)
    free[goal] = True
    warm_up()
    load = os.getloadavg()[0]
    print(f"the field following an edit vs restarting the wave, {side}², 20 % obstacles")
    print(f"load average {load:.1f} (CPU times of this process)")
    for kind in args.field or FIELDS:
        kw, cost = setup(kind, free)
        print(f"\n{kind}")
        print("edit        re-initialised  ticks to settle      ms  | restart ticks      ms")
        for name, new_free, new_goal, new_cost, old_free in edits(
            free, goal, cost, kind != "chebyshev"
        ):
            r = case(name, new_free, new_goal, new_cost, old_free, goal, kw, cost)
            print(
                f"{r['edit']:<11} {r['purged']:>14} {r['ticks']:>16} {r['ms']:>8.1f}  | "
                f"{r['restart_ticks']:>13} {r['restart_ms']:>8.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
