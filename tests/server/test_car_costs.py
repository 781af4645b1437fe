"""Cost layers for cars over real HTTP against a real `neurofield serve`: POST /api/car/plan
takes `cost` (nested or packed, or a stored map's own layer) and answers what core's
CarSpace answers on it; bad layers are 422s naming `cost`; a session's car plans on the
session's cost layer and replans when it is edited."""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest
from neurofield.core.vehicle import Vehicle
from serversupport import http
from test_car_live import car_events
from test_live import format_rows
from websockets.sync.client import connect

pytestmark = pytest.mark.slow

CAR = {"length": 0.2, "width": 0.1, "turning_radius": 0.3, "headings": 16}
RES = 0.05
START = {"x": 0.25, "y": 0.75, "theta": 0.0}
GOAL = {"x": 1.75, "y": 0.75, "theta": 0.0}


def dear_patch():
    """A 30 x 40 open map with a patch of cost 20 between START and GOAL."""
    free = np.ones((30, 40), bool)
    cost = np.ones((30, 40))
    cost[8:22, 12:28] = 20.0
    return free, cost


def core_plan(free, cost, start=START, goal=GOAL, engine="astar"):
    car = Vehicle(CAR["length"], CAR["width"], CAR["turning_radius"], headings=CAR["headings"])
    space = car.cspace(free, resolution=RES, cost=cost)
    return space.plan(tuple(start.values()), tuple(goal.values()), engine)


def body(free, **extra):
    return {
        "grid": {"rows": format_rows(free)},
        "resolution": RES,
        "vehicle": CAR,
        "start": START,
        "goal": GOAL,
    } | extra


def test_a_cost_layer_prices_the_moves_as_core_does_nested_or_packed(live_server):
    free, cost = dear_patch()
    url = f"{live_server.url}/api/car/plan"
    status, plain = http("POST", url, body(free))
    assert status == 200, plain
    nested = [[float(v) for v in row] for row in cost]
    packed = {
        "shape": [30, 40],
        "dtype": "uint8",
        "data": base64.b64encode(cost.astype("<u1").tobytes()).decode(),
    }
    want = core_plan(free, cost)
    answers = []
    for layer in (nested, packed):
        for engine in ("exact", "astar", "field"):
            status, out = http("POST", url, body(free, cost=layer, engine=engine))
            assert status == 200, out
            assert out["cost"] == pytest.approx(want.cost, abs=1e-12), engine
            answers.append(out)
    assert answers[1]["poses"] == want.poses.tolist()
    assert answers[1]["length"] > plain["length"] + 0.1  # it goes round the dear patch
    assert plain["cost"] == pytest.approx(core_plan(free, None).cost, abs=1e-12)


def test_a_stored_maps_cost_layer_is_used_unless_the_body_gives_one(live_server):
    free, cost = dear_patch()
    layer = [[float(v) for v in row] for row in cost]
    status, _ = http(
        "PUT",
        f"{live_server.url}/api/maps/car-dear",
        {"grid": {"rows": format_rows(free)}, "cost": layer, "meta": {"resolution": RES}},
    )
    assert status in (200, 201)
    common = {"map": "car-dear", "vehicle": CAR, "start": START, "goal": GOAL}
    status, out = http("POST", f"{live_server.url}/api/car/plan", common)
    assert status == 200, out
    assert out["cost"] == pytest.approx(core_plan(free, cost).cost, abs=1e-12)
    ones = [[1.0] * 40 for _ in range(30)]
    status, out = http("POST", f"{live_server.url}/api/car/plan", {**common, "cost": ones})
    assert status == 200, out
    assert out["cost"] == pytest.approx(core_plan(free, None).cost, abs=1e-12)


@pytest.mark.parametrize(
    ("cost", "detail"),
    [
        ([[1.0] * 40] * 29, "cost: expected nested lists of the grid's shape 30x40"),
        ([[0.5] * 40] * 30, "cost: every cost must be >= 1 (or blocked), got 0.5 at [0, 0]"),
        ([[2e6] * 40] * 30, "cost must be <= 1000000 on free cells"),
        ({"shape": [2, 2], "dtype": "uint8", "data": "AQEBAQ=="}, "cost.shape: 2x2 is not"),
        ([["a"] * 40] * 30, "cost: expected numbers (or null = blocked), got 'a'"),
    ],
)
def test_bad_cost_layers_are_422s_naming_cost(live_server, cost, detail):
    free, _ = dear_patch()
    status, out = http("POST", f"{live_server.url}/api/car/plan", body(free, cost=cost))
    assert status == 422, out
    assert detail in out["detail"], out["detail"]


def test_a_sessions_car_plans_on_its_cost_layer_and_replans_on_cost_edits(live_server):
    free, cost = dear_patch()
    layer = [[float(v) for v in row] for row in cost]
    status, s = http(
        "POST",
        f"{live_server.url}/api/sessions",
        {"grid": {"rows": format_rows(free)}, "resolution": RES, "cost": layer},
    )
    assert status == 201, s
    sid = s["id"]
    url = f"{live_server.url}/api/sessions/{sid}"
    status, s = http("PUT", f"{url}/car", {"vehicle": CAR, "start": START, "goal": GOAL})
    assert status == 200, s
    path = s["car"]["path"]
    assert path["cost"] == pytest.approx(core_plan(free, cost).cost, abs=1e-12)
    rows = [r for r, _c, _b in path["states"]]
    assert min(rows) < 8 or max(rows) >= 22  # round the patch
    # a cost paint on the way it takes: it replans onto what core plans on the new layer
    way = sorted({(r, c) for r, c, _b in path["states"]})
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        status, s = http("POST", f"{url}/paint", {"cells": [list(c) for c in way], "cost": 50})
        assert status == 200, s
        events = car_events(ws, lambda e: e["reason"] == "replan")
    assert [e["reason"] for e in events][-2:] == ["planning", "replan"]
    car = events[-1]["car"]
    assert car["replans"] == 1 and car["state"] == "driving"
    for r, c in way:
        cost[r, c] = 50.0
    stood = car["path"]["start"]["pose"]
    want = core_plan(free, cost, start=dict(zip(["x", "y", "theta"], stood, strict=True)))
    assert car["path"]["cost"] == pytest.approx(want.cost, abs=1e-12)
    assert car["path"]["poses"] == want.poses.tolist()
    assert not math.isclose(car["path"]["cost"], path["cost"])
    # clearing the layer replans too: back to arc lengths
    status, s = http("PATCH", url, {"cost": None})
    assert status == 200, s
    status, s = http("GET", url)
    assert s["car"]["replans"] == 2
    assert s["car"]["path"]["cost"] == pytest.approx(
        core_plan(free, None, start=dict(zip(["x", "y", "theta"], stood, strict=True))).cost,
        abs=1e-12,
    )
