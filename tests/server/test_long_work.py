"""Long runs on a real server (issue 10, item 6): reads never wait behind them, and DELETE,
reset or the client leaving stop them within a second."""

from __future__ import annotations

import http.client
import json
import socket
import threading
import time

import numpy as np
import pytest
from neurofield.core.maps import format_rows

pytestmark = pytest.mark.slow


def call(server, method, path, body=None, timeout=60.0):
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=timeout)
    try:
        data = None if body is None else json.dumps(body)
        conn.request(method, path, body=data, headers={"content-type": "application/json"})
        r = conn.getresponse()
        raw = r.read()
        return r.status, (json.loads(raw) if raw else None)
    finally:
        conn.close()


def walled_session(server) -> str:
    """A 384² session whose start is walled in, with STA noise (40 bits: numerically the
    clean field) so it runs the literal Eq. 4-5 loop: a run never ends by itself."""
    free = np.ones((384, 384), dtype=bool)
    free[0:3, 0:3] = False
    free[1, 1] = True
    body = {
        "grid": {"rows": format_rows(free)},
        "start": [1, 1],
        "goal": [300, 300],
        "params": {"noise": {"sta_bits": 40, "seed": 1}},
    }
    status, out = call(server, "POST", "/api/sessions", body)
    assert status == 201, out
    return out["id"]


class Background:
    """An HTTP request running in a thread: its answer and when it came."""

    def __init__(self, server, method, path, body=None):
        self.answer = None
        self.at = None
        self.thread = threading.Thread(target=self._go, args=(server, method, path, body))
        self.thread.start()

    def _go(self, server, method, path, body):
        self.answer = call(server, method, path, body, timeout=120)
        self.at = time.monotonic()


def wait_ticking(server, sid, above=0):
    deadline = time.monotonic() + 30
    while call(server, "GET", f"/api/sessions/{sid}")[1]["tick"] <= above:
        assert time.monotonic() < deadline, "the run never started ticking"
        time.sleep(0.05)


def stopped(server, sid, timeout: float = 120.0) -> None:
    """Wait until the session's tick stays put (for a second between two reads): the work
    that ticked it stopped. A run or step that never stops fails here, at ``timeout``."""
    deadline = time.monotonic() + timeout
    tick = call(server, "GET", f"/api/sessions/{sid}")[1]["tick"]
    while True:
        time.sleep(1.0)
        now = call(server, "GET", f"/api/sessions/{sid}")[1]["tick"]
        if now == tick:
            return
        assert time.monotonic() < deadline, f"the work never stopped: tick {tick} -> {now}"
        tick = now


@pytest.fixture
def sessions_stopped_after(live_server):
    """Sessions to DELETE after the test, so a run a failed test leaves behind stops at once
    (its thread then answers 404 instead of a 500 when the server shuts down)."""
    made: list[str] = []
    yield made
    for sid in made:
        call(live_server, "DELETE", f"/api/sessions/{sid}", timeout=10)


def test_reads_answer_while_a_run_holds_the_field_and_reset_stops_it(
    live_server, sessions_stopped_after
):
    sid = walled_session(live_server)
    sessions_stopped_after.append(sid)
    run = Background(live_server, "POST", f"/api/sessions/{sid}/run")
    wait_ticking(live_server, sid)
    ticks = []
    for path in [f"/api/sessions/{sid}", f"/api/sessions/{sid}/lta", "/api/sessions"] * 3:
        status, out = call(live_server, "GET", path)
        assert status == 200
        if path.endswith(sid):
            ticks.append(out["tick"])
        time.sleep(0.1)  # nine reads span > PUBLISH_SECONDS: a long run publishes at 4 Hz
    # every read answered while the run went on (none waited for it to end)
    assert run.thread.is_alive(), "the run ended by itself: the test tests nothing"
    assert ticks == sorted(ticks) and ticks[-1] > ticks[0]  # reads see it progress
    status, out = call(live_server, "POST", f"/api/sessions/{sid}/reset")
    assert status == 200 and out["tick"] == 0
    run.thread.join(timeout=120)
    assert not run.thread.is_alive()  # the reset stopped it: its answer says so
    assert run.answer == (409, {"detail": "max_ticks: stopped, the session was changed meanwhile"})
    assert call(live_server, "GET", f"/api/sessions/{sid}")[1]["tick"] == 0  # stopped for good


def test_delete_stops_a_run_and_a_step(live_server):
    for path, body in (("run", None), ("step", {"ticks": 100000})):
        sid = walled_session(live_server)
        work = Background(live_server, "POST", f"/api/sessions/{sid}/{path}", body)
        wait_ticking(live_server, sid)
        status, _ = call(live_server, "DELETE", f"/api/sessions/{sid}", timeout=60)
        assert status == 204  # answered while the work still ran: it did not wait for it
        work.thread.join(timeout=120)
        assert not work.thread.is_alive()  # the delete stopped it: its answer says so
        assert work.answer == (404, {"detail": f"session: {sid!r} was deleted"})


def test_a_run_stops_when_its_client_goes_away(live_server, sessions_stopped_after):
    sid = walled_session(live_server)
    sessions_stopped_after.append(sid)
    sock = socket.create_connection(("127.0.0.1", live_server.port), timeout=10)
    sock.sendall(
        f"POST /api/sessions/{sid}/run HTTP/1.1\r\nHost: 127.0.0.1\r\n"
        "Content-Length: 0\r\n\r\n".encode()
    )
    wait_ticking(live_server, sid)
    sock.close()
    stopped(live_server, sid)  # the server polls for the disconnect every 0.25 s


def test_websocket_steps_leave_the_worker_threads_free_and_stop_with_their_socket(
    server_factory,
):
    # A websocket "step" ran in the pool of short requests (NEUROFIELD_WORKER_THREADS) and
    # nothing stopped it: as many sockets as worker threads, each sending one 100000-tick
    # step, hung every GET and even the DELETE that should stop them (> 60 s), and closing
    # the sockets changed nothing.
    import websockets.sync.client

    server = server_factory(extra_env={"NEUROFIELD_WORKER_THREADS": "2"})
    sid = walled_session(server)
    url = f"ws://127.0.0.1:{server.port}/api/sessions/{sid}/stream"
    sockets = [websockets.sync.client.connect(url, max_size=None) for _ in range(4)]
    try:
        for ws in sockets:
            ws.send(json.dumps({"type": "step", "ticks": 100000}))
        wait_ticking(server, sid)
        for path in (f"/api/sessions/{sid}", "/api/sessions", "/api/maps", "/api/config"):
            status, _ = call(server, "GET", path, timeout=60)  # before: hung for good
            assert status == 200, path
        assert call(server, "GET", f"/api/sessions/{sid}")[1]["tick"] > 0
        assert all(ws.close_code is None for ws in sockets)  # the steps still running
    finally:
        for ws in sockets:
            ws.close()
    stopped(server, sid)  # each step stops at its next chunk (0.1 s) once its socket is gone
    assert call(server, "DELETE", f"/api/sessions/{sid}", timeout=60)[0] == 204


def test_commands_sent_behind_a_long_websocket_step_queue_up_to_a_limit(live_server):
    import websockets.sync.client

    sid = walled_session(live_server)
    url = f"ws://127.0.0.1:{live_server.port}/api/sessions/{sid}/stream"
    with websockets.sync.client.connect(url, max_size=None) as ws:
        ws.send(json.dumps({"type": "step", "ticks": 100000}))
        wait_ticking(live_server, sid)
        for _ in range(20):  # the socket is still read: 16 wait, the other 4 are refused
            ws.send(json.dumps({"type": "pause"}))
        dropped, deadline = 0, time.monotonic() + 30
        while dropped < 4 and time.monotonic() < deadline:
            message = ws.recv(timeout=30)
            if isinstance(message, str) and "this one was dropped" in message:
                dropped += 1
        assert dropped == 4
    assert call(live_server, "DELETE", f"/api/sessions/{sid}", timeout=30)[0] == 204
