"""POST /api/plan/many: many robots, one goal, one wave — each answer is what /api/plan
gives for that start alone."""

from __future__ import annotations

import base64

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from serversupport import app_settings

from neurofield import core


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    settings = app_settings(data_dir=tmp_path_factory.mktemp("data"), scene=False, demo=False)
    with TestClient(create_app(settings)) as c:
        yield c


def rows_of(free) -> list[str]:
    return ["".join("." if v else "#" for v in row) for row in free]


KEYS = ("reached", "path", "cost", "stop", "reason")


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("metric", ["chebyshev", "octile"])
def test_each_result_is_the_single_plan_of_its_start(client, seed, metric):
    free = core.random_map((24, 30), 0.25, seed=seed, keep_free=[(23, 29)])
    rng = np.random.default_rng(seed)
    cells = np.argwhere(free)
    starts = [[int(v) for v in cells[i]] for i in rng.choice(len(cells), 6, replace=False)]
    body = {"grid": {"rows": rows_of(free)}, "goal": [23, 29], "metric": metric}
    many = client.post("/api/plan/many", json={**body, "starts": starts})
    assert many.status_code == 200, many.text
    out = many.json()
    assert len(out["results"]) == len(starts)
    for start, got in zip(starts, out["results"], strict=True):
        one = client.post("/api/plan", json={**body, "start": start, "engine": "exact"}).json()
        assert {k: got[k] for k in KEYS} == {k: one[k] for k in KEYS}, start
    assert out["engine"] == out["results"][0]["engine"]


def test_the_shared_lta_several_goals_and_a_cost_layer(client):
    rows = ["....", ".##.", "....", "...."]
    cost = [[1, 1, 1, 1], [1, None, None, 1], [1, 5, 5, 1], [1, 1, 1, 1]]
    body = {
        "grid": {"rows": rows},
        "starts": [[0, 0], [3, 0]],
        "goal": [[3, 3], [0, 3]],
        "cost": cost,
        "include_lta": True,
        "lta_encoding": "base64",
    }
    out = client.post("/api/plan/many", json=body).json()
    assert [r["path"][-1] for r in out["results"]] == [[0, 3], [3, 3]]
    assert [r["cost"] for r in out["results"]] == [3.0, 3.0]
    assert "lta" not in out["results"][0]
    lta = np.frombuffer(base64.b64decode(out["lta"]), dtype="<f4").reshape(4, 4)
    assert out["lta_dtype"] == "<f4" and lta[0, 3] == lta.max() and lta[3, 3] == lta.max()


@pytest.mark.parametrize(
    ("change", "detail"),
    [
        ({"starts": []}, "starts: List should have at least 1 item"),
        ({"starts": [[0, 0], [1, 1]]}, "starts[1]: [1, 1] is an obstacle"),
        ({"starts": [[0, 0], [9, 0]]}, "starts[1]"),
        ({"goal": [1, 2]}, "goal"),
        ({"start": [0, 0]}, "start"),
    ],
)
def test_bad_requests_name_what_is_wrong(client, change, detail):
    body = {"grid": {"rows": ["....", ".##.", "...."]}, "starts": [[0, 0]], "goal": [2, 3]}
    r = client.post("/api/plan/many", json={**body, **change})
    assert r.status_code == 422 and detail in r.json()["detail"], r.text
