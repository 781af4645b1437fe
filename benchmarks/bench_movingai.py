"""Point-to-point planning on the MovingAI maps: engine astar against exact and A* peers.

Run: ``.venv/bin/python -m benchmarks.bench_movingai [DIR] [--limit N]``

For every scenario of every ``NAME.map.scen`` in DIR (default: the maps in
tests/data/movingai), one after the other in the same loop so that load swings hit all
of them alike:

1. MovingAI's rule (octile, no corner cutting): ``core.exact_distance`` to the scenario's
   goal (one Dijkstra field, what ``engine="exact"`` computes) against A* two ways:
   ``core.PathFinder`` (the map prepared once, jump point search with jump tables and,
   once queries have searched the map a few times, landmarks; the time to build the
   finder and its landmarks is in its total) and a one-off ``core.plan(engine="astar")``
   per query (checks and pads the grid every call, jump point search without tables).
   Every length must equal the published one;
2. chebyshev with corner cutting (every move 1), the metric of pyastar2d's
   ``astar_path(allow_diagonal=True)``: a ``PathFinder`` of that metric against it;
3. octile with corner cutting, the metric of libtcod's ``tcod.path.AStar(cost, diagonal=
   sqrt 2)``: a ``PathFinder`` of that metric against it.

``--blocks`` runs each engine's queries on a map back to back instead (its data stays in
cache between queries, as for a user asking one planner many questions).

Neither peer offers MovingAI's rule (no corner cutting), hence 2 and 3.  Each peer must
find our length (within 1e-6 relative: libtcod sums float32 costs).  The peers' times
include only their search (their grids are built once per map, as our finders).  Prints
per map the mean and p99 time per query and total-time ratios (> 1 = astar is faster).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
from neurofield.core import PathFinder, exact_distance, plan
from neurofield.core.maps import (
    length_matches,
    read_movingai_map,
    read_movingai_scen,
    sample_evenly,
)

ROOT = Path(__file__).resolve().parents[1]
SQRT2 = math.sqrt(2.0)


def _peers():
    """The peers that are installed: {name: module}."""
    out = {}
    try:
        import pyastar2d

        out["pyastar2d"] = pyastar2d
    except ImportError:  # pragma: no cover - bench extra missing
        pass
    try:
        import tcod.path

        out["tcod"] = tcod.path
    except ImportError:  # pragma: no cover - bench extra missing
        pass
    return out


def _timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def bench_map(scen_path: Path, limit: int | None, peers: dict, blocks: bool = False) -> dict:
    """Time every engine on the map's scenarios: per scenario one query of each engine
    after the other, or with ``blocks`` each engine's queries back to back (as a user
    asking one planner many questions), the engines one after the other."""
    free = read_movingai_map(scen_path.with_name(scen_path.name.removesuffix(".scen")))
    scenarios = read_movingai_scen(scen_path)
    chosen = [scenarios[i] for i in sample_evenly(len(scenarios), limit)]
    builds: dict[str, float] = {}

    def finder(name, **kw):
        t, out = _timed(lambda: PathFinder(free, **kw))
        builds[name] = t
        return out

    movingai = finder("astar", metric="octile", corner_cutting=False)
    engines = {
        "exact": lambda s: exact_distance(free, s.goal, metric="octile", corner_cutting=False),
        "astar": lambda s: movingai.plan(s.start, s.goal),
        "plan astar": lambda s: plan(
            free, s.start, s.goal, metric="octile", corner_cutting=False, engine="astar"
        ),
    }
    if "pyastar2d" in peers:
        chebyshev = finder("astar chebyshev", metric="chebyshev", corner_cutting=True)
        weights = np.where(free, 1.0, np.inf).astype(np.float32)
        engines["astar chebyshev"] = lambda s: chebyshev.plan(s.start, s.goal)
        engines["pyastar2d"] = lambda s: peers["pyastar2d"].astar_path(
            weights, s.start, s.goal, allow_diagonal=True
        )
    if "tcod" in peers:
        octile_cut = finder("astar octile cut", metric="octile", corner_cutting=True)
        astar_tcod = peers["tcod"].AStar(free.astype(np.int8), diagonal=SQRT2)
        engines["astar octile cut"] = lambda s: octile_cut.plan(s.start, s.goal)
        engines["tcod"] = lambda s: astar_tcod.get_path(*s.start, *s.goal)
    times = {name: [0.0] * len(chosen) for name in engines}
    out = {name: [None] * len(chosen) for name in engines}

    def run(name, k):
        landmarks = movingai.landmarks
        times[name][k], out[name][k] = _timed(lambda: engines[name](chosen[k]))
        if movingai.landmarks != landmarks:  # this query built them: say so apart
            builds["landmarks"] = times[name][k]

    if blocks:
        for name in engines:
            for k in range(len(chosen)):
                run(name, k)
    else:
        for k in range(len(chosen)):
            for name in engines:
                run(name, k)
    for k, s in enumerate(chosen):
        _check(s, {name: out[name][k] for name in engines})
    return {
        "map": scen_path.name.removesuffix(".scen"),
        "queries": len(chosen),
        "times": times,
        "builds": builds,
        "landmarks": movingai.landmarks,
    }


def _check(s, got: dict) -> None:
    """Every engine's length for scenario ``s`` is the published one (peers: ours)."""
    dist, r, one = got["exact"], got["astar"], got["plan astar"]
    assert r.reached and length_matches(r.cost, s), (s.start, s.goal, r.cost)
    assert length_matches(dist[s.start], s) and abs(r.cost - dist[s.start]) < 1e-9
    assert abs(one.cost - r.cost) < 1e-9, (s, one.cost, r.cost)
    if "pyastar2d" in got:
        ours, path = got["astar chebyshev"], got["pyastar2d"]
        assert len(path) - 1 == ours.cost, (s.start, s.goal, len(path) - 1, ours.cost)
    if "tcod" in got:
        ours, path = got["astar octile cut"], got["tcod"]
        cells = np.array([s.start, *path])
        steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
        length = float(np.where(steps == 2, SQRT2, 1.0).sum())
        assert abs(length - ours.cost) <= 1e-6 * max(1.0, ours.cost), (s, length, ours.cost)


def _stats(seconds: list[float]) -> tuple[float, float, float]:
    a = np.asarray(seconds) * 1e3
    return float(a.mean()), float(np.percentile(a, 99)), float(a.sum())


PAIRS = (
    ("exact", "astar", "MovingAI rule: exact (Dijkstra field) vs astar (PathFinder)"),
    ("exact", "plan astar", "MovingAI rule: exact vs one-off plan(engine='astar') per query"),
    ("pyastar2d", "astar chebyshev", "chebyshev + corner cutting: pyastar2d vs astar (PathFinder)"),
    ("tcod", "astar octile cut", "octile + corner cutting: libtcod AStar vs astar (PathFinder)"),
)


def _table(results: list[dict], peer: str, ours: str, title: str) -> None:
    """Per map: the peer's and our mean/p99 per query and the total ratio (our total with
    the finder's build time, and the landmarks' if a query built them)."""
    print(f"\n{title}")
    head = (
        f"{'map':22} {'queries':>7} {peer + ' mean/p99 [ms]':>26} "
        f"{ours + ' mean/p99 [ms]':>30} {'build [ms]':>10} {'total ratio':>12}"
    )
    print(head)
    print("-" * len(head))
    totals = [0.0, 0.0]
    for r in results:
        pm, pp, ps = _stats(r["times"][peer])
        om, op, os_ = _stats(r["times"][ours])
        build = 1e3 * r["builds"].get(ours, 0.0)
        os_ += build  # the landmarks' build is inside the query that made it
        totals[0] += ps
        totals[1] += os_
        print(
            f"{r['map']:22} {r['queries']:>7} {pm:>14.3f} / {pp:<9.3f} "
            f"{om:>18.3f} / {op:<9.3f} {build:>10.1f} {ps / os_:>12.1f}"
        )
    print(f"{'all maps':22} {'':>7} {'':>26} {'':>30} {'':>10} {totals[0] / totals[1]:>12.1f}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", nargs="?", default=str(ROOT / "tests" / "data" / "movingai"))
    parser.add_argument("--limit", type=int, default=None, help="scenarios per map (even)")
    parser.add_argument(
        "--blocks",
        action="store_true",
        help="per map, each engine's queries back to back (default: per scenario, one "
        "query of each engine after the other)",
    )
    args = parser.parse_args(argv)
    peers = _peers()
    # compile (or load) every kernel before timing
    warm = np.ones((4, 4), dtype=bool)
    exact_distance(warm, (0, 0), metric="octile", corner_cutting=False)
    for metric, cut in (("octile", False), ("chebyshev", True), ("octile", True)):
        plan(warm, (0, 0), (3, 3), metric=metric, corner_cutting=cut, engine="astar")
        PathFinder(warm, metric=metric, corner_cutting=cut, landmarks=1).plan((0, 0), (3, 3))
    scen_paths = sorted(Path(args.dir).glob("*.map.scen"), key=lambda p: p.name.lower())
    print(
        f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}, "
        f"peers: {', '.join(peers) or 'none'}"
    )
    print("order: " + ("each engine's queries back to back" if args.blocks else "per scenario"))
    results = [bench_map(p, args.limit, peers, args.blocks) for p in scen_paths]
    for peer, ours, title in PAIRS:
        if all(peer in r["times"] for r in results):
            _table(results, peer, ours, title)
    print("\nlandmarks built (PathFinder, MovingAI rule), the query that built them [ms]:")
    for r in results:
        print(f"  {r['map']:22} {r['landmarks']}  {1e3 * r['builds'].get('landmarks', 0.0):.1f}")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
