"""Does the server stay responsive under heavy requests? ``/api/health`` latency per load.

Run: ``.venv/bin/python -m benchmarks.bench_health [--seconds 8] [--quick]``

Starts a real ``neurofield serve`` (scene off) and, while each load below runs, asks
``GET /api/health`` 50 times a second on a fixed schedule (open loop: a late answer also
delays the probes queued behind it, and each probe's latency counts from when it was due,
so a stalled event loop cannot hide). The peer is the same probe on the idle server,
measured in the same run. Loads (issue 10, item 7):

- ``import``: ``POST /api/maps/{name}/import`` of a 4096 x 4096 PNG (30 % obstacles), again
  and again;
- ``paint``: ``POST /paint`` of 1 M cells on a 2048 x 2048 session;
- ``lta json`` / ``lta base64``: ``GET /lta`` of a 4096 x 4096 session, both encodings;
- ``session``: 8 clients reading a 4096 x 4096 session (``GET /api/sessions/{id}``, 16.8 MB
  of text rows each) as fast as they can;
- ``long step``: a 512 x 512 session stepping 100000 ticks on the literal Eq. 4-5 loop
  while 50 clients read it (``GET /api/sessions/{id}``) as fast as they can;
- issue 25's: ``/api/plan`` 4096 x 4096 with ``include_lta`` as JSON, a 4096 x 4096
  session's ``/path`` with its LTA, ``/api/plan/many`` with MAXNET (1024 starts on
  256 x 256), ``/api/plan`` with MAXNET on 2048 x 2048, the field engine with
  ``selection_bits: -64`` and replans (256 x 256).

Target: health p99 < 100 ms during every load.
"""

from __future__ import annotations

import argparse
import http.client
import io
import itertools
import json
import multiprocessing as mp
import os
import sys
import tempfile
import threading
import time

import numpy as np
from PIL import Image

from benchmarks._live import create_session, live_server, request

PROBES_PER_SECOND = 50
PROBERS = 8
TARGET_P99_MS = 100.0


class Prober:
    """``GET /api/health`` on a fixed schedule from a few threads; latencies in ms.

    :func:`probe` runs it in a process of its own, so that the load generator's threads
    (this process) do not delay the probes on this side of the socket.
    """

    def __init__(self, port: int, seconds: float) -> None:
        self.port, self.seconds = port, seconds
        self.latencies: list[float] = []
        self.failures = 0
        self._lock = threading.Lock()

    def run(self) -> None:
        t0 = time.monotonic() + 0.05
        slots = itertools.count()
        end = t0 + self.seconds

        def worker() -> None:
            conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
            while True:
                due = t0 + next(slots) / PROBES_PER_SECOND
                if due >= end:
                    break
                time.sleep(max(0.0, due - time.monotonic()))
                try:
                    conn.request("GET", "/api/health")
                    r = conn.getresponse()
                    r.read()
                    ok = r.status == 200
                except OSError:
                    ok = False
                    conn.close()
                    conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
                with self._lock:
                    if ok:
                        self.latencies.append((time.monotonic() - due) * 1e3)
                    else:
                        self.failures += 1
            conn.close()

        threads = [threading.Thread(target=worker) for _ in range(PROBERS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()


def _probe_process(port: int, seconds: float, out) -> None:
    prober = Prober(port, seconds)
    prober.run()
    out.put((prober.latencies, prober.failures))


def probe(port: int, seconds: float) -> Prober:
    """A :class:`Prober` run in its own process; its results."""
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    proc = ctx.Process(target=_probe_process, args=(port, seconds, out), daemon=True)
    proc.start()
    result = Prober(port, seconds)
    result.latencies, result.failures = out.get(timeout=seconds + 120)
    proc.join(timeout=30)
    return result


def repeat(stop: threading.Event, fn) -> int:
    """Call ``fn()`` until ``stop``; how many calls finished."""
    done = 0
    while not stop.is_set():
        fn()
        done += 1
    return done


def png_4096() -> bytes:
    rng = np.random.default_rng(0)
    pixels = np.where(rng.random((4096, 4096)) < 0.3, 0, 255).astype(np.uint8)
    buf = io.BytesIO()
    Image.fromarray(pixels).save(buf, format="PNG")
    return buf.getvalue()


def multipart(fields: dict[str, str], filename: str, data: bytes) -> tuple[bytes, str]:
    boundary = "neurofieldbench"
    parts = [
        f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'.encode()
        for k, v in fields.items()
    ]
    parts.append(
        f'--{boundary}\r\nContent-Disposition: form-data; name="files"; filename="{filename}"'
        "\r\nContent-Type: image/png\r\n\r\n".encode()
        + data
        + b"\r\n"
    )
    return b"".join(
        parts
    ) + f"--{boundary}--\r\n".encode(), f"multipart/form-data; boundary={boundary}"


def stream_get(port: int, path: str) -> int:
    """GET ``path``, reading (not parsing) the answer; its size in bytes."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
    conn.request("GET", path)
    r = conn.getresponse()
    size = 0
    while chunk := r.read(1 << 20):
        size += len(chunk)
    conn.close()
    assert r.status == 200, r.status
    return size


def loads(port: int) -> dict:
    """name -> (setup() -> work(stop) -> ops) for each load."""

    def import_png():
        body, ctype = multipart({"overwrite": "true"}, "big.png", png_4096())

        def work(stop):
            def once():
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
                conn.request(
                    "POST", "/api/maps/big/import", body=body, headers={"content-type": ctype}
                )
                r = conn.getresponse()
                r.read()
                conn.close()
                assert r.status == 201, r.status

            return repeat(stop, once)

        return work

    def paint():
        sid = create_session(port, np.ones((2048, 2048), dtype=bool), (1024, 1024))
        cells = np.random.default_rng(1).integers(0, 2048, size=(1_000_000, 2))
        cells = cells[(cells != 1024).any(axis=1)]
        body = json.dumps({"cells": cells.tolist(), "obstacle": True}).encode()

        def work(stop):
            def once():
                status, raw = request(port, "POST", f"/api/sessions/{sid}/paint", body)
                assert status == 200, raw[:200]

            return repeat(stop, once)

        return work

    def lta(encoding: str):
        def setup():
            sid = create_session(port, np.ones((4096, 4096), dtype=bool), (2048, 2048))
            request(port, "POST", f"/api/sessions/{sid}/step", b'{"ticks": 100}')
            return lambda stop: repeat(
                stop, lambda: stream_get(port, f"/api/sessions/{sid}/lta?encoding={encoding}")
            )

        return setup

    def session_rows():
        sid = create_session(port, np.ones((4096, 4096), dtype=bool), (2048, 2048))

        def work(stop):
            counts = [0] * 8

            def reader(k):
                while not stop.is_set():
                    stream_get(port, f"/api/sessions/{sid}")  # 16.8 MB of text rows
                    counts[k] += 1

            readers = [threading.Thread(target=reader, args=(k,)) for k in range(8)]
            for t in readers:
                t.start()
            for t in readers:
                t.join()
            return sum(counts)

        return work

    def long_step():
        noisy = {"noise": {"sta_bits": 40, "seed": 1}}  # the literal Eq. 4-5 loop
        sid = create_session(port, np.ones((512, 512), dtype=bool), (256, 256), params=noisy)

        def work(stop):
            step = threading.Thread(
                target=request,
                args=(port, "POST", f"/api/sessions/{sid}/step", b'{"ticks": 100000}'),
            )
            step.start()
            counts = [0] * 50

            def reader(k):
                while not stop.is_set():
                    status, _ = request(port, "GET", f"/api/sessions/{sid}")
                    counts[k] += status == 200

            readers = [threading.Thread(target=reader, args=(k,)) for k in range(50)]
            for t in readers:
                t.start()
            stop.wait()
            for t in readers:
                t.join()
            request(port, "DELETE", f"/api/sessions/{sid}")  # stops the step
            step.join()
            return sum(counts)

        return work

    def post_again(path: str, body: dict):
        """``POST path`` with ``body`` again and again (one connection each)."""
        raw = json.dumps(body).encode()

        def setup():
            def once():
                status, out = request(port, "POST", path, raw)
                assert status == 200, out[:200]

            return lambda stop: repeat(stop, once)

        return setup

    def free_rows(side: int) -> dict:
        return {"rows": ["." * side] * side}

    def session_path_lta():
        sid = create_session(port, np.ones((4096, 4096), dtype=bool), (2048, 2048), (0, 0))
        return post_again(f"/api/sessions/{sid}/path", {"include_lta": True})()

    rng = np.random.default_rng(2)
    starts_1024 = rng.integers(0, 256, size=(1024, 2)).tolist()
    return {
        # issue 25's stalls: big JSON encodes and maxnet's Python loop
        "plan 4096² lta json": post_again(
            "/api/plan",
            {"grid": free_rows(4096), "start": [0, 0], "goal": [4095, 4095], "include_lta": True},
        ),
        "session /path 4096² lta": session_path_lta,
        "plan/many maxnet 1024": post_again(
            "/api/plan/many",
            {
                "grid": free_rows(256),
                "starts": starts_1024,
                "goal": [128, 128],
                "selection": "maxnet",
            },
        ),
        "plan maxnet 2048²": post_again(
            "/api/plan",
            {"grid": free_rows(2048), "start": [0, 0], "goal": [2047, 2047], "selection": "maxnet"},
        ),
        "plan field -64 bits replan": post_again(
            "/api/plan",
            {
                "grid": free_rows(256),
                "start": [0, 0],
                "goal": [255, 255],
                "engine": "field",
                "noise": {"selection_bits": -64, "seed": 1},
                "replan": True,
            },
        ),
        "import 4096² PNG": import_png,
        "paint 1 M cells (2048²)": paint,
        "GET /lta 4096² json": lta("json"),
        "GET /lta 4096² base64": lta("base64"),
        "GET session 4096² x8": session_rows,
        "long step + 50 readers": long_step,
    }


def measure(port: int, seconds: float, work=None) -> tuple[Prober, int]:
    stop = threading.Event()
    ops = [0]
    loader = None
    if work is not None:
        loader = threading.Thread(target=lambda: ops.__setitem__(0, work(stop)))
        loader.start()
        time.sleep(0.5)  # the load is under way before the probes start
    prober = probe(port, seconds)
    stop.set()
    if loader is not None:
        loader.join()
    return prober, ops[0]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=8.0, help="probing time per load")
    parser.add_argument("--quick", action="store_true", help="4 s per load")
    parser.add_argument("--only", help="comma list of load names to run (substring match)")
    args = parser.parse_args(argv)
    seconds = 4.0 if args.quick else args.seconds
    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    print(f"health probes: {PROBES_PER_SECOND}/s on a fixed schedule for {seconds:g} s per load")
    header = (
        f"{'load':28} {'ops':>5} {'probes':>7} {'p50 [ms]':>9} {'p99 [ms]':>9} "
        f"{'max [ms]':>9} {'p99/idle':>9}  p99 < 100 ms"
    )
    with tempfile.TemporaryDirectory() as data, live_server(data) as (_, port):
        idle, _ = measure(port, seconds)
        idle_p99 = float(np.percentile(idle.latencies, 99))
        print(header)
        print("-" * len(header))
        rows = [("idle (peer)", idle, 0)]
        chosen = loads(port)
        if args.only:
            keys = [k.strip() for k in args.only.split(",")]
            chosen = {n: f for n, f in chosen.items() if any(k in n for k in keys)}
        met = True
        for name, setup in chosen.items():
            prober, ops = measure(port, seconds, setup())
            rows.append((name, prober, ops))
        for name, prober, ops in rows:
            lat = np.asarray(prober.latencies)
            p50, p99, worst = np.percentile(lat, 50), np.percentile(lat, 99), lat.max()
            ok = p99 < TARGET_P99_MS and prober.failures == 0
            met &= ok
            fails = f" ({prober.failures} failed)" if prober.failures else ""
            print(
                f"{name:28} {ops:5d} {lat.size:7d} {p50:9.1f} {p99:9.1f} {worst:9.1f} "
                f"{p99 / idle_p99:9.1f}  {'yes' if ok else 'NO'}{fails}"
            )
    print("target met for every load" if met else "TARGET MISSED")
    return 0 if met else 1


if __name__ == "__main__":
    sys.exit(main())
