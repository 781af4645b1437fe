"""Benchmark of the web service: plan latency, websocket streaming, session memory.

Run: ``.venv/bin/python -m benchmarks.bench_server [--quick]``

Starts a real ``neurofield serve`` (scene off, no demo) on free ports and measures
1. ``POST /api/plan`` on a 256 x 256 map: p50/p99 latency with 1 and 16 concurrent
   clients, against ``core.plan`` called in-process on the same map (the peer);
2. a 512 x 512 session played at fps=60 to 1 and to 10 websocket viewers: delivered fps
   per viewer (ratio to the requested 60) and the server's CPU use;
3. resident memory per 1024 x 1024 session.
"""

from __future__ import annotations

import argparse
import http.client
import json
import multiprocessing as mp
import os
import statistics
import sys
import tempfile
import threading
import time
import urllib.request

import numpy as np
import psutil
from neurofield.core.maps import format_rows
from websockets.sync.client import connect

from benchmarks._live import create_session, live_server
from neurofield import core


def post(conn: http.client.HTTPConnection, path: str, body: bytes) -> tuple[int, bytes]:
    conn.request("POST", path, body=body, headers={"content-type": "application/json"})
    r = conn.getresponse()
    return r.status, r.read()


def percentiles(ms: list[float]) -> tuple[float, float]:
    a = np.asarray(ms)
    return float(np.percentile(a, 50)), float(np.percentile(a, 99))


def bench_plan(port: int, n_requests: int) -> list[tuple]:
    free = core.random_map((256, 256), 0.2, seed=0, keep_free=[(0, 0), (255, 255)])
    start, goal = (0, 0), (255, 255)
    body = json.dumps(
        {"grid": {"rows": format_rows(free)}, "start": list(start), "goal": list(goal)}
    ).encode()
    # peer: the same plan in-process (no HTTP, no JSON)
    core.plan(free, start, goal)
    peer = []
    for _ in range(max(20, n_requests // 4)):
        t = time.perf_counter()
        core.plan(free, start, goal)
        peer.append((time.perf_counter() - t) * 1e3)
    peer_p50, peer_p99 = percentiles(peer)
    rows = [("neurofield.core.plan in-process (peer)", 1, peer_p50, peer_p99, 1.0)]
    for clients in (1, 16):
        per_client = max(5, n_requests // clients)
        latencies: list[float] = []
        lock = threading.Lock()

        def client(k: int, per_client=per_client, lock=lock, latencies=latencies) -> None:
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
            post(conn, "/api/plan", body)  # warm the connection
            mine = []
            for _ in range(per_client):
                t = time.perf_counter()
                status, _ = post(conn, "/api/plan", body)
                mine.append((time.perf_counter() - t) * 1e3)
                assert status == 200
            conn.close()
            with lock:
                latencies.extend(mine)

        threads = [threading.Thread(target=client, args=(k,)) for k in range(clients)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        p50, p99 = percentiles(latencies)
        rows.append((f"POST /api/plan, {clients} client(s)", clients, p50, p99, p50 / peer_p50))
    return rows


def session_tick(port: int, sid: str) -> int:
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/sessions/{sid}") as r:
        return json.load(r)["tick"]


def _viewer(url: str, ready, window, out) -> None:
    """One websocket viewer in its own process: frames received inside ``window``."""
    with connect(url, max_size=None) as ws:
        ready.put(True)
        t0, t1 = window.get()
        n = 0
        while time.monotonic() < t1:
            try:
                msg = ws.recv(timeout=1)
            except TimeoutError:
                continue
            if isinstance(msg, bytes) and t0 <= time.monotonic() < t1:
                n += 1
        out.put(n / (t1 - t0))


def bench_stream(port: int, pid: int, seconds: float) -> list[tuple]:
    # Viewers run in their own processes so that the readers do not share one GIL; the
    # monotonic clock is system-wide, so one window serves all of them.
    ctx = mp.get_context("spawn")
    rows = []
    fps = 60
    for viewers in (1, 10):
        sid = create_session(port, np.ones((512, 512), dtype=bool), (256, 256))
        url = f"ws://127.0.0.1:{port}/api/sessions/{sid}/stream"
        ready, window, out = ctx.Queue(), ctx.Queue(), ctx.Queue()
        procs = [
            ctx.Process(target=_viewer, args=(url, ready, window, out), daemon=True)
            for _ in range(viewers)
        ]
        for p in procs:
            p.start()
        for _ in procs:
            ready.get(timeout=120)
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        post(conn, f"/api/sessions/{sid}/play", json.dumps({"fps": fps}).encode())
        t0 = time.monotonic() + 1.0  # let it settle
        t1 = t0 + seconds
        for _ in procs:
            window.put((t0, t1))
        time.sleep(max(0.0, t0 - time.monotonic()))
        proc = psutil.Process(pid)
        tick0 = session_tick(port, sid)
        c0 = sum(proc.cpu_times()[:2])
        time.sleep(max(0.0, t1 - time.monotonic()))
        c1 = sum(proc.cpu_times()[:2])
        tick1 = session_tick(port, sid)
        per_viewer = [out.get(timeout=60) for _ in procs]
        conn.close()  # idle longer than the keep-alive timeout: use a fresh connection
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
        post(conn, f"/api/sessions/{sid}/pause", b"")
        for p in procs:
            p.join(timeout=10)
        rows.append(
            (
                viewers,
                (tick1 - tick0) / seconds,
                min(per_viewer),
                statistics.median(per_viewer),
                min(per_viewer) / fps,
                100 * (c1 - c0) / seconds,
            )
        )
        conn.request("DELETE", f"/api/sessions/{sid}")
        conn.getresponse().read()
        conn.close()
    return rows


def bench_memory(port: int, pid: int, n: int) -> float:
    proc = psutil.Process(pid)
    free = np.ones((1024, 1024), dtype=bool)
    # one session first so that one-off costs (imports, compiled kernels) are not counted
    first = create_session(port, free, (512, 512))
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    post(conn, f"/api/sessions/{first}/step", b'{"ticks": 2}')
    time.sleep(0.5)
    before = proc.memory_info().rss
    for _ in range(n):
        sid = create_session(port, free, (512, 512))
        post(conn, f"/api/sessions/{sid}/step", b'{"ticks": 2}')
    time.sleep(0.5)
    after = proc.memory_info().rss
    conn.close()
    return (after - before) / n / 2**20


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer requests, shorter runs")
    args = parser.parse_args(argv)
    n_requests = 48 if args.quick else 320
    seconds = 2.0 if args.quick else 5.0
    with tempfile.TemporaryDirectory() as data, live_server(data) as (proc, port):
        print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
        print("\n/api/plan on a 256x256 map (20 % random obstacles, corner to corner)")
        print(f"{'what':34} {'p50 [ms]':>9} {'p99 [ms]':>9} {'p50 / peer':>11}")
        for name, _, p50, p99, ratio in bench_plan(port, n_requests):
            print(f"{name:34} {p50:9.2f} {p99:9.2f} {ratio:11.2f}")
        print("\n512x512 session played at fps=60 over websockets")
        print(
            f"{'viewers':>7} {'ticks/s':>8} {'min fps':>8} {'median fps':>11} "
            f"{'min/60':>7} {'server CPU [% of a core]':>25}"
        )
        for viewers, tps, lo, med, ratio, cpu in bench_stream(port, proc.pid, seconds):
            print(f"{viewers:7d} {tps:8.1f} {lo:8.1f} {med:11.1f} {ratio:7.2f} {cpu:25.0f}")
        mib = bench_memory(port, proc.pid, 2 if args.quick else 4)
        print(
            f"\nmemory per 1024x1024 session (RSS growth / session): {mib:.1f} MiB "
            f"({mib * 2**20 / 1024**2:.0f} bytes per cell)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
