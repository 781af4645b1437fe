"""Per-cell costs and the goal forms over real HTTP (docs/design.md §10.4): /api/plan and sessions
against a `neurofield serve` subprocess, the answers checked against ``core.exact_distance``
(the exact cost Dijkstra) on random maps and costs."""

from __future__ import annotations

import base64
import itertools
import json
import math

import numpy as np
import pytest
from neurofield.core.maps import format_rows
from serversupport import http
from websockets.sync.client import connect

from neurofield import core

SQRT2 = math.sqrt(2.0)
BASE = {"chebyshev": lambda d: 1.0, "octile": lambda d: SQRT2 if d == 2 else 1.0}


def packed(cost: np.ndarray, dtype: str) -> dict:
    data = np.ascontiguousarray(cost, dtype={"uint8": "|u1", "float32": "<f4"}[dtype])
    return {
        "shape": list(cost.shape),
        "dtype": dtype,
        "data": base64.b64encode(data.tobytes()).decode(),
    }


def random_world(seed: int, shape=(12, 16)):
    rng = np.random.default_rng(seed)
    free = rng.random(shape) > 0.2
    cost = rng.integers(1, 10, size=shape).astype(float)
    start, goal = (0, 0), (shape[0] - 1, shape[1] - 1)
    free[start] = free[goal] = True
    return free, cost, start, goal


def path_cost(path, cost, metric) -> float:
    """What the robot pays along ``path``: base(move) * cost[entered cell] per step."""
    total = 0.0
    for a, b in itertools.pairwise(path):
        changed = sum(x != y for x, y in zip(a, b, strict=True))
        assert max(abs(x - y) for x, y in zip(a, b, strict=True)) == 1
        total += BASE[metric](changed) * cost[tuple(b)]
    return total


def wire_cost(cost: np.ndarray, form: str):
    if form == "nested":
        return cost.tolist()
    return packed(cost, form)


@pytest.mark.parametrize("form", ["nested", "uint8", "float32"])
@pytest.mark.parametrize("metric", ["chebyshev", "octile"])
def test_a_plan_on_costs_is_the_exact_cost_dijkstras(live_server, form, metric):
    for seed in range(4):
        free, cost, start, goal = random_world(seed)
        D = core.exact_distance(free, goal, metric=metric, cost=cost)
        body = {
            "grid": {"rows": format_rows(free)},
            "start": list(start),
            "goal": list(goal),
            "metric": metric,
            "cost": wire_cost(cost, form),
        }
        for engine in ("auto", "exact", "astar"):
            status, out = http("POST", f"{live_server.url}/api/plan", {**body, "engine": engine})
            assert status == 200, out
            if not np.isfinite(D[start]):
                assert out["reached"] is False
                continue
            assert out["reached"] is True and out["path"][-1] == list(goal)
            assert out["cost"] == pytest.approx(D[start])
            assert path_cost(out["path"], cost, metric) == pytest.approx(D[start])


def test_the_field_itself_computes_the_costs(live_server):
    """engine=field on a cost layer: the LTA the answer carries is max(0, n - D)."""
    for seed in range(4):
        free, cost, start, goal = random_world(seed)
        D = core.exact_distance(free, goal, cost=cost)
        if not np.isfinite(D[start]):
            continue
        body = {
            "grid": {"rows": format_rows(free)},
            "start": list(start),
            "goal": list(goal),
            "cost": packed(cost, "uint8"),
            "engine": "field",
            "include_lta": True,
        }
        status, out = http("POST", f"{live_server.url}/api/plan", body)
        assert status == 200, out
        n = out["ticks"]
        assert n == D[start] + 1  # the start fires one tick after its cost to the goal
        lta = np.array([[np.nan if v is None else v for v in row] for row in out["lta"]])
        reached = np.isfinite(D)
        expect = np.maximum(0.0, n - D[reached])
        np.testing.assert_array_equal(lta[reached], expect)
        assert out["cost"] == D[start]


def test_several_goals_go_to_the_cheapest(live_server):
    free, cost, start, _ = random_world(7)
    goals = [(11, 15), (0, 15), (11, 0)]
    for g in goals:
        free[g] = True
    D = core.exact_distance(free, goals, cost=cost)
    body = {
        "grid": {"rows": format_rows(free)},
        "start": list(start),
        "goal": [list(g) for g in goals],
        "cost": cost.tolist(),
    }
    status, out = http("POST", f"{live_server.url}/api/plan", body)
    assert status == 200, out
    assert out["reached"] is True and tuple(out["path"][-1]) in goals
    assert out["cost"] == pytest.approx(D[start])
    single = [core.exact_distance(free, g, cost=cost)[start] for g in goals]
    assert out["cost"] == pytest.approx(min(single))


def test_goal_tolerance_and_nearest_reachable(live_server):
    free = np.ones((9, 9), dtype=bool)
    base = {"grid": {"rows": format_rows(free)}, "start": [0, 0], "goal": [8, 8]}
    status, out = http("POST", f"{live_server.url}/api/plan", {**base, "goal_tolerance": 3})
    assert status == 200 and out["reached"] is True
    end = np.array(out["path"][-1])
    assert np.hypot(*(end - 8)) <= 3 and len(out["path"]) < 9
    walled = free.copy()
    walled[:, 5] = False  # the goal's side cannot be reached
    body = {"grid": {"rows": format_rows(walled)}, "start": [4, 0], "goal": [4, 8]}
    status, out = http("POST", f"{live_server.url}/api/plan", body)
    assert status == 200 and out["reached"] is False and len(out["path"]) == 1
    status, out = http("POST", f"{live_server.url}/api/plan", {**body, "nearest_reachable": True})
    assert status == 200 and out["reached"] is False
    assert out["path"][-1] == [4, 4]  # the reachable cell nearest to the goal
    assert "nearest" in out["reason"] and "(4, 4)" in out["reason"]


def test_a_session_keeps_a_cost_layer(live_server):
    free, cost, start, goal = random_world(3)
    D0 = core.exact_distance(free, goal, cost=cost)
    assert np.isfinite(D0[start])
    body = {
        "grid": {"rows": format_rows(free)},
        "start": list(start),
        "goal": list(goal),
        "cost": packed(cost, "float32"),
    }
    status, made = http("POST", f"{live_server.url}/api/sessions", body)
    assert status == 201, made
    sid = made["id"]
    url = f"{live_server.url}/api/sessions/{sid}"
    try:
        assert made["has_cost"] is True
        back = np.frombuffer(base64.b64decode(made["cost"]["data"]), dtype="<f4")
        np.testing.assert_array_equal(back.reshape(free.shape), cost)
        status, out = http("POST", f"{url}/path", {})
        assert status == 200 and out["cost"] == pytest.approx(D0[start])

        # paint an expensive band; the path follows the exact planner on the new layer
        band = [[r, c] for r in range(free.shape[0]) for c in (7, 8) if free[r, c]]
        with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
            status, _ = http("POST", f"{url}/paint", {"cells": band, "cost": 50})
            assert status == 200
            event = None
            while event is None or event.get("type") != "edit":  # followed, not restarted
                msg = ws.recv(timeout=10)
                event = json.loads(msg) if isinstance(msg, str) else None
        assert event["cost"] == 50 and "obstacle" not in event and event["cells"] == band
        painted = cost.copy()
        painted[tuple(np.array(band).T)] = 50
        D1 = core.exact_distance(free, goal, cost=painted)
        status, out = http("POST", f"{url}/path", {})
        assert status == 200 and out["cost"] == pytest.approx(D1[start])
        assert path_cost(out["path"], painted, "chebyshev") == pytest.approx(D1[start])
        # the path climbed the session's field, which follows the layer: lta = n - D
        assert out["engine"] == "field"
        status, lta = http("GET", f"{url}/lta")
        assert status == 200 and lta["tick"] == out["ticks"]
        assert np.array(lta["lta"])[start] == out["ticks"] - D1[start]

        # several goals and the settings; null clears the layer
        status, out = http(
            "PATCH", url, {"goal": [list(goal), [0, 15]], "params": {"goal_tolerance": 1.5}}
        )
        assert status == 200 and out["goals"] == [list(goal), [0, 15]]
        assert out["params"]["goal_tolerance"] == 1.5
        status, out = http("PATCH", url, {"cost": None})
        assert status == 200 and out["has_cost"] is False and out["cost"] is None
    finally:
        http("DELETE", url)


@pytest.mark.parametrize(
    ("patch", "field"),
    [
        ({"cost": [[1, 2], [3, 4]]}, "cost: expected nested lists of the grid's shape 4x4"),
        ({"cost": [[0] * 4] * 4}, "cost: every cost must be >= 1 (or blocked), got 0.0 at [0, 0]"),
        ({"cost": [["1"] * 4] * 4}, "cost: expected numbers (or null = blocked)"),
        ({"cost": {"shape": [4, 4], "dtype": "int8", "data": ""}}, "cost.dtype"),
        ({"cost": {"shape": [4, 3], "dtype": "uint8", "data": ""}}, "cost.shape: 4x3 is not"),
        ({"cost": {"shape": [4, 4], "dtype": "uint8", "data": "AA=="}}, "cost.data: a 4x4 uint8"),
        ({"cost": {"shape": [4, 4], "dtype": "uint8"}}, "cost.data"),
        ({"goal": [[3, 3], [9, 9]]}, "goal[1]: [9, 9] is outside the 4x4 grid"),
        ({"goal": []}, "goal"),
        ({"goal_tolerance": -1}, "goal_tolerance"),
        ({"nearest_reachable": 1}, "nearest_reachable"),
    ],
)
def test_bad_costs_and_goals_are_422_naming_the_field(live_server, patch, field):
    body = {"grid": {"rows": ["...."] * 4}, "start": [0, 0], "goal": [3, 3], **patch}
    status, out = http("POST", f"{live_server.url}/api/plan", body)
    assert status == 422 and out["detail"].startswith(field), out


def test_a_session_refuses_bad_costs_naming_the_field(live_server):
    body = {"grid": {"rows": ["...."] * 4}, "start": [0, 0], "goal": [3, 3]}
    status, made = http("POST", f"{live_server.url}/api/sessions", body)
    url = f"{live_server.url}/api/sessions/{made['id']}"
    try:
        status, out = http("POST", f"{url}/paint", {"cells": [[1, 1]], "cost": 2.5})
        assert status == 422 and out["detail"].startswith("cost: ") and "whole" in out["detail"]
        status, out = http("POST", f"{url}/paint", {"cells": [[1, 1]], "cost": 0})
        assert status == 422 and out["detail"].startswith("cost: ")
        status, out = http("POST", f"{url}/paint", {"cells": [[1, 1]], "cost": 3, "obstacle": True})
        assert status == 422 and out["detail"].startswith("cost: ")
        status, out = http("PATCH", url, {"cost": [[1] * 5] * 4})
        assert status == 422 and out["detail"].startswith("cost: ")
        status, out = http("POST", f"{url}/inflate", {"inflation_radius": -1})
        assert status == 422 and out["detail"].startswith("inflation_radius: ")
        status, got = http("GET", url)
        assert got["has_cost"] is False and got["tick"] == 0  # nothing changed
    finally:
        http("DELETE", url)


def test_a_fractional_cost_on_a_session_says_what_would_work(live_server):
    """Issue 24 defect 4: under params.engine "exact" the 422 advised "use engine='exact' or
    'relaxation'", already followed; the session's wave needs whole numbers whatever the
    engine, so the advice is to round, or to plan statelessly, and both work."""
    rows = format_rows(np.ones((4, 6), dtype=bool))
    body = {"grid": {"rows": rows}, "start": [0, 0], "goal": [3, 5], "params": {"engine": "exact"}}
    status, made = http("POST", f"{live_server.url}/api/sessions", body)
    assert status == 201, made
    url = f"{live_server.url}/api/sessions/{made['id']}"
    detail = (
        "cost: a session's wave is the neural field, which realises costs as conduction "
        "delays of whole ticks, whatever params.engine says, so its cost layer needs whole "
        "numbers (got 2.5): round them (2 or 3 here), or plan with these costs statelessly "
        "(POST /api/plan with engine 'exact' or 'relaxation')"
    )
    status, out = http("POST", f"{url}/paint", {"cells": [[1, 1]], "cost": 2.5})
    assert (status, out) == (422, {"detail": detail})
    status, out = http("PATCH", url, {"cost": [[2.5] * 6] * 4})
    assert (status, out) == (422, {"detail": detail})
    status, out = http("POST", f"{live_server.url}/api/sessions", {**body, "cost": [[2.5] * 6] * 4})
    assert (status, out) == (422, {"detail": detail})
    status, out = http("POST", f"{url}/paint", {"cells": [[1, 1]], "cost": 3})  # rounded
    assert status == 200 and out["has_cost"]
    cost = [[1.0] * 6 for _ in range(4)]
    cost[1][1] = 2.5
    plan = {"grid": {"rows": rows}, "start": [0, 0], "goal": [3, 5], "cost": cost}
    for engine in ("exact", "relaxation"):  # the stateless way
        status, out = http("POST", f"{live_server.url}/api/plan", {**plan, "engine": engine})
        assert status == 200 and out["reached"] and out["cost"] == 5.0, out
