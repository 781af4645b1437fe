"""Slow and silent clients against a real server (issue 10, item 10): half-sent bodies and
headers time out, the connection limit answers 503, stalled viewers are dropped."""

from __future__ import annotations

import base64
import contextlib
import json
import os
import socket
import time
import urllib.request

import numpy as np
import pytest
from neurofield.core.maps import format_rows

pytestmark = pytest.mark.slow

FAST = {
    "NEUROFIELD_BODY_IDLE_SECONDS": "1",
    "NEUROFIELD_BODY_TIMEOUT_SECONDS": "3",
    "NEUROFIELD_HEADER_TIMEOUT_SECONDS": "1",
    "NEUROFIELD_KEEP_ALIVE_SECONDS": "1",
}


def connect(server) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", server.port), timeout=10)
    return sock


def read_all(sock: socket.socket, timeout: float = 10.0) -> bytes:
    """Everything the server sends until it closes the connection."""
    sock.settimeout(timeout)
    out = b""
    while chunk := sock.recv(65536):
        out += chunk
    return out


def half_sent_body(server, sent: bytes = b'{"grid": ') -> socket.socket:
    sock = connect(server)
    sock.sendall(
        b"POST /api/plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        b"Content-Length: 1000\r\n\r\n" + sent
    )
    return sock


def health(server) -> int:
    with urllib.request.urlopen(f"{server.url}/api/health", timeout=10) as r:
        assert "server" not in {k.lower() for k in r.headers}  # no "server: uvicorn"
        return r.status


def test_half_sent_bodies_get_408_and_their_connections_are_closed(server_factory):
    server = server_factory(extra_env=FAST)
    socks = [half_sent_body(server) for _ in range(50)]
    answers = [read_all(s) for s in socks]  # closed by the server (read_all's timeout: 10 s)
    for s in socks:
        s.close()
    assert all(a.startswith(b"HTTP/1.1 408 ") for a in answers), answers[0][:200]
    assert answers[0].endswith(b'{"detail": "body: no data for 1 s"}')
    # a body that trickles in, a byte at a time, still ends at the total limit
    sock = half_sent_body(server, b"")
    t0 = time.monotonic()
    answer = b""
    sock.settimeout(0.5)
    while time.monotonic() - t0 < 10:
        try:
            sock.sendall(b" ")
            answer += sock.recv(65536)
        except (TimeoutError, BlockingIOError):
            continue
        except OSError:
            break
        if answer:
            break
    with contextlib.suppress(OSError):  # the head and the body may come in separate segments
        answer += read_all(sock, timeout=5)
    sock.close()
    assert answer.startswith(b"HTTP/1.1 408 "), answer[:200]
    assert b"body: not complete after 3 s" in answer
    assert time.monotonic() - t0 > 2.5  # the total limit (3 s), not the 1 s idle one
    assert health(server) == 200


def test_silent_and_half_sent_headers_are_closed_and_idle_keep_alive_too(server_factory):
    server = server_factory(extra_env=FAST)
    silent = connect(server)
    half = connect(server)
    half.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0")
    kept = connect(server)
    kept.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    # each closed by the server (read_all fails after 10 s of silence otherwise)
    assert read_all(silent) == b"" and read_all(half) == b""
    assert read_all(kept).startswith(b"HTTP/1.1 200 ")  # answered, then closed when idle
    for s in (silent, half, kept):
        s.close()


def test_the_connection_limit_answers_503_and_frees_up_when_the_slow_ones_go(server_factory):
    server = server_factory(extra_env={**FAST, "NEUROFIELD_LIMIT_CONCURRENCY": "8"})
    socks = [half_sent_body(server) for _ in range(8)]
    time.sleep(0.2)
    sock = connect(server)
    sock.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n")
    assert read_all(sock).startswith(b"HTTP/1.1 503 ")
    sock.close()
    for s in socks:
        read_all(s)
        s.close()
    assert health(server) == 200


def upgrade(server, path: str) -> socket.socket:
    """A websocket client that completes the handshake and then never reads again."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect(("127.0.0.1", server.port))
    key = base64.b64encode(os.urandom(16)).decode()
    request = (
        f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
        f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
    )
    sock.sendall(request.encode())
    assert sock.recv(12) == b"HTTP/1.1 101"
    return sock


def api(server, method: str, path: str, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(
        f"{server.url}{path}",
        data=data,
        method=method,
        headers={"content-type": "application/json"},
    )
    with urllib.request.urlopen(req, timeout=30) as r:
        return json.loads(r.read() or b"null")


def test_a_viewer_that_never_reads_is_dropped_and_no_longer_blocks_eviction(server_factory):
    server = server_factory(
        extra_env={
            "NEUROFIELD_VIEWER_STALL_SECONDS": "1",
            "NEUROFIELD_SESSION_TTL_SECONDS": "3",
            "NEUROFIELD_EVICTION_INTERVAL_SECONDS": "0.5",
        }
    )
    free = np.ones((1024, 1024), dtype=bool)
    sid = api(
        server, "POST", "/api/sessions", {"grid": {"rows": format_rows(free)}, "goal": [512, 512]}
    )["id"]
    sock = upgrade(server, f"/api/sessions/{sid}/stream")

    def viewers() -> int | None:
        listed = {s["id"]: s for s in api(server, "GET", "/api/sessions")}  # does not touch
        return listed[sid]["viewers"] if sid in listed else None

    try:
        deadline = time.monotonic() + 10  # the 101 comes before the viewer is attached
        while viewers() != 1:
            assert time.monotonic() < deadline, "the viewer was never attached"
            time.sleep(0.05)
        api(server, "POST", f"/api/sessions/{sid}/play", {"fps": 120})  # 128 KiB frames
        deadline = time.monotonic() + 20
        while viewers() == 1:
            assert time.monotonic() < deadline, "the stalled viewer was never dropped"
            time.sleep(0.2)
        while viewers() is not None:
            assert time.monotonic() < deadline, "the session was never evicted"
            time.sleep(0.2)
    finally:
        sock.close()
