"""Sessions beyond the 2-D sheet: 3-D voxel sessions (STA3 frames) and periodic sheets."""

from __future__ import annotations

import base64
import struct

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.server import wire
from neurofield.server.app import create_app
from serversupport import app_settings, hop_distance_nd, packed


@pytest.fixture
def client(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data", scene=False, demo=False, max_cells=64**3, max_step_ticks=500
    )
    with TestClient(create_app(settings)) as c:
        yield c


def voxels() -> np.ndarray:
    free = np.ones((4, 5, 6), dtype=bool)
    free[2, 1:4, 1:5] = False  # a slab with a way round it
    free[1, 3, 2] = False
    return free


def new_session(client, free, start, goal, **extra) -> dict:
    body = {"grid": packed(free), "start": list(start), "goal": list(goal), **extra}
    r = client.post("/api/sessions", json=body)
    assert r.status_code == 201, r.text
    return r.json()


def expected_active(free, rho, n) -> np.ndarray:
    """The STA closed form: a reached neuron fires first at tick rho + 1, then every
    other tick."""
    return free & (rho >= 0) & (rho < n) & ((n - 1 - rho) % 2 == 0)


def test_a_3d_session_streams_sta3_frames_that_follow_the_closed_form(client):
    free = voxels()
    s = new_session(client, free, (0, 0, 0), (3, 4, 5))
    assert (s["shape"], s["height"], s["width"]) == ([4, 5, 6], 5, 6)
    assert s["periodic"] == [False, False, False]
    assert s["grid"] == packed(free)  # a 3-D grid is answered packed
    # no inhibition given: the 3-D default 2 * 3^3 = 54, above the bound 28 (no warning)
    assert s["params"]["inhibition"] == 54.0 and s["warnings"] == []
    rho = hop_distance_nd(free, (3, 4, 5))
    with client.websocket_connect(f"/api/sessions/{s['id']}/stream") as ws:
        assert ws.receive_json()["tick"] == 0
        first = ws.receive_bytes()
        assert first[:14] == struct.pack("<4sIHHH", b"STA3", 0, 4, 5, 6)
        for n in range(1, 10):
            ws.send_json({"type": "step"})
            if n == rho[0, 0, 0] + 1:  # the start fired during this tick
                assert ws.receive_json() == {"type": "reached", "tick": n}
            frame = ws.receive_bytes()
            assert frame[:14] == struct.pack("<4sIHHH", b"STA3", n, 4, 5, 6)
            bits = (
                np.unpackbits(
                    np.frombuffer(frame[14:], np.uint8), count=free.size, bitorder="little"
                )
                .reshape(free.shape)
                .astype(bool)
            )
            np.testing.assert_array_equal(bits, expected_active(free, rho, n))
            status = ws.receive_json()
            assert status["tick"] == n and status["active_count"] == int(bits.sum())


def test_a_3d_session_paints_plans_and_answers_its_lta_in_3d(client):
    free = voxels()
    s = new_session(client, free, (0, 0, 0), (3, 4, 5))
    sid = s["id"]
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        r = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[0, 1, 1], [1, 1, 1]]})
        assert r.status_code == 200
        event = ws.receive_json()
        assert event["type"] == "edit" and event["cells"] == [[0, 1, 1], [1, 1, 1]]
        assert event["session"]["shape"] == [4, 5, 6]
    free[0, 1, 1] = free[1, 1, 1] = False
    got = client.get(f"/api/sessions/{sid}").json()["grid"]
    assert got == packed(free)
    run = client.post(f"/api/sessions/{sid}/run").json()
    rho = hop_distance_nd(free, (3, 4, 5))
    assert run["reached_tick"] == rho[0, 0, 0] + 1
    n = run["tick"]
    lta = client.get(f"/api/sessions/{sid}/lta").json()
    assert lta["shape"] == [4, 5, 6] and (lta["height"], lta["width"]) == (5, 6)
    np.testing.assert_array_equal(np.array(lta["lta"])[free], np.maximum(0, n - rho)[free])
    b64 = client.get(f"/api/sessions/{sid}/lta", params={"encoding": "base64"}).json()
    values = np.frombuffer(base64.b64decode(b64["lta"]), "<f4").reshape(4, 5, 6)
    np.testing.assert_array_equal(values, np.array(lta["lta"], dtype=np.float32))
    path = client.post(f"/api/sessions/{sid}/path").json()
    assert path["reached"] and path["cost"] == rho[0, 0, 0]
    assert all(free[tuple(c)] for c in path["path"]) and len(path["path"][0]) == 3
    bad = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[0, 1]]})
    assert bad.status_code == 422
    assert bad.json()["detail"] == "cells: expected a list of cells of 3 indices"
    bad = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[3, 4, 5]]})
    assert bad.json()["detail"].startswith("cells: [3, 4, 5] is the goal")


def test_only_2d_and_3d_sessions_and_rows_only_for_2d(client):
    for shape in [(5,), (3, 3, 3, 3)]:
        r = client.post("/api/sessions", json={"grid": packed(np.ones(shape, dtype=bool))})
        assert r.status_code == 422
        assert r.json()["detail"].startswith("grid: must be a non-empty 2-D or 3-D grid")
    s = new_session(client, voxels(), (0, 0, 0), (3, 4, 5))
    r = client.get(f"/api/sessions/{s['id']}", params={"grid": "rows"})
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "grid: text rows are 2-D and this grid is 3-D (4x5x6); ask for grid=packed"
    )
    flat = new_session(client, np.ones((3, 4), dtype=bool), (0, 0), (2, 3))
    assert flat["grid"] == {"rows": ["....", "....", "...."]}
    r = client.get(f"/api/sessions/{flat['id']}", params={"grid": "packed"})
    assert r.json()["grid"] == packed(np.ones((3, 4), dtype=bool))


def test_a_periodic_sheet_lets_the_wave_cross_the_seam(client):
    rows = ["......", "######", "......"]  # a wall; round the wrap the goal is one step away
    free = np.array([list(r) for r in rows]) == "."
    body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [2, 5]}
    flat = client.post("/api/sessions", json=body).json()
    assert flat["periodic"] == [False, False]
    assert client.post(f"/api/sessions/{flat['id']}/run").json()["reached_tick"] is None
    torus = client.post("/api/sessions", json={**body, "periodic": True}).json()
    sid = torus["id"]
    assert torus["periodic"] == [True, True]
    rho = hop_distance_nd(free, (2, 5), True)
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        ws.send_json({"type": "step", "ticks": 2})
        # the start is one step from the goal through both seams: it fires at tick 2
        assert ws.receive_json() == {"type": "reached", "tick": 2}
        tick, active = wire.decode_frame(ws.receive_bytes())
    assert tick == 2
    # tick 2: the goal's neighbours fire, across both seams (row 0 is next to row 2)
    np.testing.assert_array_equal(active, expected_active(free, rho, 2))
    assert active[0, 0] and active[0, 4] and active[2, 0]
    assert client.post(f"/api/sessions/{sid}/path").json()["path"] == [[0, 0], [2, 5]]
    # the wrap can change; a reset says why and the wave restarts
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        r = client.patch(f"/api/sessions/{sid}", json={"periodic": [True, False]})
        assert r.status_code == 200 and r.json()["periodic"] == [True, False]
        event = ws.receive_json()
        assert event["type"] == "reset" and event["reason"] == "periodic"
    r = client.patch(f"/api/sessions/{sid}", json={"periodic": [True]})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("periodic: expected true, false or one flag per axis")
    r = client.patch(f"/api/sessions/{sid}", json={"grid": {"rows": ["..", ".."]}})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("periodic: axis 0 has 2 cells")
    assert client.get(f"/api/sessions/{sid}").json()["grid"]["rows"] == rows  # unchanged


def test_library_maps_open_as_sessions_with_their_ndim_and_wrap(client):
    torus = client.post("/api/sessions", json={"map": "torus-demo"}).json()
    assert torus["periodic"] == [True, True] and torus["shape"] == [40, 60]
    building = client.post("/api/sessions", json={"map": "building-3d"}).json()
    assert building["shape"] == [12, 32, 40] and len(building["start"]) == 3
    assert building["params"]["inhibition"] == 54.0
    run = client.post(f"/api/sessions/{building['id']}/run").json()
    assert run["reached_tick"] is not None
    plain = client.post("/api/sessions", json={"map": "torus-demo", "periodic": False}).json()
    assert plain["periodic"] == [False, False]


def test_a_new_grid_of_another_ndim_takes_that_ndims_default_inhibition(client):
    s = new_session(client, np.ones((3, 4), dtype=bool), (0, 0), (2, 3))
    assert s["params"]["inhibition"] == 18.0
    r = client.patch(
        f"/api/sessions/{s['id']}",
        json={"grid": packed(np.ones((3, 3, 4), bool)), "start": [0, 0, 0], "goal": [2, 2, 3]},
    )
    assert r.status_code == 200, r.text
    assert r.json()["params"]["inhibition"] == 54.0 and r.json()["warnings"] == []
    r = client.patch(f"/api/sessions/{s['id']}", json={"params": {"inhibition": 30}})
    assert r.json()["params"]["inhibition"] == 30.0
    r = client.patch(
        f"/api/sessions/{s['id']}",
        json={"grid": {"rows": ["..", ".."]}, "start": [0, 0], "goal": [1, 1]},
    )
    assert r.json()["params"]["inhibition"] == 30.0  # the user's own value stays
