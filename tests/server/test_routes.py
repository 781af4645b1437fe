"""REST routes through Starlette's TestClient: status codes, bodies and `detail`s."""

from __future__ import annotations

import base64
import importlib.metadata
import itertools
import re

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.core.maps import format_rows, parse_rows
from neurofield.server import wire
from neurofield.server.app import create_app
from neurofield.server.db import Database
from neurofield.server.settings import Settings
from serversupport import app_settings, hop_distance

from neurofield import core

ROWS = ["....", ".##.", "....", "...."]
BUILTINS = [("building-3d", True), ("paper-demo", True), ("torus-demo", True)]
# The library's table before N-D maps (no shape column): old files still open.
OLD_SCHEMA = """
CREATE TABLE maps (
    name TEXT PRIMARY KEY, height INTEGER NOT NULL, width INTEGER NOT NULL,
    free BLOB NOT NULL, start TEXT, goal TEXT, meta TEXT NOT NULL,
    created REAL NOT NULL, updated REAL NOT NULL
)
"""


@pytest.fixture
def settings(tmp_path) -> Settings:
    return app_settings(
        data_dir=tmp_path / "data",
        scene=False,
        demo=False,
        max_sessions=4,
        max_cells=64 * 64,
        max_body_bytes=64 * 1024,
        max_step_ticks=500,
    )


@pytest.fixture
def client(settings):
    with TestClient(create_app(settings)) as c:
        yield c


def new_session(client, rows=ROWS, start=(0, 0), goal=(3, 3), **extra) -> dict:
    body = {"grid": {"rows": rows}, "start": list(start), "goal": list(goal), **extra}
    r = client.post("/api/sessions", json=body)
    assert r.status_code == 201, r.text
    return r.json()


SQRT2 = 2**0.5


# -- health, config, page ------------------------------------------------------------
def test_health_and_config_report_version_and_limits(client, settings):
    version = importlib.metadata.version("neurofield")
    health = client.get("/api/health").json()
    idle = {"running": 0, "queued": 0}
    assert health == {  # warm-up off, no plan in either lane
        "status": "ok",
        "version": version,
        "warm_up": {},
        "plans": {"small": idle, "big": idle},
    }
    config = client.get("/api/config").json()
    assert config == {  # contract C1, literally
        "version": version,
        "viser_port": None,
        "limits": {
            "max_cells": 4096,
            "max_sessions": 4,
            "max_body_bytes": 65536,
            "max_step_ticks": 500,
            "max_side": 65535,
            "max_ndim": 4,
            "arm_max_links": 3,
            "arm_session_links": 2,
            "arm_max_resolution": 720,
            "arm_max_cells": 2_097_152,
            "arm_max_obstacles": 64,
        },
        "metrics": ["chebyshev", "octile", "manhattan", "diagonal"],
        "kernels": {
            "chebyshev": [[1.0, 1.0, 1.0], [1.0, None, 1.0], [1.0, 1.0, 1.0]],
            "octile": [[SQRT2, 1.0, SQRT2], [1.0, None, 1.0], [SQRT2, 1.0, SQRT2]],
            "manhattan": [[None, 1.0, None], [1.0, None, 1.0], [None, 1.0, None]],
            "diagonal": [[1.0, 3.0, 1.0], [3.0, None, 3.0], [1.0, 3.0, 1.0]],
        },
        "engines": ["auto", "field", "relaxation", "exact", "astar"],
        "selections": ["argmax", "maxnet"],
        "lta_noise_models": ["state", "state_positive", "readout"],
        "defaults": {
            "metric": "chebyshev",
            "corner_cutting": True,
            "inhibition": 18.0,
            "disturbance": 1.0,
            "engine": "auto",
            "selection": "argmax",
            "noise": {
                "selection_bits": None,
                "lta_bits": None,
                "lta_model": "state",
                "sta_bits": None,
                "seed": None,
            },
            "replan": False,
            "max_replans": 10,
            "goal_tolerance": None,
            "nearest_reachable": False,
        },
        "ranges": {
            "selection_bits": {"min": -4, "max": 8, "step": 0.5, "initial": 2},
            "lta_bits": {"min": 0, "max": 8, "step": 0.5, "initial": 4},
            "sta_bits": {"min": -4, "max": 8, "step": 0.5, "initial": 4},
            "inhibition": {"min": 1, "max": 40, "step": 0.5},
            "disturbance": {"min": 0.05, "max": 1, "step": 0.05},
            "fps": {"min": 1, "max": 120},
        },
        "inhibition_bound": {"formula": "A >= 3^N - 1 + 2y", "ndim": 2, "value": 10.0},
        "inhibition_by_ndim": {
            "2": {"bound": 10.0, "default": 18.0, "range": {"min": 1, "max": 40, "step": 0.5}},
            "3": {"bound": 28.0, "default": 54.0, "range": {"min": 1, "max": 120, "step": 0.5}},
        },
        "map_name_pattern": "^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$",
        "builtin_maps": ["building-3d", "paper-demo", "torus-demo"],
    }


def test_a_new_session_gets_exactly_the_configured_defaults(client):
    defaults = client.get("/api/config").json()["defaults"]
    assert new_session(client)["params"] == defaults


def test_index_serves_the_page_and_static_files(tmp_path):
    static = tmp_path / "static"
    (static / "js").mkdir(parents=True)
    (static / "index.html").write_text("<!doctype html><title>nf</title>")
    (static / "js" / "main.js").write_text("export const x = 1;")
    s = app_settings(data_dir=tmp_path / "d", static_dir=static, scene=False, demo=False)
    with TestClient(create_app(s)) as c:
        page = c.get("/")
        assert page.status_code == 200 and "<title>nf</title>" in page.text
        js = c.get("/static/js/main.js")
        assert js.status_code == 200 and js.text == "export const x = 1;"
        assert c.get("/static/nope.js").status_code == 404


def test_api_docs_load_their_scripts_from_this_server_not_a_cdn(client):
    for page in ("/docs", "/redoc"):
        html = client.get(page)
        assert html.status_code == 200
        urls = re.findall(r'(?:src|href)="([^"]+)"', html.text)
        assert urls, page
        for url in urls:
            assert url.startswith("/"), f"{page} loads {url} from elsewhere"
            assert client.get(url).status_code == 200, url
        assert re.search(r"https?://", html.text) is None


# -- /api/plan -----------------------------------------------------------------------
def test_plan_returns_a_shortest_path_around_the_obstacle(client):
    r = client.post("/api/plan", json={"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]})
    assert r.status_code == 200
    body = r.json()
    assert body["reached"] is True
    assert body["path"][0] == [0, 0] and body["path"][-1] == [3, 3]
    assert body["cost"] == 4.0 == len(body["path"]) - 1
    free = parse_rows(ROWS)
    assert all(free[r_, c_] for r_, c_ in body["path"])
    assert body["stop"] == [3, 3] and body["reason"] is None and body["replans"] == 0
    assert "lta" not in body


def test_plan_with_include_lta_returns_the_hop_distance_field(client):
    body = {
        "grid": {"rows": ROWS},
        "start": [0, 0],
        "goal": [3, 3],
        "include_lta": True,
        "engine": "field",
    }
    r = client.post("/api/plan", json=body)
    assert r.status_code == 200
    out = r.json()
    assert out["engine"] == "field"
    lta = np.array([[np.nan if v is None else v for v in row] for row in out["lta"]])
    rho = hop_distance(parse_rows(ROWS), (3, 3))
    n = out["ticks"]
    free = parse_rows(ROWS)
    np.testing.assert_array_equal(lta[free], np.maximum(0, n - rho)[free])


def test_plan_answers_say_why_the_engine_was_chosen(client):
    base = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]}
    out = client.post("/api/plan", json=base).json()
    assert out["engine"] == "astar" and out["warnings"] == [] and out["ticks"] == 5
    assert out["engine_reason"] == (
        "auto chose astar: no LTA was asked for (include_lta false) and no noise or "
        "MAXNET needs one, so A* from the start finds an optimal path touching far "
        "fewer cells than a whole distance field"
    )
    with_lta = client.post("/api/plan", json={**base, "include_lta": True}).json()
    assert with_lta["engine"] == "exact" and len(with_lta["lta"]) == len(ROWS)
    assert (with_lta["cost"], with_lta["ticks"]) == (out["cost"], out["ticks"])
    out = with_lta
    assert out["engine_reason"] == (
        "auto chose exact: without STA noise or state LTA noise the field's LTA is "
        "max(0, n - hops) exactly, so a BFS gives the same LTA, ticks and path, faster "
        "(no wave needs to run)"
    )
    out = client.post("/api/plan", json={**base, "noise": {"sta_bits": 30, "seed": 1}}).json()
    assert out["engine"] == "field"
    assert out["engine_reason"] == (
        "auto chose the field: STA noise acts inside the field's dynamics (Eq. 4-5), so "
        "only the field itself gives its LTA"
    )
    out = client.post("/api/plan", json={**base, "engine": "relaxation"}).json()
    assert out["engine"] == "relaxation"
    assert out["engine_reason"] == "engine 'relaxation' was asked for"
    out = client.post("/api/plan", json={**base, "metric": "octile", "include_lta": True}).json()
    assert out["engine_reason"].startswith("auto chose exact: without STA noise or state LTA")
    assert "lta = -cost" in out["engine_reason"]


def test_inhibition_below_the_bound_is_warned_in_session_and_plan_answers(client):
    sid = new_session(client)["id"]
    assert client.get(f"/api/sessions/{sid}").json()["warnings"] == []
    warning = (
        "inhibition: A = 5 is below the period-2 bound 3^2 - 1 + 2y = 10; neurons can stay "
        "on and the LTA can be wrong"
    )
    r = client.patch(f"/api/sessions/{sid}", json={"params": {"inhibition": 5, "engine": "field"}})
    assert r.status_code == 200 and r.json()["warnings"] == [warning]
    assert client.get("/api/sessions").json()[0]["warnings"] == [warning]
    plan = client.post(f"/api/sessions/{sid}/path").json()
    assert plan["engine"] == "field" and plan["warnings"] == [warning]
    assert plan["engine_reason"].startswith("field, tick ")
    assert "(engine 'field' was asked for;" in plan["engine_reason"]
    r = client.patch(f"/api/sessions/{sid}", json={"params": {"inhibition": 10}})
    assert r.json()["warnings"] == []


def test_plan_on_unreachable_goal_is_a_result_not_an_error(client):
    rows = ["..#..", "..#..", "..#.."]
    r = client.post("/api/plan", json={"grid": {"rows": rows}, "start": [0, 0], "goal": [0, 4]})
    assert r.status_code == 200
    assert r.json()["reached"] is False
    assert r.json()["reason"] == "goal is not reachable from start"


@pytest.mark.parametrize(
    ("patch", "status", "detail"),
    [
        (
            {"grid": {"rows": ["....", ".##", "....", "...."]}},
            422,
            "grid.rows: row 1 has 3 cells, row 0 has 4",
        ),
        (
            {"grid": {"rows": ["....", ".x..", "....", "...."]}},
            422,
            "grid.rows: row 1, column 1: unknown character 'x'",
        ),
        ({"grid": {"rows": []}}, 422, "grid.rows: List should have at least 1 item"),
        ({"start": [1, 1]}, 422, "start: [1, 1] is an obstacle"),
        ({"goal": [9, 0]}, 422, "goal: [9, 0] is outside the 4x4 grid"),
        ({"start": [0]}, 422, "start: expected [row, col], got [0]"),
        ({"start": [0, 0, 0]}, 422, "start: expected [row, col], got [0, 0, 0]"),
        ({"start": [-1, 0]}, 422, "start[0]: Input should be greater than or equal to 0"),
        ({"metric": "euclid"}, 422, "metric: Input should be 'chebyshev'"),
        (
            {"metric": {"kernel": [[1, 1], [1, 0, 1], [1, 1, 1]]}},
            422,
            "metric.kernel[0]: List should have at least 3 items",
        ),
        ({"engine": "magic"}, 422, "engine: Input should be 'auto', 'field'"),
        (
            {"noise": {"selection_bits": 100}},
            422,
            "noise.selection_bits: Input should be less than or equal to 64",
        ),
        (
            {"noise": {"lta_model": "both"}},
            422,
            "noise.lta_model: Input should be 'state', 'state_positive' or 'readout'",
        ),
        ({"noise": {"seed": -3}}, 422, "noise.seed: Input should be greater than or equal to 0"),
        ({"max_replans": -1}, 422, "max_replans: Input should be greater than or equal to 0"),
        ({"colour": "red"}, 422, "colour: Extra inputs are not permitted"),
        (
            {"grid": {"rows": ["." * 65] * 64}},
            413,
            "grid: 64x65 = 4160 cells is over the limit of 4096 cells",
        ),
    ],
)
def test_plan_rejects_bad_input_naming_the_field(client, patch, status, detail):
    body = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3], **patch}
    r = client.post("/api/plan", json=body)
    assert r.status_code == status, r.text
    assert r.json()["detail"].startswith(detail), r.json()["detail"]


def test_plan_rejects_malformed_json_and_missing_fields(client):
    r = client.post("/api/plan", content=b'{"grid": ', headers={"content-type": "application/json"})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("body: malformed JSON")
    r = client.post("/api/plan", json={"grid": {"rows": ROWS}})
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "start: required: a cell (one index per axis), or start_xy in metres"
    )


def test_oversize_body_is_refused_with_413_before_parsing(client):
    big = {"grid": {"rows": ["." * 60] * 60}, "start": [0, 0], "goal": [1, 1], "pad": "x" * 70_000}
    r = client.post("/api/plan", json=big)
    assert r.status_code == 413
    assert r.json()["detail"].endswith("is over the limit of 65536 bytes")


def test_oversize_chunked_body_without_content_length_is_refused_with_413(client):
    def chunks():
        yield b'{"grid": {"rows": ["'
        for _ in range(100):
            yield b"." * 1000

    r = client.post("/api/plan", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413
    assert r.json()["detail"] == "body: over the limit of 65536 bytes"


def test_custom_kernel_with_forbidden_diagonals_behaves_like_manhattan(client):
    kernel = [[None, 1, None], [1, 0, 1], [None, 1, None]]
    r = client.post(
        "/api/plan",
        json={
            "grid": {"rows": ["...", "...", "..."]},
            "start": [0, 0],
            "goal": [2, 2],
            "metric": {"kernel": kernel},
        },
    )
    assert r.status_code == 200, r.text
    assert r.json()["cost"] == 4.0


# -- sessions --------------------------------------------------------------------------
def test_session_create_get_list_delete(client):
    s = new_session(client)
    assert s["height"] == 4 and s["width"] == 4 and s["grid"] == {"rows": ROWS}
    assert s["start"] == [0, 0] and s["goal"] == [3, 3] and s["tick"] == 0
    assert s["params"]["metric"] == "chebyshev" and s["params"]["inhibition"] == 18.0
    assert s["params"]["noise"]["lta_model"] == "state"
    assert len(s["id"]) >= 20
    assert client.get(f"/api/sessions/{s['id']}").json() == s
    listed = client.get("/api/sessions").json()
    assert [x["id"] for x in listed] == [s["id"]] and "grid" not in listed[0]
    assert client.delete(f"/api/sessions/{s['id']}").status_code == 204
    r = client.get(f"/api/sessions/{s['id']}")
    assert r.status_code == 404
    assert r.json()["detail"] == f"session: no session with id {s['id']!r}"
    assert client.delete(f"/api/sessions/{s['id']}").status_code == 404


def test_session_step_follows_the_closed_form_tick_by_tick(client):
    s = new_session(client)
    free = parse_rows(ROWS)
    rho = hop_distance(free, (3, 3))
    for n in range(1, 9):
        r = client.post(f"/api/sessions/{s['id']}/step", json={"ticks": 1})
        assert r.status_code == 200
        assert r.json()["tick"] == n
        expected = free & (rho >= 0) & (rho < n) & ((n - 1 - rho) % 2 == 0)
        assert r.json()["active_count"] == int(expected.sum())
        lta = np.array(client.get(f"/api/sessions/{s['id']}/lta").json()["lta"])
        np.testing.assert_array_equal(lta[free], np.maximum(0, n - rho)[free])


def test_lta_comes_as_json_rows_or_packed_float32_alike(client, monkeypatch):
    monkeypatch.setattr(wire, "LTA_ROWS_PER_CHUNK", 3)  # several chunks even on 64x64
    monkeypatch.setattr(wire, "LTA_CELLS_PER_CHUNK", 3 * 10)
    rows = ["." * 64] * 64
    s = new_session(client, rows=rows, start=(0, 0), goal=(40, 17))
    client.post(f"/api/sessions/{s['id']}/step", json={"ticks": 30})
    plain = client.get(f"/api/sessions/{s['id']}/lta").json()
    packed = client.get(f"/api/sessions/{s['id']}/lta", params={"encoding": "base64"}).json()
    assert {k: plain[k] for k in ("tick", "height", "width")} == {
        "tick": 30,
        "height": 64,
        "width": 64,
    }
    assert {k: packed[k] for k in ("tick", "height", "width", "encoding", "dtype")} == {
        "tick": 30,
        "height": 64,
        "width": 64,
        "encoding": "base64",
        "dtype": "<f4",
    }
    values = np.frombuffer(base64.b64decode(packed["lta"]), dtype="<f4").reshape(64, 64)
    rr, cc = np.mgrid[0:64, 0:64]
    rho = np.maximum(abs(rr - 40), abs(cc - 17))
    np.testing.assert_array_equal(np.array(plain["lta"]), np.maximum(0, 30 - rho))
    np.testing.assert_array_equal(values, np.maximum(0, 30 - rho))
    r = client.get(f"/api/sessions/{s['id']}/lta", params={"encoding": "png"})
    assert r.status_code == 422 and r.json()["detail"].startswith("encoding: Input should be")


def test_session_run_stops_when_the_start_neuron_fires(client):
    s = new_session(client)
    r = client.post(f"/api/sessions/{s['id']}/run")
    assert r.status_code == 200
    rho = hop_distance(parse_rows(ROWS), (3, 3))
    assert r.json()["tick"] == rho[0, 0] + 1 == r.json()["reached_tick"]
    assert r.json()["start_active"] is True


def test_paint_keeps_the_wave_going_and_rejects_painting_start_or_goal(client):
    s = new_session(client)
    sid = s["id"]
    client.post(f"/api/sessions/{sid}/step", json={"ticks": 3})
    r = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[0, 3], [2, 2]]})
    assert r.status_code == 200 and r.json()["tick"] == 3 and r.json()["settled"] is False
    assert client.get(f"/api/sessions/{sid}").json()["grid"]["rows"] == [
        "...#",
        ".##.",
        "..#.",
        "....",
    ]
    r = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[3, 3]]})
    assert r.status_code == 422
    assert r.json()["detail"] == (
        "cells: [3, 3] is the goal; move the goal before painting an obstacle there"
    )
    r = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[1, 1], [4, 0]]})
    assert r.status_code == 422 and r.json()["detail"] == "cells: [4, 0] is outside the 4x4 grid"
    # a rejected paint changed nothing, not even the cells before the bad one
    assert client.get(f"/api/sessions/{sid}").json()["grid"]["rows"][1] == ".##."
    r = client.post(f"/api/sessions/{sid}/paint", json={"cells": [[1, 1]], "obstacle": False})
    assert r.status_code == 200
    assert client.get(f"/api/sessions/{sid}").json()["grid"]["rows"][1] == "..#."


def test_patch_changes_goal_and_params_and_rejects_bad_values_atomically(client):
    sid = new_session(client)["id"]
    client.post(f"/api/sessions/{sid}/step", json={"ticks": 2})
    r = client.patch(
        f"/api/sessions/{sid}", json={"goal": [3, 0], "params": {"noise": {"seed": 5}}}
    )
    assert r.status_code == 200
    out = r.json()
    assert out["goal"] == [3, 0] and out["tick"] == 0
    assert out["params"]["noise"]["seed"] == 5 and out["params"]["metric"] == "chebyshev"
    r = client.patch(f"/api/sessions/{sid}", json={"goal": [1, 2], "params": {"engine": "x"}})
    assert r.status_code == 422 and r.json()["detail"].startswith("params.engine:")
    r = client.patch(f"/api/sessions/{sid}", json={"goal": [1, 2]})
    assert r.status_code == 422 and r.json()["detail"] == "goal: [1, 2] is an obstacle"
    assert client.get(f"/api/sessions/{sid}").json()["goal"] == [3, 0]
    r = client.patch(f"/api/sessions/{sid}", json={"start": None})
    assert r.status_code == 200 and r.json()["start"] is None
    r = client.post(f"/api/sessions/{sid}/run")
    assert r.status_code == 422
    assert r.json()["detail"] == "start: the session has no start; set one first (PATCH start)"


def test_session_path_matches_the_stateless_plan(client):
    sid = new_session(client)["id"]
    a = client.post(f"/api/sessions/{sid}/path").json()
    # a session climbs the field its views show: a stateless plan with the field engine
    b = client.post(
        "/api/plan",
        json={"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3], "engine": "field"},
    ).json()
    assert a.pop("engine_reason").startswith(f"field, tick {b['ticks']}: the session's own")
    # the session's answer adds what the page's Stats show: length, time and work
    figures = {k: a.pop(k) for k in ("length", "seconds", "work")}
    moves = [(abs(p[0] - q[0]), abs(p[1] - q[1])) for p, q in itertools.pairwise(b["path"])]
    assert moves and all(max(m) == 1 for m in moves)
    want = sum(2**0.5 if m == (1, 1) else 1.0 for m in moves)
    assert figures["length"] == pytest.approx(want) and figures["seconds"] >= 0
    assert figures["work"] == {"unit": "ticks", "count": b["ticks"]}
    assert b.pop("engine_reason") == "engine 'field' was asked for" and a == b


def test_random_obstacles_are_seeded_and_keep_start_and_goal_free(client):
    sid = new_session(client, rows=["." * 20] * 20, start=(0, 0), goal=(19, 19))["id"]
    a = client.post(f"/api/sessions/{sid}/random", json={"density": 0.3, "seed": 4}).json()
    b = client.post(f"/api/sessions/{sid}/random", json={"density": 0.3, "seed": 4}).json()
    assert a["grid"] == b["grid"] and a["tick"] == 0
    free = parse_rows(a["grid"]["rows"])
    assert free[0, 0] and free[19, 19] and 0.15 < 1 - free.mean() < 0.45
    c = client.post(
        f"/api/sessions/{sid}/random", json={"density": 0.0, "height": 5, "width": 7}
    ).json()
    assert (c["height"], c["width"]) == (5, 7) and c["grid"]["rows"] == ["......."] * 5
    r = client.post(f"/api/sessions/{sid}/random", json={"density": 1.5})
    assert r.status_code == 422
    assert r.json()["detail"] == "density: Input should be less than or equal to 0.95"


def test_too_large_is_413_from_every_route(client):
    sid = new_session(client)["id"]
    big = {"rows": ["." * 65] * 64}  # 4160 cells > max_cells 4096
    detail = "grid: 64x65 = 4160 cells is over the limit of 4096 cells"
    for method, path, body in [
        ("POST", "/api/plan", {"grid": big, "start": [0, 0], "goal": [1, 1]}),
        ("POST", "/api/sessions", {"grid": big}),
        ("PATCH", f"/api/sessions/{sid}", {"grid": big}),
        ("PUT", "/api/maps/big", {"grid": big}),
    ]:
        r = client.request(method, path, json=body)
        assert (r.status_code, r.json()["detail"]) == (413, detail), path
    r = client.post(f"/api/sessions/{sid}/random", json={"density": 0.1, "height": 2000})
    assert r.status_code == 413  # was 422 while every other route said 413
    assert r.json()["detail"] == "height: 2000x4 = 8000 cells is over the limit of 4096 cells"


def test_step_limits_and_unknown_sessions(client):
    sid = new_session(client)["id"]
    r = client.post(f"/api/sessions/{sid}/step", json={"ticks": 501})
    assert r.status_code == 422 and r.json()["detail"] == "ticks: must be at most 500, got 501"
    r = client.post(f"/api/sessions/{sid}/step", json={"ticks": 0})
    assert r.status_code == 422
    assert r.json()["detail"] == "ticks: Input should be greater than or equal to 1"
    for method, path in [
        ("post", "step"),
        ("post", "run"),
        ("post", "reset"),
        ("get", "lta"),
        ("post", "path"),
    ]:
        r = getattr(client, method)(f"/api/sessions/nope/{path}")
        assert r.status_code == 404 and r.json()["detail"] == "session: no session with id 'nope'"


def test_session_limit_gives_429_and_cell_limit_413(client):
    for _ in range(4):
        new_session(client)
    r = client.post("/api/sessions", json={"grid": {"rows": ROWS}})
    assert r.status_code == 429
    assert r.json()["detail"] == ("sessions: the limit of 4 sessions is reached; delete one first")
    for s in client.get("/api/sessions").json():
        client.delete(f"/api/sessions/{s['id']}")
    r = client.post("/api/sessions", json={"grid": {"rows": ["." * 100] * 50}})
    assert r.status_code == 413
    assert r.json()["detail"] == "grid: 50x100 = 5000 cells is over the limit of 4096 cells"
    r = client.post("/api/sessions", json={"grid": {"rows": ROWS}, "map": "x"})
    assert r.status_code == 422
    assert r.json()["detail"] == "grid: give exactly one of `grid` and `map`"


def test_idle_sessions_are_evicted_after_the_ttl(client):
    sid = new_session(client)["id"]
    manager = client.app.state.sessions
    session = manager.get(sid)
    assert manager.evict_idle(now=session.last_active + 10) == []
    assert manager.evict_idle(now=session.last_active + 3601) == [sid]
    assert client.get(f"/api/sessions/{sid}").status_code == 404


# -- map library -------------------------------------------------------------------------
def test_map_library_put_get_list_delete(client):
    body = {"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3], "meta": {"by": "test"}}
    r = client.put("/api/maps/room-1", json=body)
    assert r.status_code == 200
    assert r.json()["name"] == "room-1" and (r.json()["height"], r.json()["width"]) == (4, 4)
    got = client.get("/api/maps/room-1").json()
    assert got["grid"] == {"rows": ROWS} and got["start"] == [0, 0] and got["goal"] == [3, 3]
    assert got["meta"] == {"by": "test"} and got["builtin"] is False
    assert [(m["name"], m["builtin"]) for m in client.get("/api/maps").json()] == [
        *BUILTINS[:2],
        ("room-1", False),
        BUILTINS[2],
    ]
    rows2 = format_rows(np.ones((2, 3), dtype=bool))
    client.put("/api/maps/room-1", json={"grid": {"rows": rows2}})
    assert client.get("/api/maps/room-1").json()["grid"]["rows"] == ["...", "..."]
    assert client.delete("/api/maps/room-1").status_code == 204
    r = client.get("/api/maps/room-1")
    assert r.status_code == 404 and r.json()["detail"] == "map: no map named 'room-1'"


def test_map_names_and_cells_are_validated(client):
    r = client.put("/api/maps/-bad", json={"grid": {"rows": ROWS}})
    assert r.status_code == 422 and r.json()["detail"].startswith("name: String should match")
    r = client.put("/api/maps/ok", json={"grid": {"rows": ROWS}, "goal": [1, 2]})
    assert r.status_code == 422 and r.json()["detail"] == "goal: [1, 2] is an obstacle"
    assert [m["name"] for m in client.get("/api/maps").json()] == [n for n, _ in BUILTINS]
    assert client.delete("/api/maps/ghost").status_code == 404


def test_session_from_a_library_map_takes_its_start_and_goal(client):
    client.put("/api/maps/m", json={"grid": {"rows": ROWS}, "start": [0, 0], "goal": [3, 3]})
    r = client.post("/api/sessions", json={"map": "m"})
    assert r.status_code == 201 and r.json()["goal"] == [3, 3] and r.json()["start"] == [0, 0]
    r = client.post("/api/sessions", json={"map": "missing"})
    assert r.status_code == 404 and r.json()["detail"] == "map: no map named 'missing'"


def test_every_start_opens_a_session_on_the_builtin_paper_demo(tmp_path):
    s = app_settings(data_dir=tmp_path / "d", scene=False)
    free, start, goal = core.paper_setup(seed=0)
    for _ in range(2):  # the demo is built from core.paper_setup on every start
        with TestClient(create_app(s)) as c:
            maps = c.get("/api/maps").json()
            info = {"updated": 0.0, "builtin": True}
            assert maps == [
                {"name": "building-3d", "shape": [12, 32, 40], "height": 32, "width": 40, **info},
                {"name": "paper-demo", "shape": [100, 100], "height": 100, "width": 100, **info},
                {"name": "torus-demo", "shape": [40, 60], "height": 40, "width": 60, **info},
            ]
            demo = c.get("/api/maps/paper-demo").json()
            assert demo["grid"]["rows"] == format_rows(free)
            assert (demo["start"], demo["goal"]) == ([10, 90], [70, 10])
            sessions = c.get("/api/sessions").json()
            assert len(sessions) == 1 and sessions[0]["goal"] == list(goal)
            assert sessions[0]["start"] == list(start)
            assert c.delete("/api/maps/paper-demo").status_code == 409


def test_a_stored_paper_demo_from_an_older_version_is_dropped_or_kept_renamed(tmp_path):
    free, _, _ = core.paper_setup(seed=0)
    changed = free.copy()
    changed[0, 0] = False
    for grid, kept in ((free, None), (changed, "paper-demo-saved")):
        data = tmp_path / ("same" if kept is None else "changed")
        db = Database(data / "neurofield.sqlite3")
        with db.connection() as conn:  # the old layout: the demo was an ordinary row
            conn.execute(OLD_SCHEMA)
            conn.execute(
                "INSERT INTO maps VALUES ('paper-demo', 100, 100, ?, '[10, 90]', '[70, 10]',"
                " '{}', 1.0, 1.0)",
                (np.packbits(grid.ravel(), bitorder="little").tobytes(),),
            )
        db.close()
        with TestClient(create_app(app_settings(data_dir=data, scene=False, demo=False))) as c:
            names = [m["name"] for m in c.get("/api/maps").json() if not m["builtin"]]
            assert names == ([] if kept is None else [kept])
            assert c.get("/api/maps/paper-demo").json()["grid"]["rows"] == format_rows(free)
            if kept is not None:
                assert c.get(f"/api/maps/{kept}").json()["grid"]["rows"] == format_rows(changed)


def test_big_sessions_and_maps_are_answered_as_before_in_pieces(tmp_path, monkeypatch):
    # The grid of a big session or map was turned into text and JSON on the event loop
    # (FastAPI renders a response_model there): a 4096² GET held it ~0.4 s. Above
    # STREAM_CELLS the rows now go out in pieces built off the loop; the answer is the same.
    from neurofield.server import pieces
    from neurofield.server.schemas import MapOut, SessionOut

    monkeypatch.setattr(pieces, "STREAM_CELLS", 100)
    monkeypatch.setattr(pieces, "ROWS_PIECE_BYTES", 64)
    free = np.random.default_rng(3).random((40, 30)) < 0.8
    free[0, 0] = free[39, 29] = True
    s = app_settings(data_dir=tmp_path / "d", scene=False, demo=False)
    with TestClient(create_app(s)) as c:
        body = {"grid": {"rows": format_rows(free)}, "start": [0, 0], "goal": [39, 29]}
        sid = c.post("/api/sessions", json=body).json()["id"]
        r = c.get(f"/api/sessions/{sid}")
        assert r.status_code == 200 and "content-length" not in r.headers  # streamed
        got = r.json()
        assert got["grid"] == {"rows": format_rows(free)}
        assert got == SessionOut.model_validate(got).model_dump(mode="json")
        monkeypatch.setattr(pieces, "STREAM_CELLS", 1 << 30)
        whole = c.get(f"/api/sessions/{sid}")
        assert "content-length" in whole.headers and whole.json() == got  # as before
        monkeypatch.setattr(pieces, "STREAM_CELLS", 100)
        assert c.get(f"/api/sessions/{sid}?grid=packed").json()["grid"]["shape"] == [40, 30]
        for method, path, extra in (  # every answer with the session's grid
            ("POST", "/api/sessions", body),
            ("PATCH", f"/api/sessions/{sid}", {"goal": [0, 0], "start": [39, 29]}),
            ("POST", f"/api/sessions/{sid}/random", {"density": 0.2, "seed": 4}),
            ("POST", f"/api/sessions/{sid}/inflate", {"inflation_radius": 1.0}),
        ):
            r = c.request(method, path, json=extra)
            assert r.status_code in (200, 201) and "content-length" not in r.headers, path
            answer = r.json()
            monkeypatch.setattr(pieces, "STREAM_CELLS", 1 << 30)
            again = c.get(f"/api/sessions/{answer['id']}").json()
            monkeypatch.setattr(pieces, "STREAM_CELLS", 100)
            assert {**answer, "tick": 0} == {**again, "tick": 0}, path
        assert again["has_cost"] and again["cost"]["dtype"] == "float32"  # inflate's layer
        r = c.get(f"/api/sessions/{sid}")  # rows and cost layer both streamed
        assert "content-length" not in r.headers and r.json() == again
        small = c.post("/api/sessions", json={"grid": {"rows": ["..", ".."]}}).json()["id"]
        r = c.get(f"/api/sessions/{small}")
        assert "content-length" in r.headers and r.json()["grid"]["rows"] == ["..", ".."]
        assert c.get("/api/sessions/nope").status_code == 404
        assert c.get(f"/api/sessions/{sid}?grid=bits").status_code == 422

        c.put("/api/maps/big", json={**body, "meta": {"grid": {"rows": ["."]}}})
        r = c.get("/api/maps/big")
        assert r.status_code == 200 and "content-length" not in r.headers
        got = r.json()
        assert got["grid"]["rows"] == format_rows(free)
        assert got["meta"] == {"grid": {"rows": ["."]}}  # the marker in meta stays meta
        assert got == MapOut.model_validate(got).model_dump(mode="json")
        monkeypatch.setattr(pieces, "STREAM_CELLS", 1 << 30)
        assert c.get("/api/maps/big").json() == got


@pytest.mark.parametrize(
    ("path", "allowed"),
    [
        ("/api/sessions", "GET, POST"),
        ("/api/sessions/abc", "DELETE, GET, PATCH"),
        ("/api/sessions/abc/movers", "DELETE, POST"),
        ("/api/maps/somewhere", "DELETE, GET, PUT"),
        ("/api/plan", "POST"),
    ],
)
def test_a_405_allows_every_method_the_path_documents(client, path, allowed):
    r = client.options(path)
    assert r.status_code == 405
    assert r.headers["allow"] == allowed
    assert r.json()["detail"] == f"method: OPTIONS is not allowed here (allowed: {allowed})"
    documented = client.get("/openapi.json").json()["paths"]
    template = next(p for p in documented if re.fullmatch(re.sub(r"\{\w+\}", "[^/]+", p), path))
    assert ", ".join(sorted(m.upper() for m in documented[template])) == allowed


def test_a_malformed_multipart_body_is_a_422_naming_the_body(client):
    r = client.post(
        "/api/maps/broken/import",
        content=b"--xyzQ\r\n",  # no CR after the boundary
        headers={"content-type": "multipart/form-data; boundary=xyz"},
    )
    assert r.status_code == 422, r.text
    assert r.json()["detail"] == (
        "body: malformed multipart/form-data (Did not find CR at end of boundary (5))"
    )


def test_a_big_json_lta_goes_out_in_pieces_and_reads_as_core_gives_it(tmp_path):
    """Over 65536 cells the JSON LTA is encoded and sent in pieces (plans, plan/many and a
    session's path); the answer is still core's LTA, unreachable cells null."""
    free = np.ones((300, 300), dtype=bool)
    free[100, :290] = False
    free[200:, 150] = False
    free[250:260, 140:150] = False
    free[255, 145] = True
    free[250:260, 140] = free[250:260, 149] = free[250, 140:150] = free[259, 140:150] = False
    # octile: the exact engine's LTA is -cost, -inf (null) where unreachable
    ref = core.plan(free, (0, 0), (299, 299), metric="octile").to_dict(include_lta=True)["lta"]
    assert ref[255][145] is None  # a walled-in cell: unreachable
    rows = format_rows(free)
    settings = app_settings(data_dir=tmp_path / "d", scene=False, demo=False, max_cells=10**6)
    with TestClient(create_app(settings)) as c:
        body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [299, 299], "include_lta": True}
        body["metric"] = "octile"
        r = c.post("/api/plan", json=body)
        assert r.status_code == 200 and r.json()["lta"] == ref and r.json()["reached"]
        many = {k: v for k, v in body.items() if k != "start"} | {"starts": [[0, 0], [299, 0]]}
        r = c.post("/api/plan/many", json=many)
        assert r.status_code == 200 and r.json()["lta"] == ref
        sid = c.post(
            "/api/sessions",
            json={"grid": {"rows": rows}, "start": [0, 0], "goal": [299, 299]}
            | {"params": {"metric": "octile"}},
        )
        r = c.post(f"/api/sessions/{sid.json()['id']}/path", json={"include_lta": True})
        assert r.status_code == 200 and r.json()["lta"] == ref
        r = c.post(f"/api/sessions/{sid.json()['id']}/path")
        assert r.status_code == 200 and "lta" not in r.json() and r.json()["reached"]
