"""Benchmark of the core engines against their peers, all measured in one run.

Run: ``.venv/bin/python -m benchmarks.bench_core [--quick] [--repeat N]``
(where ``OPENBLAS_CORETYPE`` / ``OPENBLAS_L2_SIZE`` are set, unset them for this command
only: ``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python -m ...``).

Maps: 256², 1024², 2048² with 30 % seeded random obstacles, and MovingAI ``maze512-1-0``
(its longest scenario).  Measured, best of ``--repeat`` after one warm-up call (so numba
compilation is excluded):

1. exact hop plan (``core.plan``, chebyshev, BFS + path) against scikit-image
   ``route_through_array(fully_connected=True, geometric=False)``, scipy
   ``csgraph.dijkstra(unweighted=True)`` (graph build excluded) and pyastar2d;
2. exact octile distances without corner cutting (``core.exact_distance``, numba Dijkstra)
   against scipy's weighted ``dijkstra`` on the same graph (build excluded);
3. the faithful field to convergence (A = 18, every reachable neuron active) against the
   naive numpy Eq. 4-5 loop (``core.reference_step``) and against the exact BFS;
4. peak memory per cell of a field.

Prints one table of ratios (peer time / our time, > 1 means we are faster) with the
targets of issue 2.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
from neurofield.core import (
    MOVES,
    NeuralField,
    coupling_masks,
    exact_distance,
    plan,
    random_map,
    reference_step,
)

from benchmarks._table import best_time, print_table

MOVINGAI = Path(__file__).resolve().parents[1] / "tests" / "data" / "movingai"


def random_case(n, seed):
    """A 30 % random map with a start near the top-left and a goal near the bottom-right,
    both in the big component that stays connected even without corner cutting."""
    free = random_map((n, n), 0.3, seed=seed)
    centre = _nearest_free(free, (n // 2, n // 2))
    d = exact_distance(free, centre, metric="octile", corner_cutting=False)
    ok = np.argwhere(np.isfinite(d))
    assert len(ok) > free.sum() // 2, "the centre is not in the big component"
    start = tuple(int(v) for v in ok[np.argmin(ok.sum(axis=1))])
    goal = tuple(int(v) for v in ok[np.argmax(ok.sum(axis=1))])
    return free, start, goal


def _nearest_free(free, cell):
    cells = np.argwhere(free)
    k = np.argmin(np.abs(cells - np.array(cell)).sum(axis=1))
    return tuple(int(v) for v in cells[k])


def maze_case():
    from neurofield.core.maps import read_movingai_map, read_movingai_scen

    free = read_movingai_map(MOVINGAI / "maze512-1-0.map")
    s = max(read_movingai_scen(MOVINGAI / "maze512-1-0.map.scen"), key=lambda s: s.optimal_length)
    return free, s.start, s.goal


def grid_graph(free, corner_cutting, weighted):
    """The 8-connected graph of free cells as a scipy CSR matrix (the build is not timed)."""
    from scipy.sparse import csr_matrix

    h, w = free.shape
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, vals = [], [], []
    for dr, dc in MOVES:
        r0, r1 = max(0, -dr), min(h, h - dr)
        c0, c1 = max(0, -dc), min(w, w - dc)
        ok = free[r0:r1, c0:c1] & free[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
        if dr and dc and not corner_cutting:
            ok &= free[r0 + dr : r1 + dr, c0:c1] & free[r0:r1, c0 + dc : c1 + dc]
        rows.append(idx[r0:r1, c0:c1][ok])
        cols.append(idx[r0 + dr : r1 + dr, c0 + dc : c1 + dc][ok])
        cost = math.sqrt(2.0) if (dr and dc and weighted) else 1.0
        vals.append(np.full(rows[-1].size, cost))
    return csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    )


def bench_hop(name, case, repeat, rows):
    from scipy.sparse.csgraph import dijkstra
    from skimage.graph import route_through_array

    free, start, goal = case
    ours, r = best_time(lambda: plan(free, start, goal), repeat)
    assert r.reached and r.engine == "exact"
    costs = np.where(free, 1.0, np.inf)
    t_sk, (_sk_path, sk_cost) = best_time(
        lambda: route_through_array(costs, start, goal, fully_connected=True, geometric=False),
        max(1, repeat // 2),
    )
    assert sk_cost - 1 == r.cost, (sk_cost, r.cost)  # skimage also counts the start cell
    graph = grid_graph(free, True, False)
    gi = goal[0] * free.shape[1] + goal[1]
    t_sp, (dist, _) = best_time(
        lambda: dijkstra(graph, indices=gi, unweighted=True, return_predecessors=True), repeat
    )
    assert dist[start[0] * free.shape[1] + start[1]] == r.cost
    t_bfs, d = best_time(lambda: exact_distance(free, goal), repeat)
    t_sp_full = t_sp
    rows.append((name, "hop plan vs skimage route_through_array", t_sk / ours, ">= 10", ours))
    rows.append((name, "hop plan vs scipy dijkstra(unweighted)", t_sp / ours, ">= 3", ours))
    rows.append((name, "hop distances (BFS) vs scipy unweighted", t_sp_full / t_bfs, "", t_bfs))
    try:
        import pyastar2d

        weights = np.where(free, 1.0, np.inf).astype(np.float32)
        t_a, a_path = best_time(
            lambda: pyastar2d.astar_path(weights, start, goal, allow_diagonal=True), repeat
        )
        assert len(a_path) - 1 == r.cost
        rows.append((name, "hop plan vs pyastar2d (A*, one pair)", t_a / ours, "", ours))
    except ImportError:  # pragma: no cover - bench extra missing
        pass
    return d


def bench_octile(name, case, repeat, rows):
    from scipy.sparse.csgraph import dijkstra

    free, start, goal = case
    ours, d = best_time(
        lambda: exact_distance(free, goal, metric="octile", corner_cutting=False), repeat
    )
    graph = grid_graph(free, False, True)
    gi = goal[0] * free.shape[1] + goal[1]
    t_sp, dist = best_time(lambda: dijkstra(graph, indices=gi), repeat)
    sp = dist.reshape(free.shape)
    assert np.allclose(np.where(np.isfinite(d), d, -1), np.where(np.isfinite(sp), sp, -1))
    t_plan, r = best_time(
        lambda: plan(free, start, goal, metric="octile", corner_cutting=False), repeat
    )
    assert abs(r.cost - d[start]) < 1e-9
    rows.append((name, "octile no-cut Dijkstra vs scipy dijkstra", t_sp / ours, ">= 1 (2)", ours))
    rows.append((name, "octile no-cut plan vs scipy dijkstra", t_sp / t_plan, "", t_plan))
    try:
        import skfmm

        phi = np.ma.MaskedArray(np.ones(free.shape), mask=~free)
        phi[goal] = -1.0
        t_fmm, _ = best_time(lambda: skfmm.distance(phi), max(1, repeat // 2))
        rows.append((name, "octile no-cut Dijkstra vs scikit-fmm (Euclid)", t_fmm / ours, "", ours))
    except ImportError:  # pragma: no cover
        pass


def field_to_convergence(free, goal, far, ticks):
    field = NeuralField(free, goal)
    field.run_until_active(far, max_ticks=ticks)
    return field, field.lta


def naive_field(free, goal, ticks):
    """The literal numpy Eq. 4-5 loop (the reference the fast path is tested against)."""
    lam = free.astype(np.float64)
    y = np.zeros(free.shape)
    y[goal] = 1.0
    masks = coupling_masks(free, True)
    sta = np.zeros(free.shape)
    lta = np.zeros(free.shape)
    for _ in range(ticks):
        sta, lta = reference_step(sta, lta, lam, y, 18.0, masks)
    return lta


def bench_field(name, case, repeat, rows, quick):
    free, _, goal = case
    t_bfs, rho = best_time(lambda: exact_distance(free, goal), repeat)
    far = np.unravel_index(np.argmax(np.where(np.isfinite(rho), rho, -1)), rho.shape)
    far = (int(far[0]), int(far[1]))
    ticks = int(rho[far]) + 1
    t_field, (field, lta) = best_time(lambda: field_to_convergence(free, goal, far, ticks), repeat)
    assert field.tick == ticks and field.implementation == "binary"
    want = np.where(np.isfinite(rho), np.maximum(ticks - rho, 0), 0)
    assert np.array_equal(lta, want)
    naive_ticks = min(ticks, 60) if quick else ticks
    t0 = time.perf_counter()
    naive_lta = naive_field(free, goal, naive_ticks)
    t_naive = (time.perf_counter() - t0) * ticks / naive_ticks
    if naive_ticks == ticks:
        assert np.array_equal(naive_lta, want)
    note = "" if naive_ticks == ticks else f" ({naive_ticks} of {ticks} ticks, scaled)"
    rows.append(
        (
            name,
            f"field to convergence vs naive numpy loop{note}",
            t_naive / t_field,
            ">= 20",
            t_field,
        )
    )
    rows.append(
        (
            name,
            f"field ({ticks} ticks) vs exact BFS: field/exact time",
            t_field / t_bfs,
            "<= 10",
            t_field,
        )
    )


# Peak RSS from /proc (VmHWM belongs to this process image; ru_maxrss would include the
# parent's size at fork time).
MEMORY_PROBE = """
import sys, numpy as np
from neurofield.core import NeuralField
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
n = int(sys.argv[1])
NeuralField(np.ones((4, 4), dtype=bool), (0, 0)).run_until_active((3, 3))  # compile
# a 1-byte-per-cell map draw, so building the map does not set the peak
free = np.random.default_rng(n).integers(0, 10, size=(n, n), dtype=np.uint8) >= 3
free[0, 0] = free[n - 1, n - 1] = True
base = hwm()
field = NeuralField(free, (0, 0))
field.run_until_active((n - 1, n - 1), max_ticks=4 * n)
lta = field.lta
print((hwm() - base) / free.size)
"""


def bench_memory(n, rows):
    free = random_map((n, n), 0.3, seed=n, keep_free=[(0, 0), (n - 1, n - 1)])
    NeuralField(free, (0, 0)).step()  # compile outside the measurement
    tracemalloc.start()
    field = NeuralField(free, (0, 0))
    field.run_until_active((n - 1, n - 1), max_ticks=4 * n)
    _ = field.lta
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    # the arrays of the field, its map, its engine and the kernel's state, each once
    parts = (field, field._map, field._engine, field._engine.state)
    arrays = {id(v): v for p in parts for v in vars(p).values() if isinstance(v, np.ndarray)}
    state = sum(v.nbytes for v in arrays.values())
    rows.append((f"{n}²", "field state bytes per cell (binary path)", state / free.size, "", None))
    rows.append(
        (f"{n}²", "field peak traced bytes per cell (tracemalloc)", peak / free.size, "", None)
    )
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, str(n)], capture_output=True, text=True, check=True
    )
    rows.append((f"{n}²", "field peak RSS growth bytes per cell", float(out.stdout), "", None))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="256² and 512² only, 1 repeat")
    parser.add_argument("--repeat", type=int, default=3, help="timed calls per measurement")
    args = parser.parse_args(argv)
    repeat = 1 if args.quick else args.repeat
    sizes = [256] if args.quick else [256, 1024, 2048]
    rows = []
    for n in sizes:
        case = random_case(n, seed=n)
        bench_hop(f"random{n}", case, repeat, rows)
        bench_octile(f"random{n}", case, repeat, rows)
    if (MOVINGAI / "maze512-1-0.map").exists():
        maze = maze_case()
        bench_hop("maze512", maze, repeat, rows)
        bench_octile("maze512", maze, repeat, rows)
        bench_field("maze512", maze, repeat, rows, quick=args.quick)
    bench_field("random512", random_case(512, seed=512), repeat, rows, quick=args.quick)
    bench_memory(512 if args.quick else 2048, rows)
    try:
        from threadpoolctl import threadpool_info

        blas = [
            i.get("internal_api", "?") + ":" + str(i.get("architecture"))
            for i in threadpool_info()
            if i.get("user_api") == "blas"
        ]
    except ImportError:  # pragma: no cover
        blas = []
    print(f"numpy {np.__version__}; BLAS {', '.join(blas) or 'unknown'}")
    print_table(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
