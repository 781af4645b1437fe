"""Benchmark of the C-space builder (``core.cspace``) against numpy peers, in one run.

Run: ``.venv/bin/python -m benchmarks.bench_cspace [--repeat N]``

Cases (seeded, obstacles kept off the base):

1. 2 links at 360 x 360 with 20 circles: the compiled kernel against (a) a straightforward
   numpy per-cell check (a Python loop over the cells, each pose's links against all
   circles with numpy) and (b) the numpy reference vectorised over all cells
   (``implementation="reference"``);
2. 2 links at 360 x 360 with 10 circles and 10 pentagons: kernel against the reference;
3. 3 links at 64^3 with 20 circles: kernel against the reference.

The per-cell loop is timed on a sample of cells and scaled to all of them (it takes
minutes otherwise). Times are best of ``--repeat`` after a warm-up (numba compilation
excluded). Prints seconds and ratios (peer time / our time, > 1 = the kernel is faster).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from neurofield.core.cspace import PlanarArm

TWO_PI = 2 * math.pi


def best_time(fn, repeat):
    fn()
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def scene(seed, n_circles, n_polys=0):
    rng = np.random.default_rng(seed)

    def centre():
        while True:
            c = rng.uniform(-2.0, 2.0, 2)
            if np.hypot(*c) > 0.8:
                return c

    circles = np.array([[*centre(), rng.uniform(0.05, 0.25)] for _ in range(n_circles)])
    polys = []
    for _ in range(n_polys):
        a = np.sort(rng.uniform(0, TWO_PI, 5))
        polys.append(centre() + rng.uniform(0.1, 0.3) * np.c_[np.cos(a), np.sin(a)])
    return circles, polys


def per_cell_numpy(arm, circles, resolution, cells):
    """The straightforward check: for each cell, its centre pose's links (numpy) against
    every circle grown by the sweep bound. Returns the blocked flags of ``cells``."""
    delta = TWO_PI / resolution
    chord = 2 * math.sin(delta / 4)
    centres, radii = circles[:, :2], circles[:, 2]
    out = np.zeros(len(cells), dtype=bool)
    for k, cell in enumerate(cells):
        pts = arm.points(delta * (cell + 0.5))
        for i in range(arm.links):
            a, b = pts[i], pts[i + 1]
            ends = [np.hypot(*(pts[e] - pts[: i + 1]).T).sum() for e in (i, i + 1)]
            grow = chord * max(ends)
            d = b - a
            t = np.clip(((centres - a) @ d) / (d @ d), 0, 1)
            gap = np.hypot(*(a + t[:, None] * d - centres).T)
            if np.any(gap <= radii + grow):
                out[k] = True
                break
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="timed calls per measurement")
    parser.add_argument("--sample", type=int, default=4000, help="cells the per-cell loop checks")
    args = parser.parse_args(argv)
    rows = []

    arm2 = PlanarArm([1.0, 0.8])
    circles, _ = scene(0, 20)
    ours = best_time(lambda: arm2.cspace(circles=circles, resolution=360), args.repeat)
    ref = best_time(
        lambda: arm2.cspace(circles=circles, resolution=360, implementation="reference"),
        args.repeat,
    )
    cs = arm2.cspace(circles=circles, resolution=360)
    rng = np.random.default_rng(1)
    cells = np.argwhere(np.ones(cs.shape, dtype=bool))[rng.choice(cs.free.size, args.sample)]
    t = time.perf_counter()
    blocked = per_cell_numpy(arm2, circles, 360, cells)
    loop = (time.perf_counter() - t) * cs.free.size / args.sample
    if not np.array_equal(blocked, ~cs.free[tuple(cells.T)]):
        raise SystemExit("per-cell numpy check disagrees with the kernel")
    rows.append(("2 links 360² 20 circles", "per-cell numpy loop (scaled)", ours, loop))
    rows.append(("2 links 360² 20 circles", "numpy vectorised reference", ours, ref))

    circles, polys = scene(2, 10, 10)
    kw = {"circles": circles, "polygons": polys, "resolution": 360}
    ours = best_time(lambda: arm2.cspace(**kw), args.repeat)
    ref = best_time(lambda: arm2.cspace(**kw, implementation="reference"), args.repeat)
    rows.append(("2 links 360² 10 circles + 10 polygons", "numpy vectorised reference", ours, ref))

    arm3 = PlanarArm([1.0, 0.8, 0.5])
    circles, _ = scene(3, 20)
    ours = best_time(lambda: arm3.cspace(circles=circles, resolution=64), args.repeat)
    ref = best_time(
        lambda: arm3.cspace(circles=circles, resolution=64, implementation="reference"), 1
    )
    rows.append(("3 links 64³ 20 circles", "numpy vectorised reference", ours, ref))

    print(f"{'case':40} {'peer':32} {'ours [s]':>9} {'peer [s]':>9} {'ratio':>8}")
    for case, peer, t_ours, t_peer in rows:
        print(f"{case:40} {peer:32} {t_ours:9.4f} {t_peer:9.3f} {t_peer / t_ours:8.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
