"""Unknown cells of imported maps (issue 24): a ROS map's unknown cells (-1, map_server's
grey 205) are kept as a mask in the library and in the sessions opened on the map, apart
from its obstacles; planning treats them as the import chose (blocked by default). A
session takes a stored map whole with PATCH ``map`` (grid, start, goal, cost layer, world
frame, unknown cells), as the page's Load does."""

from __future__ import annotations

import base64

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.core.maps import write_ros_map
from neurofield.server.app import create_app
from serversupport import app_settings

from neurofield import core

RES, ORIGIN = 0.05, (1.0, 2.0, 0.0)


@pytest.fixture
def client(tmp_path):
    app = create_app(app_settings(data_dir=tmp_path / "data", scene=False, demo=False))
    with TestClient(app) as c:
        yield c


def ros_map() -> tuple[np.ndarray, np.ndarray]:
    """A 6 x 10 room: a wall down column 5 with a door at rows 4-5, and an unexplored
    corner (rows 0-1, columns 7-9) the scan never saw."""
    free = np.ones((6, 10), dtype=bool)
    free[0:4, 5] = False
    unknown = np.zeros_like(free)
    unknown[0:2, 7:10] = True
    return free, unknown


def import_ros(client, tmp_path, name: str, *, unknown_free: bool = False) -> None:
    free, unknown = ros_map()
    write_ros_map(tmp_path / f"{name}.yaml", free, resolution=RES, origin=ORIGIN, unknown=unknown)
    files = [
        ("files", (f"{name}.yaml", (tmp_path / f"{name}.yaml").read_bytes(), "text/yaml")),
        ("files", (f"{name}.pgm", (tmp_path / f"{name}.pgm").read_bytes(), "image/x-pgm")),
    ]
    data = {"unknown_free": "true"} if unknown_free else {}
    r = client.post(f"/api/maps/{name}/import", files=files, data=data)
    assert r.status_code == 201, r.text


def mask(session: dict) -> np.ndarray | None:
    packed = session["unknown"]
    if packed is None:
        return None
    bits = np.unpackbits(
        np.frombuffer(base64.b64decode(packed["packed"]), dtype=np.uint8),
        count=int(np.prod(packed["shape"])),
        bitorder="little",
    )
    return bits.astype(bool).reshape(packed["shape"])


def rows_free(session: dict) -> np.ndarray:
    return np.array([[ch == "." for ch in row] for row in session["grid"]["rows"]])


@pytest.mark.parametrize("unknown_free", [False, True])
def test_a_ros_maps_unknown_cells_are_kept_apart_from_its_obstacles(client, tmp_path, unknown_free):
    free, unknown = ros_map()
    import_ros(client, tmp_path, "room", unknown_free=unknown_free)
    r = client.post("/api/sessions", json={"map": "room"})
    assert r.status_code == 201, r.text
    s = r.json()
    np.testing.assert_array_equal(mask(s), unknown)
    # blocked by default, free when the import said so; the walls are walls either way
    want = free | unknown if unknown_free else free & ~unknown
    np.testing.assert_array_equal(rows_free(s), want)
    # the map opens with its start and goal on free cells, far apart
    start, goal = core.far_apart_pair(want)
    assert s["start"] == list(start) and s["goal"] == list(goal)
    assert want[tuple(s["start"])] and want[tuple(s["goal"])]
    assert (s["resolution"], s["origin"]) == (RES, list(ORIGIN[:2]))
    # an unknown cell is an obstacle to plan on unless it was imported as free
    sid = s["id"]
    r = client.patch(f"/api/sessions/{sid}", json={"start": [5, 0], "goal": [0, 9]})
    if unknown_free:
        assert r.status_code == 200, r.text
        assert client.post(f"/api/sessions/{sid}/path", json={}).json()["reached"]
    else:
        assert r.status_code == 422 and r.json()["detail"].startswith("goal: ")
    # the cells painted are known now: the user said what they are
    r = client.post(
        f"/api/sessions/{sid}/paint", json={"cells": [[0, 9], [1, 9]], "obstacle": False}
    )
    assert r.status_code == 200, r.text
    after = unknown.copy()
    after[0:2, 9] = False
    np.testing.assert_array_equal(mask(client.get(f"/api/sessions/{sid}").json()), after)
    # a new grid the user made knows every cell
    rows = ["." * 10] * 6
    s = client.patch(f"/api/sessions/{sid}", json={"grid": {"rows": rows}}).json()
    assert s["unknown"] is None


def test_patch_map_takes_a_stored_map_whole_into_a_session(client, tmp_path):
    free, unknown = ros_map()
    import_ros(client, tmp_path, "room")
    r = client.post(
        "/api/sessions", json={"grid": {"rows": ["...."] * 3}, "start": [0, 0], "goal": [2, 3]}
    )
    sid = r.json()["id"]
    assert r.json()["unknown"] is None and r.json()["resolution"] is None
    r = client.patch(f"/api/sessions/{sid}", json={"map": "room"})
    assert r.status_code == 200, r.text
    s = r.json()
    stored = client.get("/api/maps/room").json()
    assert s["shape"] == [6, 10] and (s["resolution"], s["origin"]) == (RES, [1.0, 2.0])
    assert s["start"] == stored["start"] and s["goal"] == stored["goal"]
    np.testing.assert_array_equal(mask(s), unknown)
    np.testing.assert_array_equal(rows_free(s), free & ~unknown)
    # keys beside the map win; metres are in the map's frame: cell (5, 0) is at
    # x = 1 + 0.5 * 0.05, y = 2 + (6 - 5 - 0.5) * 0.05
    r = client.patch(f"/api/sessions/{sid}", json={"map": "room", "start_xy": [1.025, 2.025]})
    assert r.status_code == 200 and r.json()["start"] == [5, 0]
    r = client.patch(f"/api/sessions/{sid}", json={"map": "room", "grid": {"rows": ["."]}})
    assert (r.status_code, r.json()) == (
        422,
        {"detail": "grid: give one of `grid` and `map`, not both"},
    )
    r = client.patch(f"/api/sessions/{sid}", json={"map": "no-such-map"})
    assert (r.status_code, r.json()) == (404, {"detail": "map: no map named 'no-such-map'"})


def test_patch_map_on_an_arm_session_is_a_422_naming_map(client, tmp_path):
    import_ros(client, tmp_path, "room")
    r = client.post("/api/arm/sessions", json={"links": [1.0, 0.8], "resolution": 60})
    assert r.status_code == 201, r.text
    r = client.patch(f"/api/sessions/{r.json()['id']}", json={"map": "room"})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("map: an arm session's grid is its C-space")
