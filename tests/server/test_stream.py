"""The websocket stream through the in-process TestClient: commands, events, misuse."""

from __future__ import annotations

import json
import time

import pytest
from fastapi.testclient import TestClient
from neurofield.server import wire
from neurofield.server.app import create_app
from serversupport import app_settings
from starlette.websockets import WebSocketDisconnect

ROWS = ["......", "......", "......"]


@pytest.fixture
def client(tmp_path):
    s = app_settings(data_dir=tmp_path / "d", scene=False, demo=False, max_step_ticks=50)
    with TestClient(create_app(s)) as c:
        yield c


@pytest.fixture
def sid(client) -> str:
    r = client.post("/api/sessions", json={"grid": {"rows": ROWS}, "start": [0, 5], "goal": [0, 0]})
    return r.json()["id"]


def test_a_viewer_first_gets_the_status_and_the_current_frame(client, sid):
    client.post(f"/api/sessions/{sid}/step", json={"ticks": 2})
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        assert ws.receive_json() == {
            "type": "status",
            "tick": 2,
            "active_count": 3,
            "playing": False,
            "fps": 30.0,
        }
        tick, active = wire.decode_frame(ws.receive_bytes())
        # after 2 ticks exactly the cells one hop from the goal (0, 0) are active
        assert tick == 2 and sorted(zip(*active.nonzero(), strict=True)) == [(0, 1), (1, 0), (1, 1)]
        assert client.get(f"/api/sessions/{sid}").json()["viewers"] == 1


def test_step_command_sends_frame_then_status_and_reached(client, sid):
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        for n in range(1, 6):
            ws.send_json({"type": "step"})
            assert wire.decode_frame(ws.receive_bytes())[0] == n
            assert ws.receive_json()["tick"] == n
        ws.send_json({"type": "step"})
        assert ws.receive_json() == {"type": "reached", "tick": 6}


def test_garbage_and_bad_commands_get_error_events_and_the_stream_lives_on(client, sid):
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        ws.send_text("{{{")
        assert ws.receive_json()["detail"].startswith("command: not valid JSON")
        ws.send_bytes(b"\xff\x00")
        assert ws.receive_json()["detail"].startswith("command: binary messages are not")
        ws.send_json({"type": "play", "fps": 1000})
        assert ws.receive_json() == {
            "type": "error",
            "detail": "fps: must be a number from 1 to 120, got 1000",
        }
        ws.send_json({"type": "step", "ticks": 51})
        assert ws.receive_json()["detail"] == "ticks: must be at most 50, got 51"
        ws.send_json({"type": "step"})
        assert wire.decode_frame(ws.receive_bytes())[0] == 1


def test_painting_over_rest_sends_edit_with_cells_to_every_viewer(client, sid):
    with (
        client.websocket_connect(f"/api/sessions/{sid}/stream") as a,
        client.websocket_connect(f"/api/sessions/{sid}/stream") as b,
    ):
        for ws in (a, b):
            ws.receive_json()
            ws.receive_bytes()
        client.post(f"/api/sessions/{sid}/paint", json={"cells": [[1, 2]], "obstacle": True})
        for ws in (a, b):
            event = ws.receive_json()
            assert event["type"] == "edit" and event["reason"] == "paint"
            assert event["cells"] == [[1, 2]] and event["obstacle"] is True
            assert event["session"]["tick"] == 0 and event["session"]["viewers"] == 2
            assert wire.decode_frame(ws.receive_bytes())[0] == 0
        client.patch(f"/api/sessions/{sid}", json={"params": {"inhibition": 25}})
        for ws in (a, b):
            event = ws.receive_json()
            assert event["reason"] == "params" and "cells" not in event
            assert event["session"]["params"]["inhibition"] == 25.0


def test_path_over_rest_is_broadcast_as_a_path_event(client, sid):
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        body = client.post(f"/api/sessions/{sid}/path").json()
        events = []  # the plan ran the viewers' field until the start fired, then climbed it
        while not events or events[-1]["type"] != "path":
            message = ws.receive()
            if message.get("text") is not None:
                events.append(json.loads(message["text"]))
        assert {"type": "reached", "tick": body["ticks"]} in events
        assert events[-1] == {"type": "path", **body}


def test_unknown_session_gets_an_error_and_close_4404(client):
    with client.websocket_connect("/api/sessions/nope/stream") as ws:
        assert ws.receive_json() == {
            "type": "error",
            "detail": "session: no session with id 'nope'",
        }
        with pytest.raises(WebSocketDisconnect) as info:
            ws.receive_json()
        assert info.value.code == 4404


def test_deleting_the_session_disconnects_its_viewers(client, sid):
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        client.delete(f"/api/sessions/{sid}")
        event = ws.receive_json()
        assert event["type"] == "error" and event["detail"] == f"session: {sid!r} was deleted"
        assert ws.receive_json() == {"type": "closed", "reason": "deleted"}
        with pytest.raises(WebSocketDisconnect) as info:
            ws.receive_json()
        assert info.value.code == 1001


def test_the_janitor_evicts_idle_sessions_but_not_watched_ones(tmp_path):
    s = app_settings(
        data_dir=tmp_path / "e",
        scene=False,
        demo=False,
        session_ttl_seconds=0.3,
        eviction_interval_seconds=0.05,
    )
    with TestClient(create_app(s)) as c:
        body = {"grid": {"rows": ROWS}, "goal": [0, 0]}
        idle = c.post("/api/sessions", json=body).json()["id"]
        watched = c.post("/api/sessions", json=body).json()["id"]
        with c.websocket_connect(f"/api/sessions/{watched}/stream") as ws:
            ws.receive_json()
            ws.receive_bytes()
            deadline = time.monotonic() + 10
            while c.get(f"/api/sessions/{idle}").status_code == 200:
                assert time.monotonic() < deadline, "idle session was never evicted"
                time.sleep(0.5)  # GETs touch the session, so poll slower than the TTL
            assert [x["id"] for x in c.get("/api/sessions").json()] == [watched]
