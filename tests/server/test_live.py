"""A real `neurofield serve` subprocess driven over the network (REST + websockets)."""

from __future__ import annotations

import json
import signal
import sqlite3
import threading
import time
from http.client import HTTPException

import numpy as np
import pytest
from neurofield.core.maps import format_rows, parse_rows
from neurofield.server import wire
from serversupport import create_session, hop_distance, http
from websockets.sync.client import connect

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def live_server(own_live_server):
    """A server of this module's own: it reads the server's log and what a first start
    serves (the shared one has served other modules)."""
    return own_live_server


def closed_form(n: int, rho: np.ndarray) -> np.ndarray:
    """docs/design.md §1.3: after n ticks a cell is active iff rho < n and n - 1 - rho is even."""
    return (rho >= 0) & (rho < n) & ((n - 1 - rho) % 2 == 0)


def maze(h: int = 24, w: int = 40) -> np.ndarray:
    free = np.ones((h, w), dtype=bool)
    free[4:20, 12] = False
    free[0:16, 26] = False
    free[12, 12:26] = False
    return free


def recv_until_frame(ws, timeout=10.0):
    """Skip JSON events; the next binary frame decoded."""
    while True:
        msg = ws.recv(timeout=timeout)
        if isinstance(msg, bytes):
            return wire.decode_frame(msg)


def test_serve_prints_the_urls(live_server):
    log = live_server.log()
    assert f"page       http://127.0.0.1:{live_server.port}/" in log
    assert f"API docs   http://127.0.0.1:{live_server.port}/docs" in log
    assert f"3-D scene  http://127.0.0.1:{live_server.viser_port}/" in log
    status, config = http("GET", f"{live_server.url}/api/config")
    assert status == 200 and config["viser_port"] == live_server.viser_port


def test_first_start_has_the_demo_map_and_a_session(live_server):
    status, maps = http("GET", f"{live_server.url}/api/maps")
    assert status == 200 and "paper-demo" in [m["name"] for m in maps]
    status, sessions = http("GET", f"{live_server.url}/api/sessions")
    assert any(s["goal"] == [70, 10] and s["height"] == 100 for s in sessions)


def test_streamed_frames_match_the_closed_form_tick_by_tick(live_server):
    free = maze()
    goal = (22, 2)
    rho = hop_distance(free, goal)
    sid = create_session(live_server, free, (1, 38), goal)
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        tick, active = recv_until_frame(ws)
        assert tick == 0 and not active.any()
        for n in range(1, 41):  # step commands: every tick is seen
            ws.send(json.dumps({"type": "step"}))
            tick, active = recv_until_frame(ws)
            assert tick == n
            np.testing.assert_array_equal(active, closed_form(n, rho), err_msg=f"tick {n}")
        ws.send(json.dumps({"type": "play", "fps": 60}))  # and while playing
        seen = []
        deadline = time.monotonic() + 1.5
        while time.monotonic() < deadline:
            tick, active = recv_until_frame(ws)
            np.testing.assert_array_equal(active, closed_form(tick, rho), err_msg=f"tick {tick}")
            seen.append(tick)
        ws.send(json.dumps({"type": "pause"}))
    assert seen == sorted(seen) and len(seen) >= 40


def test_two_viewers_get_identical_frames(live_server):
    free = maze()
    sid = create_session(live_server, free, (1, 38), (22, 2))
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    got: dict[str, dict[int, bytes]] = {"a": {}, "b": {}}

    def watch(name, ws, stop_at):
        while True:
            msg = ws.recv(timeout=10)
            if isinstance(msg, bytes):
                tick = wire.decode_frame(msg)[0]
                got[name][tick] = msg
                if tick >= stop_at:
                    return

    with connect(url) as a, connect(url) as b:
        threads = [
            threading.Thread(target=watch, args=("a", a, 60)),
            threading.Thread(target=watch, args=("b", b, 60)),
        ]
        for t in threads:
            t.start()
        a.send(json.dumps({"type": "play", "fps": 30}))
        for t in threads:
            t.join(timeout=20)
        a.send(json.dumps({"type": "pause"}))
    # A viewer may drop a frame when the machine is busy (newest wins), so compare the
    # ticks both saw: byte for byte the same, and nearly all ticks seen by both.
    common = set(got["a"]) & set(got["b"])
    assert len(common) >= 0.8 * 61, (sorted(got["a"]), sorted(got["b"]))
    assert all(got["a"][t] == got["b"][t] for t in common)
    assert 0 in common and max(common) >= 60


def test_delta_viewers_rebuild_exactly_the_full_viewers_frames(live_server):
    free = np.ones((256, 256), dtype=bool)
    free[100, 20:230] = False
    sid = create_session(live_server, free, (255, 255), (0, 0))
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    got: dict[str, dict[int, bytes]] = {"full": {}, "delta": {}}
    sizes = {"full": 0, "delta": 0}
    kinds = []

    def watch(name, ws, stop_at):
        recent: list[bytes] = []
        while True:
            msg = ws.recv(timeout=20)
            if not isinstance(msg, bytes):
                continue
            sizes[name] += len(msg)
            if msg[:4] == wire.DELTA_MAGIC:
                kinds.append("delta")
                msg = wire.apply_delta(recent[-msg[8]], msg)
            elif name == "delta":
                kinds.append("full")
            recent = [*recent[-1:], msg]
            tick = wire.decode_frame(msg)[0]
            got[name][tick] = msg
            if tick >= stop_at:
                return

    with connect(url) as full, connect(f"{url}?frames=delta") as delta:
        threads = [
            threading.Thread(target=watch, args=("full", full, 200)),
            threading.Thread(target=watch, args=("delta", delta, 200)),
        ]
        for t in threads:
            t.start()
        for _ in range(20):  # single steps: every tick reaches both
            delta.send(json.dumps({"type": "step"}))
            time.sleep(0.02)
        delta.send(json.dumps({"type": "play", "fps": 60}))
        for t in threads:
            t.join(timeout=60)
        delta.send(json.dumps({"type": "pause"}))
    common = set(got["full"]) & set(got["delta"])
    assert set(range(21)) <= common and max(common) >= 200
    assert all(got["full"][t] == got["delta"][t] for t in common)  # bit for bit
    assert kinds[0] == "full" and kinds.count("delta") >= 0.9 * len(kinds)
    per_frame = {k: sizes[k] / len(got[k]) for k in sizes}
    assert per_frame["delta"] < per_frame["full"] / 4, per_frame  # 8204-byte full frames


def test_an_unknown_frame_encoding_is_an_error_and_a_policy_close(live_server):
    sid = create_session(live_server, np.ones((4, 4), dtype=bool), (0, 0), (3, 3))
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream?frames=zip") as ws:
        event = json.loads(ws.recv(timeout=10))
        assert event == {
            "type": "error",
            "detail": "frames: expected one of full, delta, got 'zip'",
        }
        with pytest.raises(Exception):  # noqa: B017 - the close itself
            ws.recv(timeout=10)
        assert ws.close_code == 1008


def test_a_viewer_that_never_reads_does_not_slow_another(live_server):
    # 1024x1024: 128 KiB frames, so 4 s at 30 fps (15 MiB per viewer) overflow every socket
    # buffer between the server and a viewer that never reads
    free = np.ones((1024, 1024), dtype=bool)
    sid = create_session(live_server, free, (0, 0), (1023, 1023))
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    fps, seconds = 30, 4.0
    # max_queue=1: the client's reader thread stops reading after one message, so the
    # server's socket to it fills up and stays full
    with (
        connect(url, max_queue=1, close_timeout=0.2) as _stalled,
        connect(url, max_queue=1, close_timeout=0.2) as _stalled2,
        connect(url) as good,
    ):
        recv_until_frame(good)
        good.send(json.dumps({"type": "play", "fps": fps}))
        ticks = []
        t0 = time.monotonic()
        while time.monotonic() - t0 < seconds:
            msg = good.recv(timeout=10)
            if isinstance(msg, bytes):  # header only: keep the test's own CPU use small
                ticks.append(wire.FRAME_HEADER.unpack_from(msg)[1])
        elapsed = time.monotonic() - t0
        started = time.monotonic()
        status, _ = http("GET", f"{live_server.url}/api/health")
        health_latency = time.monotonic() - started
        good.send(json.dumps({"type": "pause"}))
        status, summary = http("GET", f"{live_server.url}/api/sessions/{sid}")
        assert summary["viewers"] == 3
    delivered = len(ticks) / elapsed
    # A viewer held up by the stalled ones gets next to nothing (its frames wait behind a
    # full socket for the stall timeout); a busy machine costs a few fps, not half of them.
    assert delivered >= 0.6 * fps, f"good viewer got {delivered:.1f} fps of {fps}"
    assert ticks == sorted(set(ticks))
    assert status == 200 and health_latency < 1.0


def test_the_api_answers_while_a_long_step_runs(live_server):
    sid = create_session(live_server, np.ones((512, 512), dtype=bool), (0, 0), (256, 256))
    # STA noise (40 bits: numerically the clean field) keeps the field on the literal Eq. 4-5
    # loop, ~20 ms a tick here, so 150 ticks take seconds whatever the fast path can do.
    status, _ = http(
        "PATCH", f"{live_server.url}/api/sessions/{sid}", {"params": {"noise": {"sta_bits": 40}}}
    )
    assert status == 200
    ticks = 150
    result = {}

    def long_step():
        result["step"] = http(
            "POST", f"{live_server.url}/api/sessions/{sid}/step", {"ticks": ticks}, timeout=120
        )

    worker = threading.Thread(target=long_step)
    worker.start()
    time.sleep(0.3)
    started = time.monotonic()
    status, _ = http("GET", f"{live_server.url}/api/health")
    latency = time.monotonic() - started
    still_running = worker.is_alive()
    worker.join(timeout=120)
    assert status == 200
    assert still_running, "the step finished before the probe: make it longer"
    assert latency < 1.0, f"health took {latency:.2f} s while a field was ticking"
    assert result["step"][0] == 200 and result["step"][1]["tick"] == ticks


def test_restart_keeps_saved_maps_and_ctrl_c_stops_cleanly(server_factory, tmp_path):
    data = tmp_path / "keep"
    server = server_factory(data)
    rng = np.random.default_rng(1)
    saved = {}
    for i in range(3):
        free = rng.random((7 + i, 9)) > 0.3
        free[0, 0] = True
        saved[f"m{i}"] = format_rows(free)
        status, _ = http(
            "PUT",
            f"{server.url}/api/maps/m{i}",
            {"grid": {"rows": saved[f"m{i}"]}, "start": [0, 0], "meta": {"i": i}},
        )
        assert status == 200
    assert server.stop(signal.SIGINT) == 0
    assert "Application shutdown complete" in server.log()
    again = server_factory(data)
    status, listed = http("GET", f"{again.url}/api/maps")
    assert {"m0", "m1", "m2"} == {m["name"] for m in listed if not m["builtin"]}
    for name, rows in saved.items():
        status, body = http("GET", f"{again.url}/api/maps/{name}")
        assert body["grid"]["rows"] == rows and body["start"] == [0, 0]
        assert body["meta"] == {"i": int(name[1])}


def test_kill_9_during_saves_leaves_the_library_readable_and_earlier_maps_intact(
    server_factory, tmp_path
):
    data = tmp_path / "crash"
    server = server_factory(data)
    earlier = {}
    for i in range(5):
        free = np.random.default_rng(i).random((30, 40)) > 0.25
        earlier[f"early-{i}"] = format_rows(free)
        assert (
            http(
                "PUT", f"{server.url}/api/maps/early-{i}", {"grid": {"rows": earlier[f"early-{i}"]}}
            )[0]
            == 200
        )

    def bulk_rows(k: int) -> list[str]:
        return format_rows(np.random.default_rng(100 + k).random((700, 700)) > 0.5)

    stop = threading.Event()

    def writer(k: int) -> None:
        n = 0
        while not stop.is_set():
            try:
                http(
                    "PUT",
                    f"{server.url}/api/maps/bulk-{k}-{n}",
                    {"grid": {"rows": bulk_rows(k)}},
                    timeout=5,
                )
            except (OSError, HTTPException):  # the server died mid-answer
                return
            n += 1

    writers = [threading.Thread(target=writer, args=(k,)) for k in range(3)]
    for t in writers:
        t.start()
    time.sleep(2.0)  # saves are in flight
    server.process.send_signal(signal.SIGKILL)
    server.process.wait(timeout=10)
    stop.set()
    for t in writers:
        t.join(timeout=10)

    db = data / "neurofield.sqlite3"
    conn = sqlite3.connect(db)
    assert conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
    conn.close()
    again = server_factory(data)
    status, listed = http("GET", f"{again.url}/api/maps")
    assert status == 200
    names = {m["name"] for m in listed}
    assert set(earlier) <= names
    for name, rows in earlier.items():
        assert http("GET", f"{again.url}/api/maps/{name}")[1]["grid"]["rows"] == rows
    bulk = sorted(n for n in names if n.startswith("bulk-"))
    assert bulk, "no save finished before the kill: the test did not test anything"
    for name in bulk:  # every save that made it is complete
        k = int(name.split("-")[1])
        assert http("GET", f"{again.url}/api/maps/{name}")[1]["grid"]["rows"] == bulk_rows(k)
    assert parse_rows(earlier["early-0"]).shape == (30, 40)
