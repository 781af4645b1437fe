"""The first plan after ``neurofield serve`` starts, from a cold and a warm numba cache.

Run: ``.venv/bin/python -m benchmarks.bench_cold_start [--runs 3] [--before DIR]``

Each run points ``NUMBA_CACHE_DIR`` at a fresh empty directory (a cold cache: every kernel
compiles, as on a fresh install or after an upgrade), starts ``neurofield serve`` as a user
does (the demo session and the 3-D scene on, free ports) and measures

* ``health``: seconds from the process start until ``/api/health`` answers 200;
* ``first plan``: seconds of the first ``POST /api/plan`` (256 x 256, 20 % obstacles,
  corner to corner, no LTA: engine astar) sent the moment health answered;
* ``first session``: seconds to create a 256 x 256 session and step it 50 ticks;
* ``next plan``: the same plan again (the steady state, for scale).

then starts the server again on the same, now warm, cache and measures the same.  The
target: the first plan after health answers within 1 s from a cold cache.  ``--before
DIR`` runs another checkout's server (e.g. one without the start-up warm-up) the same way,
alternating with ours.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
from neurofield.core.maps import format_rows

from benchmarks._live import free_port, request
from neurofield import core

ROOT = Path(__file__).resolve().parents[1]
SIZE = 256


def _body(seed: int) -> bytes:
    free = core.random_map((SIZE, SIZE), 0.2, seed=seed, keep_free=[(0, 0), (SIZE - 1,) * 2])
    grid = {"rows": format_rows(free)}
    return json.dumps({"grid": grid, "start": [0, 0], "goal": [SIZE - 1, SIZE - 1]}).encode()


def _timed(port: int, method: str, path: str, body: bytes | None) -> tuple[float, bytes]:
    t = time.perf_counter()
    status, raw = request(port, method, path, body)
    assert status in (200, 201), (path, status, raw[:300])
    return time.perf_counter() - t, raw


def one_start(root: Path, cache_dir: str, seed: int) -> dict:
    """Start a server on ``root``'s code with numba's cache in ``cache_dir``; timings [s]."""
    port = free_port()
    env = dict(
        os.environ,
        NUMBA_CACHE_DIR=cache_dir,
        PYTHONUNBUFFERED="1",
        NEUROFIELD_DATA_DIR=tempfile.mkdtemp(prefix="nf-cold-"),
    )
    if root != ROOT:
        env["PYTHONPATH"] = str(root)
    cmd = [sys.executable, "-m", "neurofield.cli", "serve", "--port", str(port)]
    cmd += ["--viser-port", str(free_port()), "--log-level", "warning"]
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        while True:
            if proc.poll() is not None:
                raise RuntimeError(f"server in {root} exited with {proc.returncode}")
            if time.perf_counter() - t0 > 600:
                raise RuntimeError("no health answer within 600 s")
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/health", timeout=5):
                    break
            except (urllib.error.HTTPError, OSError):  # 503 while warming, or not up yet
                time.sleep(0.05)
        out = {"health": time.perf_counter() - t0}
        body = _body(seed)
        out["first plan"], raw = _timed(port, "POST", "/api/plan", body)
        out["engine"] = json.loads(raw)["engine"]
        free = core.random_map((SIZE, SIZE), 0.2, seed=seed + 1, keep_free=[(0, 0)])
        t = time.perf_counter()
        _, raw = _timed(
            port,
            "POST",
            "/api/sessions",
            json.dumps({"grid": {"rows": format_rows(free)}, "goal": [0, 0]}).encode(),
        )
        sid = json.loads(raw)["id"]
        _timed(port, "POST", f"/api/sessions/{sid}/step", json.dumps({"ticks": 50}).encode())
        out["first session"] = time.perf_counter() - t
        out["next plan"], _ = _timed(port, "POST", "/api/plan", _body(seed + 2))
        return out
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--before", type=Path, default=None, help="another checkout's root")
    args = parser.parse_args(argv)
    servers = [("after", ROOT)]
    if args.before is not None:
        servers.insert(0, ("before", args.before.resolve()))
    print(f"cpu count {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    cols = ("health", "first plan", "first session", "next plan")
    head = f"{'run':>3} {'server':7} {'cache':5} " + " ".join(f"{c + ' [s]':>17}" for c in cols)
    print(head)
    print("-" * len(head))
    rows = {}
    for run in range(args.runs):
        for name, root in servers:
            with tempfile.TemporaryDirectory(prefix="nf-numba-") as cache:
                for state in ("cold", "warm"):
                    r = one_start(root, cache, seed=run)
                    rows.setdefault((name, state), []).append(r)
                    print(
                        f"{run + 1:>3} {name:7} {state:5} "
                        + " ".join(f"{r[c]:17.3f}" for c in cols)
                        + f"  (engine {r['engine']}, load {os.getloadavg()[0]:.1f})",
                        flush=True,
                    )
    print(f"\nmedian of {args.runs} runs; first plan < 1 s after health from a cold cache:")
    for (name, state), rs in rows.items():
        med = {c: float(np.median([r[c] for r in rs])) for c in cols}
        ok = sum(r["first plan"] < 1.0 for r in rs)
        print(
            f"{name:7} {state:5} "
            + " ".join(f"{c} {med[c]:.2f}" for c in cols)
            + f"  first plan < 1 s in {ok} of {len(rs)}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
