"""POST /api/car/plan over real HTTP against a real `neurofield serve` process."""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest
from serversupport import http
from vehiclesupport import footprint_hits, place, polygon_hits

pytestmark = pytest.mark.slow

CAR = {"length": 0.5, "width": 0.3, "turning_radius": 1.0}


def wall_rows():
    free = np.ones((60, 80), bool)
    free[10:50, 38:42] = False
    return free, ["".join("." if v else "#" for v in row) for row in free]


def check(free, out, car, res=0.05, origin=(0.0, 0.0)):
    poses = np.array(out["poses"])
    assert out["reached"] is True and out["reason"] is None
    assert len(out["reverse"]) == len(poses)
    assert np.all(np.hypot(*np.diff(poses[:, :2], axis=0).T) <= res / 2 + 1e-12)
    for pose in poses:
        assert footprint_hits(free, pose, car["length"], car["width"], res, origin) == []
    if not car.get("reverse"):
        assert not any(out["reverse"])


def test_the_contract_body_plans_around_a_wall_and_the_engines_agree(live_server):
    free, rows = wall_rows()
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 3.5, "y": 2.5, "theta": math.pi / 2},
    }
    costs = set()
    for engine in ("exact", "astar", "field", "auto"):
        status, out = http("POST", f"{live_server.url}/api/car/plan", {**body, "engine": engine})
        assert status == 200, out
        check(free, out, CAR)
        costs.add(round(out["cost"], 9))
        assert out["engine"] == ("astar" if engine == "auto" else engine)
        assert out["start"]["state"][:2] == [49, 10]  # y = 0.5 is row 60 - 1 - 10
        assert out["poses"][-1][:2] == pytest.approx([3.525, 2.525])
    assert len(costs) == 1


def test_packed_grids_plan_like_rows_and_the_answer_carries_a_nav_path(live_server):
    free, rows = wall_rows()
    packed = base64.b64encode(np.packbits(free.ravel(), bitorder="little").tobytes()).decode()
    common = {
        "resolution": 0.05,
        "origin": [10.0, -3.0],
        "vehicle": {**CAR, "reverse": True},
        "start": {"x": 10.5, "y": -2.5, "theta": 0.0},
        "goal": {"x": 13.5, "y": -0.5, "theta": math.pi},
        "nav_path": True,
        "frame_id": "odom",
    }
    s1, a = http("POST", f"{live_server.url}/api/car/plan", {**common, "grid": {"rows": rows}})
    grid = {"shape": [60, 80], "packed": packed}
    s2, b = http("POST", f"{live_server.url}/api/car/plan", {**common, "grid": grid})
    assert s1 == s2 == 200, (a, b)
    assert a["cost"] == b["cost"] and a["poses"] == b["poses"]
    check(free, a, common["vehicle"], origin=(10.0, -3.0))
    assert a["origin"] == [10.0, -3.0]
    nav = a["nav_path"]
    assert nav["header"]["frame_id"] == "odom" and len(nav["poses"]) == len(a["poses"])
    q = nav["poses"][-1]["pose"]["orientation"]
    assert abs(q["z"]) == pytest.approx(1.0) and q["w"] == pytest.approx(0.0, abs=1e-9)


def test_a_stored_map_plans_in_its_own_frame(live_server):
    free, rows = wall_rows()
    meta = {"resolution": 0.05, "origin": [1.0, 2.0, 0.0]}
    status, _ = http(
        "PUT", f"{live_server.url}/api/maps/car-yard", {"grid": {"rows": rows}, "meta": meta}
    )
    assert status in (200, 201)
    body = {
        "map": "car-yard",
        "vehicle": CAR,
        "start": {"x": 1.5, "y": 2.5, "theta": 0.0},
        "goal": {"x": 4.5, "y": 4.5, "theta": math.pi / 2},
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 200, out
    check(free, out, CAR, origin=(1.0, 2.0))
    assert out["resolution"] == 0.05 and out["origin"] == [1.0, 2.0]


def test_an_unreachable_goal_is_an_answer_not_an_error(live_server):
    free = np.ones((30, 60), bool)
    free[:, 29:31] = False
    rows = ["".join("." if v else "#" for v in row) for row in free]
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 0.75, "theta": 0.0},
        "goal": {"x": 2.5, "y": 0.75, "theta": 0.0},
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 200, out
    assert out["reached"] is False and out["cost"] is None and out["reason"]
    assert out["poses"] == []


@pytest.mark.parametrize(
    ("change", "status", "detail"),
    [
        ({"grid": {"rows": ["." * 40] * 4}}, 422, "vehicle: a 0.5 x 0.3 m footprint fits nowhere"),
        ({"start": {"x": 1.45, "y": 1.0, "theta": 0.0}}, 422, "start: the footprint at"),
        ({"goal": {"x": 1.45, "y": 1.0, "theta": 0.0}}, 422, "goal: the footprint at"),
        ({"start": {"x": 9.0, "y": 1.0, "theta": 0.0}}, 422, "start: (9, 1) is off the map"),
        ({"goal": {"x": 1.0, "y": -0.1, "theta": 0.0}}, 422, "goal: (1, -0.1) is off the map"),
        ({"vehicle": {**CAR, "length": 0}}, 422, "vehicle.length"),
        (
            {"vehicle": {**CAR, "headings": 30}},
            422,
            "vehicle.headings: Input should be a multiple of 4",
        ),
        ({"vehicle": {**CAR, "turning_radius": 50.0}}, 422, "turning_radius: 50 m is 1000 cells"),
        ({"map": "no-such-map"}, 422, "grid: give exactly one of `grid` and `map`"),
        ({"engine": "rrt"}, 422, "engine"),
        ({"resolution": None}, 422, "resolution: required"),
        ({"grid": {"shape": [2, 2, 2], "packed": "/w=="}}, 422, "grid.shape"),
        ({"origin": [0.0, 0.0, 0.5]}, 422, "origin: a rotated map"),
        ({"engine": "hybrid", "heuristic_weight": 0.5}, 422, "heuristic_weight"),
        ({"engine": "hybrid", "heuristic_weight": 101}, 422, "heuristic_weight"),
        ({"engine": "hybrid", "heuristic_weight": "2"}, 422, "heuristic_weight"),
        ({"engine": "hybrid", "analytic_expansion": 1}, 422, "analytic_expansion"),
        (
            {"engine": "astar", "heuristic_weight": 2.0},
            422,
            "heuristic_weight: needs engine='hybrid', not 'astar'",
        ),
    ],
)
def test_bad_requests_get_a_detail_naming_the_problem(live_server, change, status, detail):
    free = np.ones((40, 60), bool)
    free[15:25, 28:31] = False
    rows = ["".join("." if v else "#" for v in row) for row in free]
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 1.0, "theta": 0.0},
        "goal": {"x": 2.5, "y": 1.0, "theta": 0.0},
    } | change
    body = {k: v for k, v in body.items() if v is not None}
    got, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert got == status, out
    assert detail in out["detail"], out["detail"]


def test_the_hybrid_engine_is_bounded_by_its_weight_and_ends_with_an_analytic_curve(live_server):
    free, rows = wall_rows()
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 3.5, "y": 2.5, "theta": math.pi / 2},
    }
    status, exact = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 200 and exact["optimal"] is True and exact["weight"] == 1.0
    assert not any(m["analytic"] for m in exact["primitives"])
    for weight in (1.5, 2):
        hybrid = body | {"engine": "hybrid", "heuristic_weight": weight}
        status, out = http("POST", f"{live_server.url}/api/car/plan", hybrid)
        assert status == 200, out
        check(free, out, CAR)
        assert out["engine"] == "hybrid" and out["optimal"] is False and out["weight"] == weight
        assert out["cost"] <= weight * exact["cost"] + 1e-9
        assert out["analytic_tries"] >= 1
        assert out["primitives"][-1]["analytic"] is True  # the curve to the goal ends it
        assert out["poses"][-1][:2] == pytest.approx(exact["poses"][-1][:2], abs=1e-6)
    off = body | {"engine": "hybrid", "analytic_expansion": False}
    status, out = http("POST", f"{live_server.url}/api/car/plan", off)
    assert status == 200 and out["weight"] == 2.0 and out["analytic_tries"] == 0
    assert not any(m["analytic"] for m in out["primitives"])


def test_an_unknown_map_is_a_404(live_server):
    body = {
        "map": "no-such-map",
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 1.0, "theta": 0.0},
        "goal": {"x": 2.5, "y": 1.0, "theta": 0.0},
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 404 and out["detail"].startswith("map: no map named"), out


def field_of(out) -> np.ndarray:
    """The answer's include_field as an (H, W, headings) float32 array."""
    assert out["field_encoding"] == "base64" and out["field_dtype"] == "<f4"
    raw = np.frombuffer(base64.b64decode(out["field"]), dtype="<f4")
    return raw.reshape(out["field_shape"])


def test_include_field_is_the_cost_to_go_of_every_state(live_server):
    """The field at the start's state is the plan's cost, 0 at the goal, inf off the free
    states; planning from any other state costs what the field says there."""
    free, rows = wall_rows()
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": {**CAR, "headings": 16},
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 3.5, "y": 2.5, "theta": math.pi / 2},
        "include_field": True,
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 200, out
    d = field_of(out)
    assert d.shape == (60, 80, 16)
    s, g = out["start"]["state"], out["goal"]["state"]
    assert d[tuple(s)] == np.float32(out["cost"])
    assert d[tuple(g)] == 0.0
    blocked = ~free
    assert np.isinf(d[blocked]).all()  # a car on a wall cell is never free
    assert out["time"] > 0
    rng = np.random.default_rng(1)
    finite = np.argwhere(np.isfinite(d) & (d > 0))
    for row, col, b in finite[rng.choice(len(finite), 4, replace=False)]:
        x, y = 0.05 * (col + 0.5), 0.05 * (60 - row - 0.5)
        again = {**body, "start": {"x": x, "y": y, "theta": b * 2 * math.pi / 16}}
        again.pop("include_field")
        status, other = http("POST", f"{live_server.url}/api/car/plan", again)
        assert status == 200, other
        assert other["start"]["state"] == [row, col, b]
        assert np.float32(other["cost"]) == d[row, col, b]
    # without include_field: no field in the answer
    status, plain = http(
        "POST", f"{live_server.url}/api/car/plan", {**body, "include_field": False}
    )
    assert status == 200 and plain["field"] is None and plain["field_shape"] is None


def test_a_field_over_the_limit_is_a_413_naming_include_field(live_server):
    body = {
        "grid": {"shape": [220, 220], "packed": packed_ones(220 * 220)},
        "resolution": 0.05,
        "vehicle": CAR,
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 3.5, "y": 2.5, "theta": 0.0},
        "include_field": True,
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 413, out
    assert out["detail"].startswith("include_field: 220 x 220 cells at 72 headings"), out


def packed_ones(cells: int) -> str:
    return base64.b64encode(np.packbits(np.ones(cells, bool), bitorder="little")).decode()


FORKLIFT = [[-0.25, -0.15], [0.05, -0.15], [0.05, -0.1], [0.3, -0.1], [0.3, -0.05]]
FORKLIFT += [[0.05, -0.05], [0.05, 0.05], [0.3, 0.05], [0.3, 0.1], [0.05, 0.1]]
FORKLIFT += [[0.05, 0.15], [-0.25, 0.15]]


def test_a_polygon_footprint_plans_collision_free_under_the_exact_polygon_test(live_server):
    free, rows = wall_rows()
    vehicle = {"footprint": FORKLIFT, "turning_radius": 1.0, "reverse": True}
    body = {
        "grid": {"rows": rows},
        "resolution": 0.05,
        "vehicle": vehicle,
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 3.5, "y": 2.5, "theta": math.pi / 2},
        "nav_path": True,
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 200, out
    assert out["reached"] and out["nav_path"]["header"]["frame_id"] == "map"
    for pose in out["poses"]:
        assert polygon_hits(free, place(FORKLIFT, pose), 0.05) == [], pose


@pytest.mark.parametrize(
    ("vehicle", "detail"),
    [
        ({"footprint": FORKLIFT, "length": 0.5}, "vehicle.footprint: give length and width or"),
        ({"width": 0.3}, "vehicle.length: required (or a footprint polygon)"),
        ({"footprint": [[0, 0], [1, 1], [1, 0], [0, 1]]}, "vehicle.footprint: the polygon has"),
        ({"footprint": [[0, 0], [0.2, 0.2], [0.2, 0], [0, 0.1]]}, "vehicle.footprint: edges 0"),
        ({"footprint": [[0, 0], [1, 0]]}, "vehicle.footprint"),
    ],
)
def test_bad_footprints_are_422s_naming_them(live_server, vehicle, detail):
    body = {
        "grid": {"rows": ["." * 40] * 30},
        "resolution": 0.05,
        "vehicle": {"turning_radius": 1.0} | vehicle,
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goal": {"x": 1.5, "y": 1.0, "theta": 0.0},
    }
    status, out = http("POST", f"{live_server.url}/api/car/plan", body)
    assert status == 422, out
    assert detail in out["detail"], out["detail"]
