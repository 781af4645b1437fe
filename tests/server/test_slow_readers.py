"""Readers of a big LTA that stop reading (issue 25): what their answers held is freed when
they close, or when the send timeout cuts them off, at once (by reference counting, not a
later garbage collection); readers of one state share one snapshot. A real uvicorn in this
process, so the test can see the session's snapshot itself."""

from __future__ import annotations

import gc
import json
import socket
import threading
import time
import urllib.request

import numpy as np
import pytest
import uvicorn
from neurofield.server.app import create_app
from neurofield.server.sessions import SessionManager
from serversupport import app_settings

from tests.conftest import free_port

SIDE = 1024  # ~5 MB of JSON: far more than the socket buffers take


@pytest.fixture
def served(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data", scene=False, demo=False, send_timeout_seconds=2.0
    )
    app = create_app(settings)
    port = free_port()
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_level="error"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    for _ in range(1200):
        if server.started:
            break
        time.sleep(0.05)
    yield app, f"http://127.0.0.1:{port}", port
    server.should_exit = True
    thread.join(60)


def post(url: str, body: dict) -> dict:
    req = urllib.request.Request(
        url, data=json.dumps(body).encode(), headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(req, timeout=120) as r:
        return json.load(r)


def slow_reader(port: int, path: str) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect(("127.0.0.1", port))
    sock.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
    return sock


def snapshot_of(app, sid: str):
    shared = app.state.sessions.get(sid)._running._lta_shared
    return None if shared is None else shared[1]()


def wait_until(condition, what: str, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"never: {what}")


def new_session(url: str) -> str:
    rows = ["." * SIDE] * SIDE
    sid = post(f"{url}/api/sessions", {"grid": {"rows": rows}, "goal": [SIDE // 2, SIDE // 2]})
    post(f"{url}/api/sessions/{sid['id']}/step", {"ticks": 20})
    return sid["id"]


def test_a_closed_slow_reader_frees_its_lta_at_once(served):
    app, url, port = served
    sid = new_session(url)
    gc.disable()  # only reference counting may free it: no collection hides a cycle
    try:
        readers = [slow_reader(port, f"/api/sessions/{sid}/lta") for _ in range(3)]
        wait_until(lambda: snapshot_of(app, sid) is not None, "the answers started")
        for sock in readers:
            sock.close()
        wait_until(lambda: snapshot_of(app, sid) is None, "the snapshot freed after close")
    finally:
        gc.enable()


def test_a_reader_that_never_reads_is_cut_off_and_its_lta_freed(served):
    app, url, port = served
    sid = new_session(url)
    sock = slow_reader(port, f"/api/sessions/{sid}/lta?encoding=base64")
    gc.disable()
    try:
        wait_until(lambda: snapshot_of(app, sid) is not None, "the answer started")
        # the socket stays open and unread: the send timeout (2 s) lets go of it
        wait_until(lambda: snapshot_of(app, sid) is None, "the snapshot freed by the timeout")
        sock.settimeout(60)
        received = b""
        while chunk := sock.recv(1 << 16):  # what was sent, then the server's close
            received += chunk
    finally:
        gc.enable()
        sock.close()
    assert received.startswith(b"HTTP/1.1 200")
    assert len(received) < 4 * SIDE * SIDE  # cut short: the whole answer is ~5.6 MB


def test_readers_of_one_state_share_one_read_only_snapshot():
    manager = SessionManager(max_cells=64 * 64)
    session = manager.create(np.ones((16, 16), dtype=bool), goal=(8, 8))
    session.step(3)
    tick, first = session.lta_at()
    again = session.lta_at()[1]
    assert tick == 3 and again is first and not first.flags.writeable
    np.testing.assert_array_equal(first, session.lta)
    session.paint([[0, 0]])  # the field follows an edit: another state, another snapshot
    assert session.lta_at()[1] is not first
    session.step(1)
    later = session.lta_at()
    assert later[0] == 4 and later[1] is not first
    np.testing.assert_array_equal(later[1], session.lta)
    manager.close()
