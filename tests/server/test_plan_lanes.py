"""Big plans cannot lock up small ones (issue 25): over real HTTP, plans over the big-plan
work run in their own lane, one at a time, and stop when their client goes; past the work
limit a plan is a 413. Every wait is for a state the server reports (``/api/health``'s
``plans``), with generous timeouts, never for a time."""

from __future__ import annotations

import http.client
import json
import time
import urllib.request

import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from serversupport import app_settings

pytestmark = pytest.mark.slow

SIDE = 256
ROWS = ["." * SIDE] * SIDE
# A noise this strong stops the robot early on every run: every replan happens.
NOISE = {"selection_bits": -3, "lta_bits": 0, "seed": 1}
# 256 x 256 cells x 128 starts x 51 runs: within the default work limit (2**30), far over
# the big-plan work (2**22), and minutes of a core (a run of 256 x 256 with this noise
# takes ~0.2 s).
HUGE = {
    "grid": {"rows": ROWS},
    "starts": [[r, c] for r in range(0, SIDE, 32) for c in range(0, SIDE, 16)],
    "goal": [SIDE - 1, SIDE - 1],
    "noise": NOISE,
    "replan": True,
    "max_replans": 50,
}
SMALL = {"grid": {"rows": ["....", ".##.", "....", "...."]}, "start": [0, 0], "goal": [3, 3]}


def health(server) -> dict:
    with urllib.request.urlopen(f"{server.url}/api/health", timeout=60) as r:
        return json.load(r)


def wait_for(server, wanted, what: str, timeout: float = 300.0) -> dict:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        plans = health(server)["plans"]
        if wanted(plans):
            return plans
        time.sleep(0.1)
    raise AssertionError(f"never saw {what}: {plans}")


def send_and_leave_open(server, path: str, body: dict) -> http.client.HTTPConnection:
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=600)
    conn.request("POST", path, body=json.dumps(body), headers={"content-type": "application/json"})
    return conn  # the answer is never read: close() abandons the request


def post(server, path: str, body: dict) -> dict:
    req = urllib.request.Request(
        f"{server.url}{path}",
        data=json.dumps(body).encode(),
        headers={"content-type": "application/json"},
    )
    with urllib.request.urlopen(req, timeout=300) as r:
        return json.load(r)


def test_small_plans_go_on_while_a_big_one_runs_and_abandoned_big_plans_stop(server_factory):
    server = server_factory()
    first = send_and_leave_open(server, "/api/plan/many", HUGE)
    wait_for(server, lambda p: p["big"]["running"] == 1, "the first big plan running")
    # one start, 101 runs: over the big-plan work too (6.6 M), through /api/plan's shortcut
    second = send_and_leave_open(server, "/api/plan", {**_one_start(HUGE), "max_replans": 100})
    wait_for(server, lambda p: p["big"]["queued"] == 1, "the second big plan queued")

    second.close()  # abandoned while it waits: it never starts
    wait_for(server, lambda p: p["big"]["queued"] == 0, "the abandoned queued plan dropped")

    # small plans (and a small plan/many) answer while the first big plan still runs
    for _ in range(3):
        out = post(server, "/api/plan", SMALL)
        assert out["reached"] is True and out["path"][-1] == [3, 3]
    small_many = {k: v for k, v in SMALL.items() if k != "start"} | {"starts": [[0, 0], [3, 0]]}
    many = post(server, "/api/plan/many", small_many)
    assert [r["reached"] for r in many["results"]] == [True, True]
    assert health(server)["plans"]["big"]["running"] == 1  # ... it was running all along

    first.close()  # abandoned while it runs: it stops at its next check
    wait_for(server, lambda p: p["big"] == {"running": 0, "queued": 0}, "the big lane empty")
    assert post(server, "/api/plan", SMALL)["reached"] is True
    assert "Traceback" not in server.log()


def _one_start(body: dict) -> dict:
    """``body`` as a single plan: the grid, goal and noise of ``HUGE``, its first start."""
    return {k: v for k, v in body.items() if k != "starts"} | {"start": body["starts"][1]}


def test_a_plan_over_the_work_limit_is_a_413_naming_what_to_cut(tmp_path):
    settings = app_settings(data_dir=tmp_path / "data", scene=False, demo=False)
    with TestClient(create_app(settings)) as client:
        body = {**HUGE, "starts": [[0, c] for c in range(SIDE)] * 16, "max_replans": 1000}
        r = client.post("/api/plan/many", json=body)
        assert r.status_code == 413
        assert r.json()["detail"] == (
            "starts: 65536 cells x 4096 starts x 1001 engine runs (1 + max_replans) = "
            "268703891456 is over the plan work limit of 1073741824 (NEUROFIELD_MAX_PLAN_WORK): "
            "fewer starts, fewer max_replans or a smaller grid"
        )
        r = client.post(
            "/api/plan", json={**_one_start(body), "grid": {"rows": ["." * 4096] * 4096}}
        )
        assert r.status_code == 413 and r.json()["detail"].startswith("max_replans: 16777216")


ARM = {"links": [1.0, 0.8], "circles": [[0.0, 1.3, 0.25]]}


def _post_status(server, path: str, body: dict) -> tuple[int, dict]:
    req = urllib.request.Request(
        f"{server.url}{path}",
        data=json.dumps(body).encode(),
        headers={"content-type": "application/json"},
    )
    try:
        with urllib.request.urlopen(req, timeout=300) as r:
            return r.status, json.load(r)
    except urllib.error.HTTPError as e:
        with e:
            return e.code, json.load(e)


def _session(server, rows: list[str], params: dict | None = None) -> str:
    side = len(rows)
    body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [side - 1, side - 1]}
    status, out = _post_status(server, "/api/sessions", body | {"params": params or {}})
    assert status == 201, out
    return out["id"]


def test_a_session_path_and_an_arm_plan_over_the_work_limit_are_413s(server_factory):
    # issue 25: only /api/plan and /api/plan/many counted their work
    server = server_factory(extra_env={"NEUROFIELD_MAX_PLAN_WORK": "10000"})
    replans = _session(server, ["." * 64] * 64, {"replan": True, "max_replans": 3})
    status, out = _post_status(server, f"/api/sessions/{replans}/path", {})
    assert status == 413
    assert out["detail"] == (
        "max_replans: 4096 cells x 1 starts x 4 engine runs (1 + max_replans) = 16384 is "
        "over the plan work limit of 10000 (NEUROFIELD_MAX_PLAN_WORK): fewer starts, fewer "
        "max_replans or a smaller grid"
    )
    big = _session(server, ["." * 128] * 128)
    status, out = _post_status(server, f"/api/sessions/{big}/path", {"include_lta": True})
    assert status == 413 and out["detail"].startswith("grid: 16384 cells x 1 starts x 1 ")
    status, out = _post_status(
        server, "/api/arm/plan", ARM | {"resolution": 120, "start": [0, 0], "goal": [3, 0]}
    )
    assert status == 413
    assert out["detail"] == (
        "resolution: 14400 cells x 1 starts x 1 engine runs (1 + max_replans) = 14400 is "
        "over the plan work limit of 10000 (NEUROFIELD_MAX_PLAN_WORK): fewer starts, fewer "
        "max_replans or a smaller resolution"
    )
    # within it, each answers as before
    small = _session(server, ["." * 64] * 64, {"replan": True, "max_replans": 1})
    status, out = _post_status(server, f"/api/sessions/{small}/path", {})
    assert status == 200 and out["reached"] is True and out["path"][-1] == [63, 63]
    status, out = _post_status(
        server, "/api/arm/plan", ARM | {"resolution": 36, "start": [0, 0], "goal": [3, 0]}
    )
    assert status == 200 and out["reached"] is True
    assert "Traceback" not in server.log()


def test_big_session_paths_and_arm_plans_take_the_big_lane_and_stop_when_abandoned(
    server_factory,
):
    # Over the big-plan work (2000 here) a session's /path and /api/arm/plan wait in the
    # big lane like /api/plan's, and stop once their client goes.
    server = server_factory(extra_env={"NEUROFIELD_BIG_PLAN_WORK": "2000"})
    # 256 x 256 cells, 1001 runs with noise that stops every run early: many minutes of a
    # core unless cancelled
    sid = _session(server, ROWS, {"noise": NOISE, "replan": True, "max_replans": 1000})
    first = send_and_leave_open(server, f"/api/sessions/{sid}/path", {})
    wait_for(server, lambda p: p["big"]["running"] == 1, "the session's plan running")
    arm = ARM | {"resolution": 72, "start": [0, 0], "goal": [3, 0]}  # 5184 cells: big
    second = send_and_leave_open(server, "/api/arm/plan", arm)
    wait_for(server, lambda p: p["big"]["queued"] == 1, "the arm plan queued")
    second.close()  # abandoned while it waits: it never starts
    wait_for(server, lambda p: p["big"]["queued"] == 0, "the abandoned arm plan dropped")
    assert post(server, "/api/plan", SMALL)["reached"] is True  # the small lane goes on
    first.close()  # abandoned while it runs: it stops at its next replan
    wait_for(server, lambda p: p["big"] == {"running": 0, "queued": 0}, "the big lane empty")
    # a big arm plan with its client there answers from the big lane
    status, out = _post_status(server, "/api/arm/plan", arm)
    assert status == 200 and out["reached"] is True
    small = _session(server, ["...", "...", "..."])  # 9 cells: the small lane
    status, out = _post_status(server, f"/api/sessions/{small}/path", {})
    assert status == 200 and out["path"] == [[0, 0], [1, 1], [2, 2]]
    assert "Traceback" not in server.log()


def test_an_abandoned_session_plan_stops_its_field_while_the_wave_runs(server_factory):
    # issue 25: a session's plan on its own field ran the wave on until the start fired,
    # whatever its client did. Below the period-2 bound (inhibition 1) the field runs on the
    # reference engine, tick by tick: the start of a free 1024 x 1024 grid is 1023 ticks of
    # ~0.07 s away (over a minute of a quiet core). Abandoned while it runs, the plan stops
    # at the field's next chunk, far from the start.
    server = server_factory(extra_env={"NEUROFIELD_BIG_PLAN_WORK": "2000"})
    side = 1024
    body = {
        "grid": {"rows": ["." * side] * side},
        "start": [side - 1, side - 1],
        "goal": [0, 0],
        "params": {"inhibition": 1.0},
    }
    status, out = _post_status(server, "/api/sessions", body)
    assert status == 201, out
    sid = out["id"]
    first = send_and_leave_open(server, f"/api/sessions/{sid}/path", {})
    wait_for(server, lambda p: p["big"]["running"] == 1, "the session's plan running")
    first.close()
    wait_for(server, lambda p: p["big"] == {"running": 0, "queued": 0}, "the big lane empty")
    with urllib.request.urlopen(f"{server.url}/api/sessions/{sid}", timeout=60) as r:
        summary = json.load(r)
    assert summary["reached_tick"] is None  # stopped on its way ...
    assert summary["tick"] < side - 1  # ... short of the start
    # the lane goes on: a plan with its client there answers from its session's field
    small = {"grid": {"rows": ["." * 8] * 8}, "start": [7, 7], "goal": [0, 0]}
    status, out = _post_status(server, "/api/sessions", small)
    status, plan = _post_status(server, f"/api/sessions/{out['id']}/path", {})
    assert status == 200 and plan["engine"] == "field" and plan["path"][-1] == [0, 0], plan
    assert "Traceback" not in server.log()
