"""What an outside probe sent (issue 10): each answer is a 4xx naming the field, never a 500,
never unbounded, and nothing is stored that cannot be read back."""

from __future__ import annotations

import json

import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from serversupport import app_settings

ROWS = ["....", ".##.", "....", "...."]


@pytest.fixture
def client(tmp_path):
    settings = app_settings(
        data_dir=tmp_path / "data", scene=False, demo=False, max_cells=64 * 64, max_step_ticks=500
    )
    with TestClient(create_app(settings)) as c:
        yield c


@pytest.fixture
def sid(client) -> str:
    body = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]}
    return client.post("/api/sessions", json=body).json()["id"]


def post_raw(client, path: str, body: bytes):
    return client.post(path, content=body, headers={"content-type": "application/json"})


def test_deep_json_and_huge_integers_are_malformed_json_not_utf8(client):
    r = post_raw(client, "/api/plan", b"[" * 5000 + b"]" * 5000)
    assert (r.status_code, r.json()) == (
        422,
        {"detail": "body: malformed JSON (nested too deeply)"},
    )
    r = post_raw(client, "/api/plan", b'{"start": ' + b"7" * 5000 + b"}")
    assert r.status_code == 422
    assert r.json() == {"detail": "body: malformed JSON (a number with more than 4300 digits)"}


@pytest.mark.parametrize("ctype", ["application/x-www-form-urlencoded", "text/plain"])
def test_json_sent_under_another_content_type_says_so(client, sid, ctype):
    # `curl -d '{...}'` without -H sends form-urlencoded: the answer said "Input should be a
    # valid dictionary or object to extract fields from", about a body that is one.
    detail = f"body: send JSON with content-type: application/json, not {ctype!r}"
    for path, body in (
        ("/api/plan", {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]}),  # raw body
        (f"/api/sessions/{sid}/step", {"ticks": 1}),  # FastAPI's own body parsing
        (f"/api/sessions/{sid}/paint", {"cells": [[1, 1]], "obstacle": True}),
    ):
        r = client.post(path, content=json.dumps(body).encode(), headers={"content-type": ctype})
        assert (r.status_code, r.json()) == (422, {"detail": detail}), path
    r = client.post(f"/api/sessions/{sid}/step", content=b'{"ticks": 1}')  # no content-type
    assert r.json()["detail"] == (
        "body: send JSON with content-type: application/json (none was sent)"
    )
    r = client.post(
        "/api/plan",
        content=b'["not", "an", "object"]',
        headers={"content-type": "application/json; charset=utf-8"},
    )
    assert (
        r.json()["detail"]
        == "body: Input should be a valid dictionary or object to extract fields from"
    )


def test_meta_that_get_could_never_return_is_refused_at_write_time(client):
    deep: dict = {"leaf": 1}
    for _ in range(400):
        deep = {"x": deep}
    r = client.put("/api/maps/deep", json={"grid": {"rows": ROWS}, "meta": deep})
    assert (r.status_code, r.json()) == (
        422,
        {"detail": "meta: nested 401 levels deep, more than 16"},
    )
    r = client.put("/api/maps/big", json={"grid": {"rows": ROWS}, "meta": {"s": "x" * 70_000}})
    assert (r.status_code, r.json()) == (
        422,
        {"detail": "meta: 70008 bytes as JSON, more than 65536"},
    )
    assert client.get("/api/maps/deep").status_code == 404
    ok = {"a": [{"b": [1, 2, {"c": None}]}]}
    assert client.put("/api/maps/ok", json={"grid": {"rows": ROWS}, "meta": ok}).status_code == 200
    assert client.get("/api/maps/ok").json()["meta"] == ok


@pytest.mark.parametrize(
    ("path", "body", "detail"),
    [
        ("play", {"fps": True}, "fps: Input should be a valid number"),
        ("step", {"ticks": True}, "ticks: Input should be a valid integer"),
        ("step", {"ticks": 2.5}, "ticks: Input should be a valid integer"),
        ("step", {"ticks": "2"}, "ticks: Input should be a valid integer"),
        ("random", {"density": False}, "density: Input should be a valid number"),
    ],
)
def test_booleans_are_not_numbers_over_rest_either(client, sid, path, body, detail):
    r = client.post(f"/api/sessions/{sid}/{path}", json=body)
    assert (r.status_code, r.json()) == (422, {"detail": detail})


def test_a_whole_number_written_as_a_float_is_an_integer(client, sid):
    """JSON has one number type and the document's ``integer`` admits 2.0 (JSON Schema):
    so does every integer field of a request body."""
    r = client.post(f"/api/sessions/{sid}/step", json={"ticks": 2.0})
    assert r.status_code == 200 and r.json()["tick"] == 2
    body = {"grid": {"rows": ROWS}, "start": [0.0, 0], "goal": [3, 3.0], "max_replans": 4.0}
    r = client.post("/api/plan", json=body)
    assert r.status_code == 200, r.text
    assert r.json()["path"][0] == [0, 0] and r.json()["path"][-1] == [3, 3]


def test_booleans_are_not_cells_and_numbers_are_not_flags(client):
    body = {"grid": {"rows": ROWS}, "start": [True, False], "goal": [3, 3]}
    r = client.post("/api/plan", json=body)
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "start[0]: Input should be a valid integer; start[1]: Input should be a valid integer"
    )
    r = client.post("/api/plan", json={**body, "start": [0, 0], "corner_cutting": 1})
    assert (r.status_code, r.json()["detail"]) == (
        422,
        "corner_cutting: Input should be a valid boolean",
    )


def test_ticks_over_the_limit_are_422_never_an_overflow_500(client, sid):
    for path, key in (("step", "ticks"), ("run", "max_ticks")):
        for value in (2**63, 10**9, 100_001):
            r = client.post(f"/api/sessions/{sid}/{path}", json={key: value})
            assert r.status_code == 422, (path, value)
            assert r.json()["detail"] == f"{key}: Input should be less than or equal to 100000"
        r = client.post(f"/api/sessions/{sid}/{path}", json={key: 501})  # the settings' limit
        assert (r.status_code, r.json()["detail"]) == (422, f"{key}: must be at most 500, got 501")
    assert client.get(f"/api/sessions/{sid}").json()["tick"] == 0


def test_the_openapi_schema_states_the_row_pattern_the_tick_limit_and_grid_or_map(client):
    schemas = client.get("/openapi.json").json()["components"]["schemas"]
    rows = schemas["Grid"]["properties"]["rows"]["anyOf"][0]  # rows, or a packed grid
    assert rows["items"]["pattern"] == "^[.#@]+$"
    assert [sorted(form["required"]) for form in schemas["Grid"]["oneOf"]] == [
        ["rows"],
        ["packed", "shape"],
    ]
    # this server's limit (max_step_ticks=500), not the largest any settings allow
    assert schemas["StepRequest"]["properties"]["ticks"]["maximum"] == 500
    max_ticks = schemas["RunRequest"]["properties"]["max_ticks"]["anyOf"][0]
    assert max_ticks["maximum"] == 500
    assert schemas["SessionCreate"]["oneOf"] == [
        {"required": ["grid"], "not": {"required": ["map"]}},
        {"required": ["map"], "not": {"required": ["grid"]}},
    ]
