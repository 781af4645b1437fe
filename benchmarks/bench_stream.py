"""Big sessions streamed to many viewers: delivered fps and bytes per frame.

Run: ``.venv/bin/python -m benchmarks.bench_stream [--size 2048] [--viewers 10] [--fps 30]
[--seconds 5] [--before DIR]``

Starts a real ``neurofield serve`` (scene off, no demo), opens a ``size`` x ``size``
session (20 % random obstacles, the goal in the middle), attaches ``viewers`` websocket
viewers, each in a process of its own, plays it at ``fps`` and measures over ``seconds``
(after a one-second settle): the ticks per second the session made, the frames per second
each viewer received (min and median), the bytes per frame on the wire, and the server's
CPU.  Once with full frames (STA1, what old clients get) and once with ``?frames=delta``
(STD1 deltas from the frame two ticks back), each on a fresh session from tick 0.
``--before DIR`` runs the full-frame case on another checkout's server too (e.g. one that
built each frame from the whole grid).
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
import time
from pathlib import Path

import psutil
from websockets.sync.client import connect

from benchmarks._live import create_session, live_server
from neurofield import core

ROOT = Path(__file__).resolve().parents[1]


def _viewer(url: str, ready, window, out) -> None:
    """One viewer: frames and bytes received inside ``window``."""
    with connect(url, max_size=None) as ws:
        ready.put(True)
        t0, t1 = window.get()
        n = size = 0
        while time.monotonic() < t1:
            try:
                msg = ws.recv(timeout=1)
            except TimeoutError:
                continue
            if isinstance(msg, bytes) and t0 <= time.monotonic() < t1:
                n += 1
                size += len(msg)
    out.put((n / (t1 - t0), size / max(n, 1)))


def _post(port: int, path: str, body: bytes) -> dict:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
    try:
        conn.request("POST", path, body=body, headers={"content-type": "application/json"})
        r = conn.getresponse()
        return json.loads(r.read() or b"{}")
    finally:
        conn.close()


def _tick(port: int, sid: str) -> int:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    try:
        conn.request("GET", f"/api/sessions/{sid}")
        return json.loads(conn.getresponse().read())["tick"]
    finally:
        conn.close()


def run(port: int, pid: int, args, frames: str) -> dict:
    ctx = mp.get_context("spawn")
    free = core.random_map((args.size, args.size), 0.2, seed=1, keep_free=[(args.size // 2,) * 2])
    sid = create_session(port, free, (args.size // 2,) * 2)
    query = "" if frames == "full" else "?frames=delta"
    url = f"ws://127.0.0.1:{port}/api/sessions/{sid}/stream{query}"
    ready, window, out = ctx.Queue(), ctx.Queue(), ctx.Queue()
    procs = [
        ctx.Process(target=_viewer, args=(url, ready, window, out), daemon=True)
        for _ in range(args.viewers)
    ]
    for p in procs:
        p.start()
    for _ in procs:
        ready.get(timeout=300)
    _post(port, f"/api/sessions/{sid}/play", json.dumps({"fps": args.fps}).encode())
    t0 = time.monotonic() + 1.0
    t1 = t0 + args.seconds
    for _ in procs:
        window.put((t0, t1))
    time.sleep(max(0.0, t0 - time.monotonic()))
    proc = psutil.Process(pid)
    tick0, c0 = _tick(port, sid), sum(proc.cpu_times()[:2])
    time.sleep(max(0.0, t1 - time.monotonic()))
    c1, tick1 = sum(proc.cpu_times()[:2]), _tick(port, sid)
    got = [out.get(timeout=120) for _ in procs]
    _post(port, f"/api/sessions/{sid}/pause", b"")
    for p in procs:
        p.join(timeout=20)
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    conn.request("DELETE", f"/api/sessions/{sid}")
    conn.getresponse().read()
    conn.close()
    fps = [g[0] for g in got]
    return {
        "ticks/s": (tick1 - tick0) / args.seconds,
        "min fps": min(fps),
        "median fps": statistics.median(fps),
        "bytes/frame": statistics.median(g[1] for g in got),
        "cpu": 100 * (c1 - c0) / args.seconds,
        "ticks": (tick0, tick1),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2048)
    parser.add_argument("--viewers", type=int, default=10)
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--seconds", type=float, default=5.0)
    parser.add_argument("--before", type=Path, default=None, help="another checkout's root")
    args = parser.parse_args(argv)
    cases = [("after", ROOT, "full"), ("after", ROOT, "delta")]
    if args.before is not None:
        cases.insert(0, ("before", args.before.resolve(), "full"))
    print(
        f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}; "
        f"{args.size}x{args.size} session at fps={args.fps:g} to {args.viewers} viewers, "
        f"{args.seconds:g} s"
    )
    head = (
        f"{'server':7} {'frames':6} {'ticks/s':>8} {'min fps':>8} {'median fps':>11} "
        f"{'bytes/frame':>12} {'server CPU [% core]':>20} {'ticks':>12}"
    )
    print(head)
    print("-" * len(head))
    for name, root, frames in cases:
        with tempfile.TemporaryDirectory() as data, live_server(data, root=root) as (proc, port):
            r = run(port, proc.pid, args, frames)
        print(
            f"{name:7} {frames:6} {r['ticks/s']:8.1f} {r['min fps']:8.1f} "
            f"{r['median fps']:11.1f} {r['bytes/frame']:12.0f} {r['cpu']:20.0f} "
            f"{'{}-{}'.format(*r['ticks']):>12}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
