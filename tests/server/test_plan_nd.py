"""POST /api/plan beyond the 2-D sheet: packed grids, N-D cells, periodic axes, N-D LTA."""

from __future__ import annotations

import base64
import itertools

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from serversupport import app_settings, hop_distance_nd, packed

from neurofield import core


@pytest.fixture
def client(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data", scene=False, demo=False, max_cells=4096, max_ndim=4
    )
    with TestClient(create_app(settings)) as c:
        yield c


def legal_hops(path, free, periodic=False) -> bool:
    """Every step is one Moore move (wrapping where periodic) onto a free cell."""
    shape = np.array(free.shape)
    wraps = np.broadcast_to(np.asarray(periodic), shape.shape)
    for a, b in itertools.pairwise(np.asarray(path)):
        d = np.abs(b - a)
        d = np.where(wraps, np.minimum(d, shape - d), d)
        if d.max() != 1 or not free[tuple(b)]:
            return False
    return True


@pytest.mark.parametrize("shape", [(9,), (5, 6, 7), (3, 4, 3, 4)])
def test_a_packed_nd_plan_is_a_shortest_legal_path(client, shape):
    rng = np.random.default_rng(len(shape))
    free = rng.random(shape) < 0.75
    start, goal = (0,) * len(shape), tuple(n - 1 for n in shape)
    free[start] = free[goal] = True
    rho = hop_distance_nd(free, goal)
    body = {"grid": packed(free), "start": list(start), "goal": list(goal)}
    out = client.post("/api/plan", json=body).json()
    if rho[start] < 0:
        assert out["reached"] is False and out["reason"] == "goal is not reachable from start"
        return
    assert out["reached"] is True
    assert out["path"][0] == list(start) and out["path"][-1] == list(goal)
    assert all(len(cell) == len(shape) for cell in out["path"])
    assert out["cost"] == rho[start] == len(out["path"]) - 1
    assert legal_hops(out["path"], free)


def test_a_ring_and_a_torus_plan_across_the_seam(client):
    ring = {"grid": packed(np.ones(8, dtype=bool)), "start": [1], "goal": [6]}
    out = client.post("/api/plan", json={**ring, "periodic": True}).json()
    assert out["path"] == [[1], [0], [7], [6]]
    assert client.post("/api/plan", json=ring).json()["cost"] == 5.0
    rows = ["......", "######", "......"]  # the wall splits the sheet unless axis 0 wraps
    body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [2, 5]}
    assert client.post("/api/plan", json=body).json()["reached"] is False
    out = client.post("/api/plan", json={**body, "periodic": [True, True]}).json()
    assert out["path"] == [[0, 0], [2, 5]]  # one diagonal step through both seams
    out = client.post("/api/plan", json={**body, "periodic": [True, False]}).json()
    assert out["cost"] == 5.0 and legal_hops(
        out["path"], np.array([list(r) for r in rows]) == ".", [True, False]
    )


def test_the_nd_lta_comes_nested_or_as_float32_base64(client):
    rng = np.random.default_rng(3)
    free = rng.random((4, 5, 6)) < 0.8
    free[0, 0, 0] = free[3, 4, 5] = True
    body = {"grid": packed(free), "start": [0, 0, 0], "goal": [3, 4, 5], "include_lta": True}
    body["periodic"] = [False, True, True]
    nested = client.post("/api/plan", json=body).json()
    lta = np.array(
        [[[np.nan if v is None else v for v in row] for row in plane] for plane in nested["lta"]]
    )
    rho = hop_distance_nd(free, (3, 4, 5), [False, True, True])
    n = nested["ticks"]
    assert lta.shape == free.shape
    np.testing.assert_array_equal(lta[free], np.maximum(0, n - rho)[free] * (rho[free] >= 0))
    b64 = client.post("/api/plan", json={**body, "lta_encoding": "base64"}).json()
    assert b64["lta_encoding"] == "base64" and b64["lta_dtype"] == "<f4"
    flat = np.frombuffer(base64.b64decode(b64["lta"]), dtype="<f4").reshape(free.shape)
    np.testing.assert_array_equal(flat[free], lta[free].astype(np.float32))
    assert b64["path"] == nested["path"]


def test_octile_without_corner_cutting_in_3d_costs_sqrt_of_the_axes_changed(client):
    free = np.ones((2, 2, 2), dtype=bool)
    body = {"grid": packed(free), "start": [0, 0, 0], "goal": [1, 1, 1], "metric": "octile"}
    out = client.post("/api/plan", json=body).json()
    assert out["path"] == [[0, 0, 0], [1, 1, 1]] and out["cost"] == pytest.approx(3**0.5)
    free[1, 0, 0] = False  # the cube's corner move needs every partial move free
    body["grid"] = packed(free)
    out = client.post("/api/plan", json={**body, "corner_cutting": False}).json()
    assert out["cost"] == pytest.approx(1 + 2**0.5)
    assert out["cost"] == pytest.approx(
        core.plan(free, (0, 0, 0), (1, 1, 1), metric="octile", corner_cutting=False).cost
    )


@pytest.mark.parametrize(
    ("patch", "status", "detail"),
    [
        ({"start": [0, 0]}, 422, "start: expected a list of 3 indices, got [0, 0]"),
        ({"goal": [0, 0, 9]}, 422, "goal: [0, 0, 9] is outside the 3x3x3 grid"),
        ({"periodic": [True]}, 422, "periodic: expected true, false or one flag per axis (3)"),
        ({"periodic": "yes"}, 422, "periodic: Input should be a valid boolean"),
        (
            {"grid": {"shape": [3, 3, 3], "packed": "AAAA"}},
            422,
            "grid.packed: a 3x3x3 grid packs into 4 bytes = 8 base64",
        ),
        (
            {"grid": {"shape": [3, 3, 3], "packed": "AAAA#AAA"}},
            422,
            "grid.packed: not valid base64",
        ),
        (
            {"grid": {"shape": [3, 0, 3], "packed": ""}},
            422,
            "grid.shape[1]: Input should be greater than or equal to 1",  # the schema says so
        ),
        (
            {"grid": {"shape": [2] * 5, "packed": "AAAA"}},
            422,
            "grid.shape: 5 axes, more than the limit of 4",
        ),
        (
            {"grid": {"shape": [64, 65], "packed": "A"}},
            413,
            "grid.shape: 64x65 = 4160 cells is over the limit of 4096",
        ),
        ({"grid": {"shape": [3, 3, 3]}}, 422, "grid: a packed grid needs packed too"),
        ({"metric": {"kernel": [[1, 1, 1], [1, 0, 1], [1, 1, 1]]}}, 422, "metric"),
    ],
)
def test_bad_nd_input_is_a_422_or_413_naming_the_field(client, patch, status, detail):
    body = {"grid": packed(np.ones((3, 3, 3), dtype=bool)), "start": [0, 0, 0], "goal": [2, 2, 2]}
    r = client.post("/api/plan", json={**body, **patch})
    assert r.status_code == status, r.text
    assert r.json()["detail"].startswith(detail), r.json()["detail"]
