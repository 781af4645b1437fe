"""Benchmark of the N-D core against its peers, all measured in one run.

Run: ``.venv/bin/python -m benchmarks.bench_nd [--quick] [--repeat N]``
(where ``OPENBLAS_CORETYPE`` / ``OPENBLAS_L2_SIZE`` are set, unset them for this command
only: ``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python -m ...``).

Maps: 64³ and 128³ with 25 % seeded random obstacles, a 64³ torus (every axis periodic)
and a 48 x 96 x 96 ``random_building``; start and goal far apart in the largest
component.  Measured, best of ``--repeat`` after one warm-up call (numba compilation
excluded):

1. exact hop plan (``core.plan``, chebyshev: BFS to the start + the climb) against scipy
   ``csgraph.dijkstra(unweighted=True)`` on the same 26-connected graph (graph build not
   timed) and scikit-image ``graph.MCP(fully_connected=True)`` (``find_costs`` +
   ``traceback``; N-D); targets >= 3x and >= 10x;
2. the field to convergence (every reachable neuron active, default A = 54) against our
   exact BFS: field time / BFS time, target <= 10;
3. the field's memory per cell: its arrays, and the peak RSS growth of a fresh process.

Prints one table of ratios (peer time / our time, > 1 means we are faster).
"""

from __future__ import annotations

import argparse
import subprocess
import sys

import numpy as np
from neurofield.core import (
    NeuralField,
    exact_distance,
    far_apart_pair,
    moves,
    plan,
    random_building,
    random_map,
)

from benchmarks._table import best_time, print_table


def far_case(free, periodic=False):
    """Start and goal far apart in the largest component (``core.far_apart_pair``)."""
    start, goal = far_apart_pair(free, periodic=periodic)
    return free, start, goal, periodic


def moore_graph(free, periodic):
    """The (3^N - 1)-connected graph of free cells as a scipy CSR matrix (not timed)."""
    from scipy.sparse import csr_matrix

    idx = np.arange(free.size).reshape(free.shape)
    rows, cols = [], []
    for d in moves(free.ndim):
        src = [slice(None)] * free.ndim
        dst = [slice(None)] * free.ndim
        nb_free, nb_idx = free, idx
        for axis, dv in enumerate(d):
            if dv and periodic:
                nb_free = np.roll(nb_free, -dv, axis)
                nb_idx = np.roll(nb_idx, -dv, axis)
            elif dv:
                n = free.shape[axis]
                src[axis] = slice(max(0, -dv), min(n, n - dv))
                dst[axis] = slice(max(0, dv), min(n, n + dv))
        a, b = tuple(src), tuple(dst)
        ok = free[a] & nb_free[b]
        rows.append(idx[a][ok])
        cols.append(nb_idx[b][ok])
    r = np.concatenate(rows)
    c = np.concatenate(cols)
    return csr_matrix((np.ones(r.size), (r, c)), shape=(free.size, free.size))


def bench_hop(name, case, repeat, rows):
    from scipy.sparse.csgraph import dijkstra

    free, start, goal, periodic = case
    ours, r = best_time(lambda: plan(free, start, goal, periodic=periodic), repeat)
    assert r.reached and r.engine == "exact"
    graph = moore_graph(free, periodic)
    gi = int(np.ravel_multi_index(goal, free.shape))
    si = int(np.ravel_multi_index(start, free.shape))
    t_sp, (dist, _pred) = best_time(
        lambda: dijkstra(graph, indices=gi, unweighted=True, return_predecessors=True),
        max(1, repeat // 2),
    )
    assert dist[si] == r.cost, (dist[si], r.cost)
    rows.append((name, "hop plan vs scipy dijkstra(unweighted)", t_sp / ours, ">= 3", ours))
    if not periodic:  # MCP has no wrap-around
        from skimage.graph import MCP

        costs = np.where(free, 1.0, np.inf)

        def mcp():
            m = MCP(costs, fully_connected=True)
            cum, _ = m.find_costs([goal], [start])
            return cum[start], m.traceback(start)

        t_mcp, (cum, _path) = best_time(mcp, max(1, repeat // 2))
        assert cum - 1 == r.cost, (cum, r.cost)  # MCP also counts the goal cell's cost
        rows.append(
            (name, "hop plan vs scikit-image MCP (fully connected)", t_mcp / ours, ">= 10", ours)
        )
    return r


def bench_field(name, case, repeat, rows):
    free, _start, goal, periodic = case
    t_bfs, rho = best_time(lambda: exact_distance(free, goal, periodic=periodic), repeat)
    far = np.unravel_index(np.argmax(np.where(np.isfinite(rho), rho, -1)), rho.shape)
    far = tuple(int(v) for v in far)
    ticks = int(rho[far]) + 1

    def converge():
        field = NeuralField(free, goal, periodic=periodic)
        field.run_until_active(far, max_ticks=ticks)
        return field, field.lta

    t_field, (field, lta) = best_time(converge, repeat)
    assert field.tick == ticks and field.implementation == "binary"
    want = np.where(np.isfinite(rho), np.maximum(ticks - rho, 0), 0)
    assert np.array_equal(lta, want)
    rows.append(
        (
            name,
            f"field ({ticks} ticks, A = {field.inhibition:g}) / exact BFS time",
            t_field / t_bfs,
            "<= 10",
            t_field,
        )
    )
    kernel = field._engine.state  # the wavefront kernel's arrays
    arrays = [field.free, kernel.lat.pfree, kernel.rho, kernel.order, kernel.lat.canon]
    state = sum(a.nbytes for a in arrays)
    rows.append((name, "field arrays, bytes per cell", state / free.size, "report", None))


# Peak RSS from /proc (VmHWM belongs to this process image).
MEMORY_PROBE = """
import sys, numpy as np
from neurofield.core import NeuralField
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
n = int(sys.argv[1])
NeuralField(np.ones((4, 4, 4), dtype=bool), (0, 0, 0)).run_until_active((3, 3, 3))  # compile
free = np.random.default_rng(n).integers(0, 4, size=(n, n, n), dtype=np.uint8) >= 1
free[0, 0, 0] = free[n - 1, n - 1, n - 1] = True
base = hwm()
field = NeuralField(free, (0, 0, 0))
field.run_until_active((n - 1, n - 1, n - 1), max_ticks=4 * n)
print((hwm() - base) / free.size)
"""


def bench_memory(n, rows):
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_PROBE, str(n)], capture_output=True, text=True, check=True
    )
    rows.append(
        (f"{n}³", "field peak RSS growth, bytes per cell", float(out.stdout), "report", None)
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="64³ maps only, 1 repeat")
    parser.add_argument("--repeat", type=int, default=3, help="timed calls per measurement")
    args = parser.parse_args(argv)
    repeat = 1 if args.quick else args.repeat
    cases = [("random 64³", far_case(random_map((64,) * 3, 0.25, seed=64)))]
    cases.append(("torus 64³", far_case(random_map((64,) * 3, 0.25, seed=65), periodic=True)))
    if not args.quick:
        cases.append(("random 128³", far_case(random_map((128,) * 3, 0.25, seed=128))))
        cases.append(("building", far_case(random_building((48, 96, 96), seed=1))))
    rows = []
    for name, case in cases:
        bench_hop(name, case, repeat, rows)
        bench_field(name, case, repeat, rows)
    bench_memory(64 if args.quick else 128, rows)
    print(f"numpy {np.__version__}")
    print_table(rows, name=16)
    return 0


if __name__ == "__main__":
    sys.exit(main())
