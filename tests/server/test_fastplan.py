"""neurofield.server.fastplan: ``POST /api/plan`` answered past FastAPI's routing gives exactly the
route's answer (status, headers, body), and everything it does not answer itself reaches
the route with the body intact."""

from __future__ import annotations

import base64
import http.client
import json

import numpy as np
import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from neurofield.core.maps import format_rows
from neurofield.server.app import create_app
from neurofield.server.fastplan import PlanShortcut
from serversupport import app_settings

from neurofield import core

SHORTCUT = {"content-type": "application/json"}
ROUTE = {"content-type": "application/json; charset=utf-8"}  # the shortcut passes it on
FREE = core.random_map((12, 12), 0.25, seed=3, keep_free=[(0, 0), (11, 11)])
ROWS = format_rows(FREE)
PACKED = {
    "shape": [12, 12],
    "packed": base64.b64encode(np.packbits(FREE.ravel(), bitorder="little").tobytes()).decode(),
}
PLAN = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [11, 11]}
BODIES = {
    "rows": PLAN,
    "packed": {**PLAN, "grid": PACKED},
    "lta": {**PLAN, "include_lta": True},
    "lta base64": {**PLAN, "include_lta": True, "lta_encoding": "base64"},
    "field": {**PLAN, "engine": "field", "metric": "chebyshev"},
    "goals": {**PLAN, "goal": [[11, 11], [0, 11]]},
    "cost": {**PLAN, "cost": np.ones((12, 12)).tolist(), "metric": "octile"},
    "unreachable": {"grid": {"rows": [".#.", ".#.", ".#."]}, "start": [0, 0], "goal": [0, 2]},
    "start on a wall": {**PLAN, "start": [0, 1] if not FREE[0, 1] else [1, 1]},
    "start outside": {**PLAN, "start": [0, 12]},
    "bad row": {**PLAN, "grid": {"rows": ["..", ".x"]}},
    "unknown parameter": {**PLAN, "wobble": 1},
    "bad metric": {**PLAN, "metric": "taxi"},
    "noise on astar": {**PLAN, "engine": "astar", "noise": {"selection_bits": 3}},
    "too big": {**PLAN, "grid": {"shape": [4096, 4096], "packed": ""}},
    "not an object": [1, 2],
}
MANY = {"grid": {"rows": ROWS}, "starts": [[0, 0]], "goal": [11, 11]}
PLANNED = {"rows", "packed", "lta", "lta base64", "field", "goals", "cost", "unreachable"}


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    data = tmp_path_factory.mktemp("fastplan") / "data"
    with TestClient(create_app(app_settings(data_dir=data, scene=False, demo=False))) as c:
        yield c


def answer(client, raw: bytes, headers: dict):
    r = client.post("/api/plan", content=raw, headers=headers)
    return r.status_code, sorted(r.headers.items()), r.content


def shortcut(client) -> PlanShortcut:
    layer = client.app.middleware_stack
    while not isinstance(layer, PlanShortcut):
        layer = layer.app
    return layer


@pytest.mark.parametrize("name", BODIES)
def test_the_shortcut_answers_as_the_route_does(client, name):
    raw = json.dumps(BODIES[name]).encode()
    ours = answer(client, raw, SHORTCUT)
    assert ours == answer(client, raw, ROUTE)
    assert (ours[0] == 200) == (name in PLANNED)
    if ours[0] == 200:
        assert json.loads(ours[2])["path"][0] == BODIES[name]["start"]
    else:
        assert set(json.loads(ours[2])) == {"detail"}


def test_the_shortcut_plans_itself_and_hands_the_rest_to_the_route(client):
    layer = shortcut(client)
    inner = layer.app
    calls = []

    async def counted(scope, receive, send):  # the app behind the shortcut
        calls.append(scope["path"])
        await inner(scope, receive, send)

    layer.app = counted
    try:
        assert client.post("/api/plan", json=PLAN).status_code == 200
        assert calls == []  # answered by the shortcut
        bad = client.post("/api/plan", json={**PLAN, "start": [0, 12]})
        assert bad.status_code == 422 and calls == ["/api/plan"]  # the route named it
        assert "start" in bad.json()["detail"]
        assert client.post("/api/plan", content=json.dumps(PLAN), headers=ROUTE).status_code == 200
        assert client.post("/api/plan/many", json=MANY).status_code == 200
        assert client.get("/api/plan").status_code == 405
        assert calls == ["/api/plan", "/api/plan", "/api/plan/many", "/api/plan"]
        wrong = client.post("/api/plan", content=b"grid", headers={"content-type": "text/plain"})
        assert wrong.status_code == 422 and len(calls) == 5
    finally:
        layer.app = inner


def _json():
    leaf = st.none() | st.booleans() | st.integers(-3, 20) | st.floats(-2, 30) | st.text(max_size=4)
    keys = st.sampled_from(["rows", "shape", "packed", "x"])
    return st.recursive(
        leaf,
        lambda c: st.lists(c, max_size=3) | st.dictionaries(keys, c, max_size=2),
        max_leaves=6,
    )


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    key=st.sampled_from(["grid", "start", "goal", "metric", "engine", "include_lta", "noise",
                         "cost", "periodic", "goal_tolerance", "lta_encoding", "replan"]),
    value=_json(),
    drop=st.booleans(),
)  # fmt: skip
def test_any_changed_body_gets_the_routes_answer(client, key, value, drop):
    body = dict(PLAN)
    if drop:
        body.pop(key, None)
    else:
        body[key] = value
    raw = json.dumps(body).encode()
    assert answer(client, raw, SHORTCUT) == answer(client, raw, ROUTE)


def test_over_real_http_the_shortcut_and_the_route_answer_alike(live_server):
    raw = json.dumps(PLAN).encode()
    out = []
    for headers in (SHORTCUT, ROUTE):
        conn = http.client.HTTPConnection("127.0.0.1", live_server.port, timeout=30)
        conn.request("POST", "/api/plan", body=raw, headers=headers)
        r = conn.getresponse()
        out.append((r.status, r.getheader("content-type"), r.getheader("content-length"), r.read()))
        conn.close()
    assert out[0] == out[1] and out[0][0] == 200
    assert json.loads(out[0][3])["reached"] is True
