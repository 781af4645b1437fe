"""The map library beyond 2-D: N-D maps stored and answered packed, old files migrated,
the read-only 3-D and torus built-ins, cost layers and goals kept with a map."""

from __future__ import annotations

import base64
import sqlite3

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from neurofield.server.db import Database
from serversupport import app_settings, packed

from neurofield import core

# The maps table as libraries before N-D maps wrote it (no shape column).
OLD_SCHEMA = """
CREATE TABLE maps (
    name TEXT PRIMARY KEY, height INTEGER NOT NULL, width INTEGER NOT NULL,
    free BLOB NOT NULL, start TEXT, goal TEXT, meta TEXT NOT NULL,
    created REAL NOT NULL, updated REAL NOT NULL
)
"""


@pytest.fixture
def client(tmp_path):
    settings = app_settings(data_dir=tmp_path / "data", scene=False, demo=False)
    with TestClient(create_app(settings)) as c:
        yield c


@pytest.mark.parametrize("shape", [(7,), (3, 4, 5), (2, 3, 2, 3)])
def test_nd_maps_are_stored_and_answered_packed(client, shape):
    free = np.random.default_rng(1).random(shape) < 0.7
    start = tuple(np.argwhere(free)[0])
    body = {"grid": packed(free), "start": [int(v) for v in start], "meta": {"n": len(shape)}}
    info = client.put("/api/maps/vox", json=body).json()
    height, width = (1, shape[0]) if len(shape) == 1 else shape[-2:]
    assert (info["shape"], info["height"], info["width"]) == (list(shape), height, width)
    got = client.get("/api/maps/vox").json()
    assert got["grid"] == packed(free) and got["start"] == body["start"]
    assert got["shape"] == list(shape) and got["meta"] == {"n": len(shape)}
    r = client.get("/api/maps/vox", params={"grid": "rows"})
    assert r.status_code == 422 and r.json()["detail"].startswith("grid: text rows are 2-D")
    listed = {m["name"]: m for m in client.get("/api/maps").json()}
    assert listed["vox"]["shape"] == list(shape)


def test_a_2d_map_comes_as_rows_or_packed_on_request(client):
    rows = ["..#", "#.."]
    client.put("/api/maps/flat", json={"grid": {"rows": rows}})
    assert client.get("/api/maps/flat").json()["grid"] == {"rows": rows}
    free = np.array([[1, 1, 0], [0, 1, 1]], dtype=bool)
    assert client.get("/api/maps/flat", params={"grid": "packed"}).json()["grid"] == packed(free)
    client.put("/api/maps/flat2", json={"grid": packed(free)})  # stored packed, read as rows
    assert client.get("/api/maps/flat2").json()["grid"] == {"rows": rows}


def test_a_library_from_before_nd_maps_opens_and_keeps_its_maps(tmp_path):
    free = np.array([[1, 0, 1], [1, 1, 1]], dtype=bool)
    db = Database(tmp_path / "old" / "neurofield.sqlite3")
    with db.connection() as conn:
        conn.execute(OLD_SCHEMA)
        conn.execute(
            "INSERT INTO maps VALUES ('room', 2, 3, ?, '[0, 0]', NULL, '{}', 1.0, 2.0)",
            (np.packbits(free.ravel(), bitorder="little").tobytes(),),
        )
    db.close()
    settings = app_settings(data_dir=tmp_path / "old", scene=False, demo=False)
    with TestClient(create_app(settings)) as c:
        room = c.get("/api/maps/room").json()
        assert room["grid"] == {"rows": [".#.", "..."]} and room["shape"] == [2, 3]
        assert room["start"] == [0, 0] and room["updated"] == 2.0
        cube = np.ones((2, 2, 2), dtype=bool)
        assert c.put("/api/maps/cube", json={"grid": packed(cube)}).status_code == 200
        assert c.get("/api/maps/cube").json()["grid"] == packed(cube)
    with sqlite3.connect(tmp_path / "old" / "neurofield.sqlite3") as conn:
        shapes = dict(conn.execute("SELECT name, shape FROM maps").fetchall())
    assert shapes == {"room": "[2,3]", "cube": "[2,2,2]"}


def test_the_3d_and_torus_builtins_are_read_only_and_built_from_core(client):
    building = client.get("/api/maps/building-3d").json()
    free = core.random_building((12, 32, 40), seed=1)
    assert building["builtin"] is True and building["grid"] == packed(free)
    start, goal = core.far_apart_pair(free)
    assert (building["start"], building["goal"]) == (list(start), list(goal))
    torus = client.get("/api/maps/torus-demo").json()
    assert torus["meta"]["periodic"] == [True, True]
    for name in ("building-3d", "torus-demo"):
        r = client.put(f"/api/maps/{name}", json={"grid": {"rows": [".."]}})
        assert r.status_code == 409 and "is a built-in map" in r.json()["detail"]
        assert client.delete(f"/api/maps/{name}").status_code == 409
    assert client.get("/api/maps/building-3d").json() == building


def test_a_map_keeps_its_cost_layer_and_every_goal(client):
    # docs/design.md §10.4 cost layers: a saved map is the whole session, not only its grid
    rows = ["....", "..#.", "...."]
    cost = [[1, 2, 3, 4], [5, 9, None, 1], [1, 1, 7, 1]]
    body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [[2, 3], [0, 3]], "cost": cost}
    assert client.put("/api/maps/costly", json=body).status_code == 200
    got = client.get("/api/maps/costly").json()
    assert got["goal"] == [2, 3] and got["goals"] == [[2, 3], [0, 3]]
    layer = np.frombuffer(base64.b64decode(got["cost"]["data"]), dtype="<f4").reshape(3, 4)
    want = np.array([[1, 2, 3, 4], [5, 9, np.inf, 1], [1, 1, 7, 1]], dtype=np.float32)
    assert got["cost"]["shape"] == [3, 4] and np.array_equal(layer, want)
    # a session made from it has them, unless the request says otherwise
    s = client.post("/api/sessions", json={"map": "costly"}).json()
    assert s["has_cost"] is True and s["goals"] == [[2, 3], [0, 3]]
    assert s["cost"] == got["cost"]
    plain = client.post("/api/sessions", json={"map": "costly", "cost": None, "goal": [2, 0]})
    assert plain.json()["has_cost"] is False and plain.json()["goals"] == [[2, 0]]
    # a map without them answers none
    client.put("/api/maps/plain", json={"grid": {"rows": rows}, "goal": [0, 3]})
    got = client.get("/api/maps/plain").json()
    assert got["cost"] is None and got["goals"] == [[0, 3]]
    r = client.put("/api/maps/bad", json={"grid": {"rows": rows}, "cost": [[1, 2]]})
    assert r.status_code == 422 and r.json()["detail"].startswith("cost")
    r = client.put("/api/maps/bad", json={"grid": {"rows": rows}, "goal": [[0, 0], [1, 2]]})
    assert r.status_code == 422 and "goal[1]" in r.json()["detail"]


def test_a_library_from_before_cost_layers_gains_them_and_keeps_its_maps(tmp_path):
    free = np.array([[1, 0, 1], [1, 1, 1]], dtype=bool)
    db = Database(tmp_path / "old" / "neurofield.sqlite3")
    with db.connection() as conn:
        conn.execute(OLD_SCHEMA)
        conn.execute("ALTER TABLE maps ADD COLUMN shape TEXT")
        conn.execute(
            "INSERT INTO maps VALUES ('room', 2, 3, ?, '[0, 0]', '[1, 2]', '{}', 1.0, 2.0,"
            " '[2,3]')",
            (np.packbits(free.ravel(), bitorder="little").tobytes(),),
        )
    db.close()
    settings = app_settings(data_dir=tmp_path / "old", scene=False, demo=False)
    with TestClient(create_app(settings)) as c:
        room = c.get("/api/maps/room").json()
        assert room["grid"] == {"rows": [".#.", "..."]} and room["goals"] == [[1, 2]]
        assert room["cost"] is None and room["updated"] == 2.0
        body = {"grid": {"rows": ["..."]}, "cost": [[1, 2, 3]]}
        assert c.put("/api/maps/line", json=body).status_code == 200
        assert c.get("/api/maps/line").json()["cost"]["shape"] == [1, 3]
