"""A real ``neurofield serve`` for the service benchmarks, and small HTTP helpers."""

from __future__ import annotations

import http.client
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from neurofield.core.maps import format_rows

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def live_server(data_dir: str, root: Path = ROOT, *, viser_port: int | None = None, **env: str):
    """``(process, port)`` of a server (no demo; the 3-D scene on ``viser_port``, off when
    None) until the block ends, once its start-up warm-up is complete; ``root`` runs the
    code of another checkout (e.g. an older commit's, for before/after figures)."""
    port = free_port()
    environ = dict(
        os.environ,
        NEUROFIELD_DATA_DIR=data_dir,
        NEUROFIELD_SCENE="false" if viser_port is None else "true",
        NEUROFIELD_DEMO="false",
        PYTHONUNBUFFERED="1",
        **env,
    )
    if Path(root) != ROOT:
        environ["PYTHONPATH"] = str(root)
    cmd = [sys.executable, "-m", "neurofield.cli", "serve", "--port", str(port)]
    if viser_port is not None:
        cmd += ["--viser-port", str(viser_port)]
    proc = subprocess.Popen(
        [*cmd, "--log-level", "warning"],
        cwd=root,
        env=environ,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        # 503 while the kernels compile (minutes from a cold numba cache on a busy machine)
        deadline = time.monotonic() + 900
        while True:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/health", timeout=1) as r:
                    health = json.loads(r.read())
                # steady state: the kernels that compile in the background after health
                # answers (warm_up "more", "field") would otherwise share the timed runs' CPU
                if all(v is not None for v in health.get("warm_up", {}).values()):
                    break
            except OSError:
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("server did not start") from None
            time.sleep(0.1)
        yield proc, port
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


def request(
    port: int, method: str, path: str, body: bytes | None = None, *, timeout: float = 300.0
):
    """``(status, body bytes)`` of one request on its own connection."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        headers = {"content-type": "application/json"} if body is not None else {}
        conn.request(method, path, body=body, headers=headers)
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()


def create_session(port: int, free: np.ndarray, goal, start=None, params=None) -> str:
    body = {"grid": {"rows": format_rows(free)}, "goal": list(goal)}
    if start is not None:
        body["start"] = list(start)
    if params is not None:
        body["params"] = params
    status, raw = request(port, "POST", "/api/sessions", json.dumps(body).encode())
    assert status == 201, raw[:200]
    return json.loads(raw)["id"]


def rss_mib(pid: int) -> float:
    """Resident memory of a process [MiB] (Linux /proc)."""
    with open(f"/proc/{pid}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError(f"no VmRSS for process {pid}")
