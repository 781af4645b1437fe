"""Map files of any ndim through the library: .npy, MovingAI .3dmap and 3-D text slices,
in-process (limits, error details) and over real HTTP against a real server."""

from __future__ import annotations

import base64
import io

import httpx
import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.core.maps import encode_map, format_voxel_map, parse_text_map, parse_voxel_map
from neurofield.server.app import create_app
from serversupport import app_settings

from neurofield import core


def _unpack(grid):
    bits = np.frombuffer(base64.b64decode(grid["packed"]), dtype=np.uint8)
    n = int(np.prod(grid["shape"]))
    return np.unpackbits(bits, bitorder="little")[:n].astype(bool).reshape(grid["shape"])


def _npy(arr):
    buf = io.BytesIO()
    np.save(buf, arr)
    return buf.getvalue()


def _upload(http, name, filename, data, **form):
    return http.post(
        f"/api/maps/{name}/import",
        files=[("files", (filename, data, "application/octet-stream"))],
        data={k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in form.items()},
    )


@pytest.fixture
def client(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data", scene=False, demo=False, max_cells=4096, max_ndim=4
    )
    with TestClient(create_app(settings)) as c:
        yield c


@pytest.mark.parametrize(
    ("filename", "fmt"),
    [("cube.npy", "npy"), ("cube.3dmap", "3dmap"), ("cube.txt", "txt")],
)
def test_a_3d_map_file_imports_and_exports_in_each_3d_format(client, filename, fmt):
    free = core.random_map((3, 5, 7), 0.3, seed=2)
    data = encode_map(free, fmt)[f"map.{fmt}"]
    r = _upload(client, "cube", filename, data)
    assert r.status_code == 201, r.text
    assert r.json()["shape"] == [3, 5, 7] and r.json()["meta"]["format"] == fmt
    stored = client.get("/api/maps/cube").json()
    assert stored["grid"]["shape"] == [3, 5, 7]
    np.testing.assert_array_equal(_unpack(stored["grid"]), free)
    for out in ("npy", "3dmap", "txt"):
        r = client.get("/api/maps/cube/export", params={"format": out})
        assert r.status_code == 200, r.text
        assert r.headers["content-disposition"] == f'attachment; filename="cube.{out}"'
        assert r.content == encode_map(free, out)[f"map.{out}"]


def test_a_4d_npy_imports_and_exports_as_npy_only(client):
    free = core.random_map((2, 3, 4, 5), 0.25, seed=1)
    r = _upload(client, "hyper", "h.npy", _npy(free.astype(np.uint8)))
    assert r.status_code == 201, r.text
    r = client.get("/api/maps/hyper/export", params={"format": "npy"})
    assert r.headers["content-type"] == "application/octet-stream"
    np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), free)
    r = client.get("/api/maps/hyper/export", params={"format": "3dmap"})
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "format: 3dmap holds 3-D maps, this one is 4-D (shape [2, 3, 4, 5]); npy holds any"
    )


def test_a_3d_map_refuses_2d_only_formats_naming_format(client):
    client.put("/api/maps/c", json={"grid": {"shape": [2, 2, 2], "packed": "/w=="}})
    for fmt in ("png", "ros", "movingai"):
        r = client.get("/api/maps/c/export", params={"format": fmt})
        assert r.status_code == 422
        assert r.json()["detail"].startswith(f"format: {fmt} holds 2-D maps, this one is 3-D")


def test_the_3d_builtin_exports_as_a_movingai_voxel_map(client):
    r = client.get("/api/maps/building-3d/export", params={"format": "3dmap"})
    assert r.status_code == 200
    assert r.text.startswith("voxel 12 32 40\n")
    free = core.random_building((12, 32, 40), seed=1)
    assert r.text == format_voxel_map(free)


@pytest.mark.parametrize(
    ("filename", "data", "status", "detail"),
    [
        (
            "v.3dmap",
            b"voxel 2 2 2\n0 0 2\n",
            422,
            "v.3dmap: line 2: z = 2 is outside the map (0..1)",
        ),
        ("v.3dmap", b"voxel 20 20 20\n", 413, "v.3dmap: map is 20 x 20 x 20 = 8000 cells, more"),
        ("h.npy", _npy(np.ones((2,) * 5, bool)), 422, "h.npy: 5 axes, more than the limit of 4"),
        ("h.npy", _npy(np.ones((70, 70), bool)), 413, "h.npy: map is 70 x 70 = 4900 cells"),
        ("f.npy", _npy(np.zeros(3)), 422, "f.npy: dtype float64 is not a map"),
        ("t.txt", b"..\n\n...\n", 422, "t.txt: slice 1 has 3 columns, slice 0 has 2"),
    ],
)
def test_bad_nd_files_are_refused_with_the_file_named(client, filename, data, status, detail):
    r = _upload(client, "bad", filename, data)
    assert r.status_code == status, r.text
    assert r.json()["detail"].startswith(detail)
    assert client.get("/api/maps/bad").status_code == 404


def test_nd_files_over_http_import_plan_and_export_on_a_real_server(live_server):
    building = core.random_building((6, 12, 14), seed=5)
    start, goal = core.far_apart_pair(building)
    with httpx.Client(base_url=live_server.url, timeout=60) as http:
        r = _upload(http, "tower", "tower.3dmap", format_voxel_map(building).encode())
        assert r.status_code == 201, r.text
        grid = http.get("/api/maps/tower").json()["grid"]
        assert grid["shape"] == [6, 12, 14]
        r = http.post(
            "/api/plan",
            json={"grid": grid, "start": list(start), "goal": list(goal), "engine": "exact"},
        )
        assert r.status_code == 200, r.text
        assert r.json()["cost"] == core.plan(building, start, goal, engine="exact").cost
        r = http.get("/api/maps/tower/export", params={"format": "3dmap"})
        np.testing.assert_array_equal(parse_voxel_map(r.text), building)
        r = http.get("/api/maps/tower/export", params={"format": "txt"})
        np.testing.assert_array_equal(parse_text_map(r.text), building)
        r = http.get("/api/maps/tower/export", params={"format": "npy"})
        np.testing.assert_array_equal(np.load(io.BytesIO(r.content)), building)
        assert http.delete("/api/maps/tower").status_code == 204
