"""``POST /api/plan`` under load: tail latency and requests per second per core.

Run: ``.venv/bin/python -m benchmarks.bench_plan_load [--runs 5] [--before DIR]``

Starts a real ``neurofield serve`` (scene off, no demo) and sends 256 x 256 plans (20 %
random obstacles, corner to corner) from 16 concurrent clients, each request a different
grid (a pool of 64 distinct maps, so no answer could come from a cache).  Per run it
reports p50 / p99 latency, requests per second, and requests per second per core: requests
divided by the server's CPU seconds over the run (one core fully busy for a second = one
CPU second), so the load generator, which shares the machine, does not count.

``--before DIR`` also starts the server of another checkout (e.g. a worktree of an older
commit) and interleaves its runs with ours, so both see the same load; ``--format`` picks
the grid encoding (``rows``, the text rows; ``packed``, base64 of packbits, docs/design.md §10.2).
"""

from __future__ import annotations

import argparse
import base64
import http.client
import json
import os
import sys
import tempfile
import threading
import time
from contextlib import ExitStack
from pathlib import Path

import numpy as np
import psutil
from neurofield.core.maps import format_rows

from benchmarks._live import live_server
from neurofield import core

SIZE = 256
POOL = 64


def bodies(fmt: str, extra: dict | None = None) -> list[bytes]:
    out = []
    for seed in range(POOL):
        free = core.random_map((SIZE, SIZE), 0.2, seed=seed, keep_free=[(0, 0), (SIZE - 1,) * 2])
        if fmt == "rows":
            grid = {"rows": format_rows(free)}
        else:
            bits = np.packbits(free.ravel(), bitorder="little").tobytes()
            grid = {"shape": [SIZE, SIZE], "packed": base64.b64encode(bits).decode()}
        body = {"grid": grid, "start": [0, 0], "goal": [SIZE - 1, SIZE - 1], **(extra or {})}
        out.append(json.dumps(body).encode())
    return out


def _post(conn, body: bytes) -> int:
    conn.request("POST", "/api/plan", body=body, headers={"content-type": "application/json"})
    r = conn.getresponse()
    r.read()
    return r.status


def load_run(port: int, pid: int, pool: list[bytes], clients: int, per_client: int) -> dict:
    """One run: ``clients`` threads, ``per_client`` requests each, on kept-alive
    connections; the pool is walked from a different offset by each client."""
    latencies: list[float] = []
    lock = threading.Lock()
    start = threading.Barrier(clients + 1)

    def client(k: int) -> None:
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
        assert _post(conn, pool[k % len(pool)]) == 200  # connect and warm
        mine = []
        start.wait()
        for i in range(per_client):
            body = pool[(k * 7 + i) % len(pool)]
            t = time.perf_counter()
            status = _post(conn, body)
            mine.append((time.perf_counter() - t) * 1e3)
            assert status == 200, status
        conn.close()
        with lock:
            latencies.extend(mine)

    threads = [threading.Thread(target=client, args=(k,)) for k in range(clients)]
    for t in threads:
        t.start()
    proc = psutil.Process(pid)
    start.wait()
    cpu0, wall0 = sum(proc.cpu_times()[:2]), time.perf_counter()
    for t in threads:
        t.join()
    cpu1, wall1 = sum(proc.cpu_times()[:2]), time.perf_counter()
    a = np.asarray(latencies)
    n = len(latencies)
    return {
        "p50": float(np.percentile(a, 50)),
        "p99": float(np.percentile(a, 99)),
        "rps": n / (wall1 - wall0),
        "rps_per_core": n / max(cpu1 - cpu0, 1e-9),
        "cpu": (cpu1 - cpu0) / (wall1 - wall0),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--clients", type=int, default=16)
    parser.add_argument("--requests", type=int, default=20, help="per client per run")
    parser.add_argument("--format", choices=("rows", "packed"), default="rows")
    parser.add_argument("--before", type=Path, default=None, help="another checkout's root")
    parser.add_argument("--before-format", choices=("rows", "packed"), default="rows")
    args = parser.parse_args(argv)
    servers = [("after", Path(__file__).resolve().parents[1], args.format)]
    if args.before is not None:
        servers.insert(0, ("before", args.before.resolve(), args.before_format))
    print(
        f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}; "
        f"{args.clients} clients x {args.requests} requests per run, {POOL} distinct "
        f"{SIZE}x{SIZE} grids"
    )
    with ExitStack() as stack:
        live = []
        for name, root, fmt in servers:
            data = stack.enter_context(tempfile.TemporaryDirectory())
            proc, port = stack.enter_context(live_server(data, root=root))
            pool = bodies(fmt)
            load_run(port, proc.pid, pool, 2, 3)  # compile, warm every path
            live.append((name, fmt, proc, port, pool))
        results = {name: [] for name, *_ in live}
        for run in range(args.runs):
            for name, _fmt, proc, port, pool in live:
                r = load_run(port, proc.pid, pool, args.clients, args.requests)
                results[name].append(r)
                print(
                    f"run {run + 1} {name:6}: p50 {r['p50']:6.1f} ms  p99 {r['p99']:6.1f} ms  "
                    f"{r['rps']:6.1f} req/s  {r['rps_per_core']:6.1f} req/s per core  "
                    f"(server CPU {r['cpu']:.2f} cores)"
                )
    print(f"\n{'server':8} {'format':7} {'p99 < 50 ms':>12} {'median p99':>11} "
          f"{'median req/s/core':>18}")  # fmt: skip
    medians = {}
    for name, fmt, *_ in live:
        rs = results[name]
        ok = sum(r["p99"] < 50 for r in rs)
        p99 = float(np.median([r["p99"] for r in rs]))
        per_core = float(np.median([r["rps_per_core"] for r in rs]))
        medians[name] = per_core
        print(f"{name:8} {fmt:7} {f'{ok} of {len(rs)}':>12} {p99:11.1f} {per_core:18.1f}")
    if "before" in medians:
        print(f"\nreq/s per core, after / before: {medians['after'] / medians['before']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
