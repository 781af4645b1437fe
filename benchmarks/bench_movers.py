"""Benchmark: the session's robot among moving obstacles, over seeded scenarios.

Run: ``.venv/bin/python -m benchmarks.bench_movers [--seeds 50] [--side 32] [--quick]``

Scenario (seed ``s``): a ``side``² map with 10 % random obstacles (``core.random_map``),
start and goal in opposite corners, and ``k`` movers (``k`` = 2, 6, 12: the densities),
rectangles of 1-3 x 1-3 cells at random places with random velocities in {-1, 0, 1}²,
moving every 2 ticks.  The robot walks one cell a tick (speed = fps), driven tick by tick
on this thread (the session's own ``_tick``: field, movers, robot, no ticker).

Movers do not know the robot; the robot waits for them to pass and steps aside when one is
about to move onto it.  Reported per density, over the seeds: collisions (a mover's move
the robot could not get out of the way of, so the mover stopped at it — the robot JSON's
``collisions`` — plus ticks it shares a cell with a mover: must be 0), dodges (steps
aside), goals reached, and against two references computed afterwards:

* cost: cells walked / the static shortest way (``exact_distance`` on the map without
  movers: a lower bound of any walk's cost);
* time: ticks to the goal / the optimum in hindsight (a space-time BFS over the movers'
  recorded positions: the earliest tick any walker of one cell a tick, waiting allowed,
  could have reached the goal without touching a mover; the movers bounced off our robot,
  so this is the optimum given the trajectories that happened).
"""

from __future__ import annotations

import argparse

import numpy as np
from neurofield.server.sessions import SessionManager
from scipy import ndimage

from neurofield import core

DENSITIES = (2, 6, 12)
MAX_TICKS = 4000


def scenario(seed, movers, side, density=0.1):
    rng = np.random.default_rng(seed)
    start, goal = (1, 1), (side - 2, side - 2)
    free = core.random_map((side, side), density, seed=seed, keep_free=[start, goal])
    out = []
    while len(out) < movers:
        h, w = (int(v) for v in rng.integers(1, 4, size=2))
        r, c = int(rng.integers(0, side - h)), int(rng.integers(0, side - w))
        if any(r <= p[0] < r + h and c <= p[1] < c + w for p in (start, goal)):
            continue
        v = [int(x) for x in rng.integers(-1, 2, size=2)]
        out.append({"cells": [[r, c], [r + h - 1, c + w - 1]], "velocity": v})
    return free, start, goal, out


def mask(shape, movers):
    out = np.zeros(shape, dtype=bool)
    for m in movers:
        (r0, c0), (r1, c1) = m["cells"]
        out[r0 : r1 + 1, c0 : c1 + 1] = True
    return out


def hindsight_ticks(free, start, goal, blocked):
    """Earliest tick a one-cell-a-tick walker reaches ``goal`` avoiding ``blocked[t]``."""
    reach = np.zeros(free.shape, dtype=bool)
    reach[start] = True
    ring = np.ones((3, 3), dtype=bool)
    for t, now in enumerate(blocked, start=1):
        reach = ndimage.binary_dilation(reach, structure=ring) & free & ~now
        if reach[goal]:
            return t
    return None


def run(seed, movers, side):
    free, start, goal, spec = scenario(seed, movers, side)
    s = SessionManager().create(free, start=start, goal=goal)
    s.set_movers(spec, period=2)
    with s.lock:
        s.robot.walk(start=start, speed=s.fps)
    collisions = 0
    blocked = []
    ticks = None
    for t in range(1, MAX_TICKS + 1):
        s.tick_once()
        robot = s.robot_json()
        now = mask(free.shape, s.movers_json())
        blocked.append(now)
        if now[tuple(robot["cell"])] or not free[tuple(robot["cell"])]:
            collisions += 1
        if robot["state"] == "reached":
            ticks = t
            break
    robot = s.robot_json()
    collisions += robot["collisions"]
    shortest = float(core.exact_distance(free, goal)[start])
    best = hindsight_ticks(free, start, goal, blocked)
    return collisions, ticks, robot["cost"], shortest, best, robot["dodges"]


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--side", type=int, default=32)
    parser.add_argument("--quick", action="store_true", help="5 seeds")
    args = parser.parse_args(argv)
    seeds = 5 if args.quick else args.seeds
    print(f"robot among movers: {seeds} seeds x {len(DENSITIES)} densities, {args.side}²")
    print(
        "movers  collisions  dodges  reached  cost/shortest (mean, max)"
        "  ticks/hindsight (mean, max)"
    )
    for k in DENSITIES:
        rows = [run(seed, k, args.side) for seed in range(seeds)]
        collisions = sum(r[0] for r in rows)
        done = [r for r in rows if r[1] is not None]
        cost = [r[2] / r[3] for r in done]
        time = [r[1] / r[4] for r in done if r[4]]
        print(
            f"{k:>6} {collisions:>11} {sum(r[5] for r in rows):>7} {len(done):>5}/{seeds:<3} "
            f"{np.mean(cost):>12.3f} {np.max(cost):>8.3f}"
            f"{np.mean(time):>22.3f} {np.max(time):>8.3f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
