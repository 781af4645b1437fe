"""Car-like planning: neurofield's heading lattice against OMPL's sampling planners, in one run.

Run: ``.venv/bin/python -m benchmarks.bench_car [--runs N] [--budgets 1 5] [--quick]``
(OMPL's Python bindings: ``pip install -e '.[bench]'``).

Maps, the same footprint and turning radius for both sides:

1. ``Berlin_0_256`` (MovingAI, ``/work/shared/data/movingai``, or ``tests/data/movingai``)
   at 1 m per cell, a 4.5 x 1.8 m car turning at 5 m, 72 headings; start and goal from the
   map's scenarios (buckets 20 and 30: 80-120 cells apart), headings the free bin
   nearest the direction to the other end;
2. a parking lot (12 x 8 m at 0.05 m per cell) with a row of parked cars and one empty
   slot: a 0.5 x 0.3 m robot car turning at 1 m parks facing the kerb (it may reverse in
   when it can reverse).

Models: forward only (ours ``reverse=False``, OMPL's ``DubinsStateSpace``) and forward and
reverse (ours ``reverse=True`` with no penalties, OMPL's ``ReedsSheppStateSpace``).  OMPL
plans with RRT*, BIT* and AORRTC under the path-length objective for each time budget,
``--runs`` seeds each; its validity checker tests the exact footprint against the blocked
cells (separating axes, the same test as ours without our sampling margin) and motions are
checked every half cell.  Printed: ours (A*: cold = lattice built + plan; warm = the plan
alone on a built lattice; the field's time too), and per planner and budget the solve rate,
the mean length over solved runs, its ratio to ours and the best run's (> 1: OMPL's path
is longer), and whether any run came within 5 % of ours.  OMPL 2.0.1's AORRTC often finds
a path and then reports "zero-length path found" after its own
simplification (it counts as unsolved then).

Where the models differ: our poses lie on the lattice (start and goal snapped to a cell
centre and a 5-degree bin; OMPL plans between the exact poses), our footprint is grown by
the sampling margin (``core.vehicle``), and our path is optimal among lattice paths, not
among all curves; OMPL's paths are checked at discrete states only, ours along the whole
sweep.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np
from neurofield.core.maps import read_movingai_map, read_movingai_scen
from neurofield.core.vehicle import Vehicle
from neurofield.core.vehicle._geometry import rect_touches_square

PLANNERS = ("RRTstar", "BITstar", "AORRTC")
ROOTS = [Path("/work/shared/data/movingai"), Path(__file__).parents[1] / "tests/data/movingai"]


@numba.njit(cache=True)
def pose_collides(blocked, res, ox, oy, x, y, th, half_length, half_width):
    """The exact footprint at ``(x, y, th)`` [m] against every blocked cell (off the map
    blocked): separating axes in cell units."""
    h, w = blocked.shape
    px = (x - ox) / res - 0.5  # cell units: cell (row, col) centre at (col, h - 1 - row)
    py = (y - oy) / res - 0.5
    reach = math.hypot(half_length, half_width) + 1.0
    for cx in range(math.floor(px - reach), math.ceil(px + reach) + 1):
        for cy in range(math.floor(py - reach), math.ceil(py + reach) + 1):
            row = h - 1 - cy
            if 0 <= row < h and 0 <= cx < w and not blocked[row, cx]:
                continue
            if rect_touches_square(px, py, th, half_length, half_width, cx, cy):
                return True
    return False


def berlin():
    root = next(r for r in ROOTS if (r / "Berlin_0_256.map").exists())
    free = read_movingai_map(root / "Berlin_0_256.map")
    scen = read_movingai_scen(root / "Berlin_0_256.map.scen")
    return free, [s for s in scen if s.bucket in (20, 30)]


def parking():
    """A 12 x 8 m lot at 0.05 m: walls, a row of parked cars along the bottom (0.35 x 0.6 m
    each, 0.55 m apart centre to centre) with slot 9 empty; start in the aisle."""
    res = 0.05
    h, w = 160, 240
    free = np.ones((h, w), bool)
    free[:2, :] = free[-2:, :] = False
    free[:, :2] = free[:, -2:] = False
    for k in range(18):
        if k == 9:
            continue
        x0 = 0.3 + 0.55 * k
        c0, c1 = int(x0 / res), int((x0 + 0.35) / res)
        free[h - int(0.7 / res) : h - 2, c0:c1] = False
    goal_x = 0.3 + 0.55 * 9 + 0.175
    return free, res, (1.0, 4.0, 0.0), (goal_x, 0.4, -math.pi / 2)


def heading_toward(space, cell, other):
    """The free heading bin of ``cell`` nearest the direction to ``other`` (or None)."""
    want = math.atan2(-(other[0] - cell[0]), other[1] - cell[1])
    bins = space.vehicle.headings
    order = sorted(
        range(bins), key=lambda b: abs(math.remainder(b * space.bin_width - want, 2 * math.pi))
    )
    for b in order:
        if space.free[cell[0], cell[1], b]:
            return b * space.bin_width
    return None


def ours(car, free, res, start, goal):
    t = time.perf_counter()
    space = car.cspace(free, resolution=res)
    built = time.perf_counter() - t
    t = time.perf_counter()
    r = space.plan(start, goal, "astar")
    cold = built + time.perf_counter() - t
    warm = min(_timed(lambda: space.plan(start, goal, "astar")) for _ in range(3))
    field = _timed(lambda: space.plan(start, goal, "field"))
    return space, r, cold, warm, field


def _timed(fn):
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def ompl_plan(model, planner, free, res, car, start, goal, budget, seed):
    """One OMPL run: ``(solved, length [m])``, the length of the path densely interpolated
    along the state space's own curves."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.RNG.setSeed(seed)
    r = car.turning_radius
    space = ob.DubinsStateSpace(r) if model == "dubins" else ob.ReedsSheppStateSpace(r)
    h, w = free.shape
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, w * res)
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, h * res)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    blocked = ~free
    hl, hw = car.length / 2 / res, car.width / 2 / res

    def valid(state):
        return not pose_collides(
            blocked, res, 0.0, 0.0, state.getX(), state.getY(), state.getYaw(), hl, hw
        )

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.5 * res / space.getMaximumExtent())
    a, b = space.allocState(), space.allocState()
    for s, pose in ((a, start), (b, goal)):
        s.setX(pose[0])
        s.setY(pose[1])
        s.setYaw(math.remainder(pose[2], 2 * math.pi))  # SO(2) bounds are [-pi, pi)
    ss.setStartAndGoalStates(a, b, res)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    ss.setPlanner(getattr(og, planner)(si))
    status = ss.solve(budget)
    if str(status) != "Exact solution" or not ss.haveExactSolutionPath():
        return False, math.nan
    path = ss.getSolutionPath()
    first, last = path.getState(0), path.getState(path.getStateCount() - 1)
    if (
        math.hypot(first.getX() - start[0], first.getY() - start[1]) > res
        or math.hypot(last.getX() - goal[0], last.getY() - goal[1]) > 2 * res
    ):
        return False, math.nan  # not a path from the start to the goal
    path.interpolate(max(2, int(path.length() / (0.25 * res))))
    xy = np.array(
        [(path.getState(i).getX(), path.getState(i).getY()) for i in range(path.getStateCount())]
    )
    return True, float(np.hypot(*np.diff(xy, axis=0).T).sum())


def problems(quick):
    out = []
    free, scen = berlin()
    res = 1.0
    car_f = Vehicle(4.5, 1.8, 5.0, headings=72)
    probe = car_f.cspace(free, resolution=res)
    h = free.shape[0]
    picked = 0
    for s in scen:
        ths = heading_toward(probe, s.start, s.goal), heading_toward(probe, s.goal, s.start)
        if None in ths:
            continue
        start = ((s.start[1] + 0.5) * res, (h - s.start[0] - 0.5) * res, ths[0])
        goal = ((s.goal[1] + 0.5) * res, (h - s.goal[0] - 0.5) * res, ths[1] + math.pi)
        if not probe.free[probe.snap(goal)]:
            goal = (goal[0], goal[1], ths[1])
        out.append((f"Berlin/{s.bucket}.{picked}", free, res, (4.5, 1.8, 5.0), start, goal))
        picked += 1
        if picked >= (1 if quick else 3):
            break
    pfree, pres, pstart, pgoal = parking()
    out.append(("parking", pfree, pres, (0.5, 0.3, 1.0), pstart, pgoal))
    return out


def reeds_shepp_against_ompl(n: int = 20000, seed: int = 1) -> None:
    """Our Reeds-Shepp distance (the A* bound when the car may reverse) against OMPL's
    ``ReedsSheppStateSpace.distance`` on ``n`` random pose pairs: the largest difference and
    the time per call of each (ours compiled, called from Python like OMPL's binding)."""
    from neurofield.core.vehicle._reeds_shepp import reeds_shepp_length
    from ompl import base as ob

    rng = np.random.default_rng(seed)
    pairs = np.column_stack(
        [
            rng.uniform(-5, 5, (n, 2)),
            rng.uniform(-4, 4, n),
            rng.uniform(-5, 5, (n, 2)),
            rng.uniform(-4, 4, n),
        ]
    ).tolist()
    r = 1.3
    space = ob.ReedsSheppStateSpace(r)
    a, b = space.allocState(), space.allocState()
    reeds_shepp_length(*pairs[0], r)  # compiled before the clock starts
    t = time.perf_counter()
    ours_ = [reeds_shepp_length(*p, r) for p in pairs]
    t_ours = time.perf_counter() - t
    t = time.perf_counter()
    theirs = []
    for x0, y0, th0, x1, y1, th1 in pairs:
        a.setX(x0), a.setY(y0), a.setYaw(th0), b.setX(x1), b.setY(y1), b.setYaw(th1)
        theirs.append(space.distance(a, b))
    t_ompl = time.perf_counter() - t
    diff = max(abs(u - v) for u, v in zip(ours_, theirs, strict=True))
    print(
        f"reeds-shepp distance vs OMPL: {n} pose pairs, max |ours - OMPL| {diff:.2e} m; "
        f"{1e6 * t_ours / n:.2f} us a call ours, {1e6 * t_ompl / n:.2f} us OMPL's "
        f"(ratio {t_ompl / t_ours:.2f}; both include the Python call)"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--budgets", type=float, nargs="+", default=[1.0, 5.0])
    ap.add_argument("--quick", action="store_true", help="one Berlin problem, one run, 1 s")
    args = ap.parse_args(argv)
    if args.quick:
        args.runs, args.budgets = 1, [1.0]
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    print(f"# bench_car: runs={args.runs} budgets={args.budgets} cpus={os.cpu_count()}")
    reeds_shepp_against_ompl(2000 if args.quick else 20000)
    print(
        f"{'problem':<12} {'model':<7} {'planner':<22} {'solved':>7} {'length m':>9} "
        f"{'ratio':>6} {'best':>6} {'<=5%':>5} {'time s':>8}"
    )
    for name, free, res, (length, width, radius), start, goal in problems(args.quick):
        for model in ("dubins", "reeds-shepp"):
            car = Vehicle(length, width, radius, reverse=model != "dubins", headings=72)
            _, r, cold, warm, field = ours(car, free, res, start, goal)
            ref = r.length if r.reached else math.nan
            if not r.reached:
                print(f"{name:<12} {model[:7]:<7} {'ours: no lattice path':<22}")
            else:
                print(
                    f"{name:<12} {model[:7]:<7} {'ours astar cold/warm':<22} {'1/1':>7} "
                    f"{ref:>9.2f} {1.0:>6.2f} {'':>6} {'':>5} {cold:>8.3f} / {warm:.3f} "
                    f"(field {field:.3f}; {r.expansions} expanded, snap "
                    f"{r.start['offset']:.2f} m)"
                )
            for planner in PLANNERS:
                for budget in args.budgets:
                    got = [
                        ompl_plan(model, planner, free, res, car, start, goal, budget, seed + 1)
                        for seed in range(args.runs)
                    ]
                    lens = [ln for ok, ln in got if ok]
                    mean = float(np.mean(lens)) if lens else math.nan
                    best = min(lens) if lens else math.nan
                    close = any(ln <= 1.05 * ref for ln in lens)
                    print(
                        f"{name:<12} {model[:7]:<7} {planner + f' @ {budget:g} s':<22} "
                        f"{len(lens)}/{args.runs:>5} {mean:>9.2f} {mean / ref:>6.2f} "
                        f"{best / ref:>6.2f} "
                        f"{'yes' if close else 'no':>5} {budget:>8.3f}"
                    )
            sys.stdout.flush()
    sys.stdout.flush()
    os._exit(0)  # nanobind reports OMPL's leaked functions at interpreter exit: not ours


if __name__ == "__main__":
    main()
