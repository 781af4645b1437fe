"""Benchmark of per-cell costs (docs/design.md §10.4) against their peers, all measured in one run.

Run: ``.venv/bin/python -m benchmarks.bench_costs [--quick] [--repeat N]``
(where ``OPENBLAS_CORETYPE`` / ``OPENBLAS_L2_SIZE`` are set, unset them for this command
only: ``env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python -m ...``).

Map: 1024² (``--quick``: 256²) with 25 % seeded random obstacles and seeded whole-number
costs 1-9 on every cell; start and goal far apart in the largest component. Measured, best
of ``--repeat`` after one warm-up call (numba compilation excluded):

1. the octile plan with per-cell costs (``core.plan``, engine exact: the cost Dijkstra
   from the goal and the climb) against scipy ``csgraph.dijkstra`` on the same directed
   8-connected graph (edge k -> m weighs base * cost[m]; graph build not timed; same cost
   asserted), and against scikit-image ``graph.MCP_Geometric(fully_connected=True)``
   (``find_costs`` + ``traceback``). MCP_Geometric prices a move by its length times the
   *mean* of the two cells' costs, a different model of the same work, so its cost is only
   reported; the chebyshev line against scikit-image ``MCP`` (each move pays the entered
   cell's cost, our model) asserts the same cost; targets >= 1x and >= 3x;
2. the field (``NeuralField(cost=...)``: costs as conduction delays) to convergence (every
   reachable neuron active, its LTA asserted equal to max(0, n - D)) against our exact
   cost Dijkstra (``exact_distance(cost=...)``): field time / Dijkstra time, target <= 10;
3. ``plan_many`` with 1000 starts (one wave, every robot climbs it) against 1000 single
   ``plan(engine="astar")`` queries on the same map (every cost asserted equal), octile,
   target >= 50x.

Prints one table of ratios (peer time / our time, > 1 means we are faster; line 2 is our
field over our Dijkstra).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np
from neurofield.core import (
    NeuralField,
    exact_distance,
    far_apart_pair,
    moves,
    plan,
    plan_many,
    random_map,
)

from benchmarks._table import best_time, print_table

SQRT2 = math.sqrt(2.0)


def make_case(n: int, seed: int):
    free = random_map((n, n), 0.25, seed=seed)
    cost = np.random.default_rng(seed).integers(1, 10, size=free.shape).astype(np.float64)
    start, goal = far_apart_pair(free)
    return free, cost, start, goal


def cost_graph(free, cost, metric):
    """The directed 8-connected graph of free cells, edge k -> m weighing base * cost[m]
    (corners may be cut, as ``core``'s default), as a scipy CSR matrix (not timed)."""
    from scipy.sparse import csr_matrix

    idx = np.arange(free.size).reshape(free.shape)
    rows, cols, weights = [], [], []
    h, w = free.shape
    for d in moves(2):
        dr, dc = d
        a = (slice(max(0, -dr), min(h, h - dr)), slice(max(0, -dc), min(w, w - dc)))
        b = (slice(max(0, dr), min(h, h + dr)), slice(max(0, dc), min(w, w + dc)))
        ok = free[a] & free[b]
        base = SQRT2 if (metric == "octile" and dr and dc) else 1.0
        rows.append(idx[a][ok])
        cols.append(idx[b][ok])
        weights.append(base * cost[b][ok])
    r, c, wt = np.concatenate(rows), np.concatenate(cols), np.concatenate(weights)
    return csr_matrix((wt, (r, c)), shape=(free.size, free.size))


def bench_plan(name, case, repeat, rows):
    from scipy.sparse.csgraph import dijkstra
    from skimage.graph import MCP, MCP_Geometric

    free, cost, start, goal = case
    peer_repeat = max(1, repeat // 2)
    ours, r = best_time(lambda: plan(free, start, goal, metric="octile", cost=cost), repeat)
    assert r.reached and r.engine == "exact", (r.reached, r.engine)
    graph = cost_graph(free, cost, "octile")
    si = int(np.ravel_multi_index(start, free.shape))
    gi = int(np.ravel_multi_index(goal, free.shape))
    t_sp, (dist, _pred) = best_time(
        lambda: dijkstra(graph, directed=True, indices=si, return_predecessors=True), peer_repeat
    )
    assert math.isclose(dist[gi], r.cost, rel_tol=1e-9), (dist[gi], r.cost)
    rows.append(
        (name, "octile cost plan vs scipy dijkstra (same graph)", t_sp / ours, ">= 1", ours)
    )
    weights = np.where(free, cost, np.inf)

    def geometric():
        m = MCP_Geometric(weights, fully_connected=True)
        cum, _ = m.find_costs([start], [goal])
        return cum[goal], m.traceback(goal)

    t_geo, (cum, _path) = best_time(geometric, peer_repeat)
    rows.append(
        (
            name,
            f"octile cost plan vs skimage MCP_Geometric ({cum / r.cost:.2f}x our cost)",
            t_geo / ours,
            ">= 3",
            ours,
        )
    )
    ours_c, rc = best_time(lambda: plan(free, start, goal, cost=cost), repeat)

    def mcp():
        m = MCP(weights, fully_connected=True)
        got, _ = m.find_costs([start], [goal])
        return got[goal], m.traceback(goal)

    t_mcp, (got, _path) = best_time(mcp, peer_repeat)
    assert math.isclose(got - cost[start], rc.cost, rel_tol=1e-9), (
        got,
        rc.cost,
    )  # MCP adds the source's cost
    rows.append(
        (name, "chebyshev cost plan vs skimage MCP (same cost)", t_mcp / ours_c, "", ours_c)
    )


def bench_field(name, case, repeat, rows):
    free, cost, _start, goal = case
    t_dij, D = best_time(lambda: exact_distance(free, goal, cost=cost), repeat)
    reached = np.isfinite(D)
    far = np.unravel_index(np.argmax(np.where(reached, D, -1)), D.shape)
    far = tuple(int(v) for v in far)
    ticks = int(D[far]) + 1

    def converge():
        field = NeuralField(free, goal, cost=cost)
        field.run_until_active(far, max_ticks=ticks)
        return field, field.lta

    t_field, (field, lta) = best_time(converge, repeat)
    assert field.tick == ticks, (field.tick, ticks)
    want = np.where(reached, np.maximum(ticks - np.where(reached, D, 0), 0), 0)
    assert np.array_equal(lta, want)
    rows.append(
        (
            name,
            f"cost field ({ticks} ticks, {field.implementation}) / exact cost Dijkstra",
            t_field / t_dij,
            "<= 10",
            t_field,
        )
    )


def bench_many(name, case, n_starts, repeat, rows):
    free, cost, _start, goal = case
    D = exact_distance(free, goal, metric="octile", cost=cost)
    cells = np.argwhere(np.isfinite(D) & (D > 0))
    rng = np.random.default_rng(1)
    starts = [
        tuple(int(v) for v in c) for c in cells[rng.choice(len(cells), n_starts, replace=False)]
    ]
    opts = {"metric": "octile", "cost": cost}
    ours, many = best_time(lambda: plan_many(free, starts, goal, **opts), repeat)
    assert all(r.reached for r in many)

    def singles():
        return [plan(free, s, goal, engine="astar", **opts) for s in starts]

    plan(free, starts[0], goal, engine="astar", **opts)  # compile
    t = time.perf_counter()
    single = singles()
    t_single = time.perf_counter() - t
    for a, b in zip(many, single, strict=True):
        assert math.isclose(a.cost, b.cost, rel_tol=1e-9), (a.cost, b.cost)
    rows.append(
        (
            name,
            f"plan_many {n_starts} starts vs {n_starts} astar plans",
            t_single / ours,
            ">= 50",
            ours,
        )
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="256² only, 1 repeat")
    parser.add_argument("--repeat", type=int, default=3, help="timed calls per measurement")
    parser.add_argument("--starts", type=int, default=1000, help="starts of plan_many")
    args = parser.parse_args(argv)
    repeat = 1 if args.quick else args.repeat
    n = 256 if args.quick else 1024
    name = f"random {n}²"
    case = make_case(n, seed=n)
    rows = []
    bench_plan(name, case, repeat, rows)
    bench_field(name, case, repeat, rows)
    bench_many(name, case, args.starts, repeat, rows)
    print(f"numpy {np.__version__}; costs 1-9 on every cell, 25 % obstacles")
    print_table(rows, name=16, what=62, target=7)
    return 0


if __name__ == "__main__":
    sys.exit(main())
