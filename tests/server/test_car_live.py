"""A car on a session, on a real `neurofield serve` watched over a real websocket: it drives
its plan a pose a tick while the session plays (every pose it reports is the plan's pose at
that index), a wall painted ahead replans it from where it stands onto a path whose swept
footprint is collision-free under the independent polygon-vs-cell test, a way walled off
blocks it until an edit opens one, a wall under its footprint is refused, and bad cars are
422s (or a 413 over the lattice limit) in core's words."""

from __future__ import annotations

import math

import numpy as np
import pytest
from neurofield.core.maps import format_rows
from neurofield.server.sessions import CAR_MAX_STATES
from neurofield.server.settings import Settings
from serversupport import call, create_session, http, packed, stream_events
from vehiclesupport import footprint_hits
from websockets.sync.client import connect

pytestmark = pytest.mark.slow

RES = 0.1  # [m/cell]
CAR = {"length": 0.4, "width": 0.2, "turning_radius": 0.5, "headings": 16}
LENGTH, WIDTH = CAR["length"], CAR["width"]


def car_events(ws, until, timeout=90.0):
    """Car events until ``until(event)`` is true (that one included)."""
    return stream_events(ws, "car", until, timeout)


def session(server, free, **extra) -> str:
    return create_session(server, free, resolution=RES, **extra)


def put_car(server, sid, start, goal, **extra):
    body = {"vehicle": extra.pop("vehicle", CAR), "start": pose(start), "goal": pose(goal)}
    return call(server, "PUT", sid, "/car", {**body, **extra})


def pose(p):
    return {"x": p[0], "y": p[1], "theta": p[2]}


def collision_free(free, poses):
    """Every pose's true footprint (the rectangle) touches no blocked or off-map cell."""
    for p in poses:
        hits = footprint_hits(free, p, LENGTH, WIDTH, RES)
        assert hits == [], f"the footprint at {p} touches {hits}"


def drove_the_path(events, path):
    """Every step event's pose is the path's pose at its index (indices one by one)."""
    steps = [e for e in events if e["reason"] == "step"]
    for e in steps:
        assert e["pose"] == path["poses"][e["index"]], e
        assert e["reverse"] == path["reverse"][e["index"]], e
    indices = [e["index"] for e in steps]
    assert indices == list(range(indices[0], indices[0] + len(indices))), indices
    return steps


def test_the_settings_default_is_the_sessions():
    assert Settings().car_max_states == CAR_MAX_STATES


def test_a_car_drives_its_path_to_the_goal(live_server):
    free = np.ones((30, 60), dtype=bool)
    free[10:20, 25:35] = False  # a block in the way
    sid = session(live_server, free)
    status, s = call(live_server, "GET", sid, "")
    assert status == 200 and s["car"] is None  # the summary has it, null without one
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0))
    assert status == 200, s
    car = s["car"]
    path = car["path"]
    assert car["state"] == "driving" and car["index"] == 0 and car["steps"] == 0
    assert path["reached"] and path["engine"] == "astar" and car["reason"] is None
    assert car["pose"] == path["poses"][0] == path["start"]["snapped"]
    assert path["start"]["state"] == [14, 5, 0] and path["goal"]["state"] == [14, 55, 0]
    assert car["resolution"] == RES and car["origin"] == [0.0, 0.0]
    assert car["states"] == 30 * 60 * 16
    collision_free(free, path["poses"])
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 120})[0] == 200
        events = car_events(ws, lambda e: e.get("state") == "reached")
    steps = drove_the_path(events, path)
    last = len(path["poses"]) - 1
    assert steps[0]["index"] == 1 and steps[-1]["index"] == last
    assert steps[-1]["pose"] == path["poses"][-1]
    status, s = call(live_server, "GET", sid, "")
    assert s["car"]["state"] == "reached" and s["car"]["steps"] == last
    assert s["car"]["pose"] == path["poses"][-1]
    # it stays at the goal while the session plays on
    assert call(live_server, "POST", sid, "/pause")[0] == 200
    assert call(live_server, "GET", sid, "")[1]["car"]["steps"] == last


def test_a_wall_painted_ahead_replans_from_where_it_stands(live_server):
    free = np.ones((30, 60), dtype=bool)
    sid = session(live_server, free)
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0))
    assert status == 200, s
    first = s["car"]["path"]
    assert {row for row, _, _ in first["states"]} == {14}  # straight along row 14
    wall = [[r, 40] for r in range(5, 30)]  # across its way; a way round above row 5
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 20})[0] == 200
        before = car_events(ws, lambda e: e["reason"] == "step" and e["index"] >= 5)
        status, out = call(live_server, "POST", sid, "/paint", {"cells": wall, "obstacle": True})
        assert status == 200, out
        events = car_events(ws, lambda e: e["reason"] == "replan")
        after = car_events(ws, lambda e: e.get("state") == "reached")
    planning = next(i for i, e in enumerate(events) if e["reason"] == "planning")
    assert events[planning]["car"]["state"] == "planning"
    stood = [e for e in before + events[:planning] if e["reason"] == "step"][-1]["pose"]
    drove_the_path(before + events[:planning], first)
    car = events[-1]["car"]
    path = car["path"]
    assert car["replans"] == 1 and car["index"] == 0 and car["state"] == "driving"
    assert path["start"]["pose"] == stood  # replanned from where it stood, snapped
    assert car["pose"] == path["poses"][0] == path["start"]["snapped"]
    x, y, _ = stood
    assert path["start"]["state"][:2] == [29 - math.floor(y / RES), math.floor(x / RES)]
    free[tuple(np.array(wall).T)] = False
    collision_free(free, path["poses"])
    assert min(row for row, _, _ in path["states"]) < 5  # round the wall's end
    steps = drove_the_path(after, path)
    assert steps[-1]["pose"] == path["poses"][-1] and path["goal"]["state"] == [14, 55, 0]
    collision_free(free, [e["pose"] for e in steps])


def test_a_way_walled_off_blocks_the_car_until_an_edit_opens_one(live_server):
    free = np.ones((30, 60), dtype=bool)
    sid = session(live_server, free)
    assert put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0))[0] == 200
    wall = [[r, 40] for r in range(30)]
    status, s = call(live_server, "POST", sid, "/paint", {"cells": wall, "obstacle": True})
    assert status == 200, s
    car = s["car"]
    assert car["state"] == "blocked" and car["path"] is None and car["replans"] == 1
    assert car["reason"] == "no path on the lattice joins the start to the goal"
    door = [[r, 40] for r in range(0, 6)]
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        status, s = call(live_server, "POST", sid, "/paint", {"cells": door, "obstacle": False})
        assert status == 200, s
        (planning, replan) = car_events(ws, lambda e: e["reason"] == "replan")
    assert planning["reason"] == "planning" and replan["car"] == s["car"]
    car = s["car"]
    assert car["state"] == "driving" and car["replans"] == 2 and car["reason"] is None
    free[tuple(np.array(wall).T)] = False
    free[tuple(np.array(door).T)] = True
    collision_free(free, car["path"]["poses"])
    # a goal no way leads to is not an error either: the car is put, blocked
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0))
    assert status == 200 and s["car"]["state"] == "driving", s
    status, s = call(live_server, "POST", sid, "/paint", {"cells": door, "obstacle": True})
    assert status == 200 and s["car"]["state"] == "blocked", s


def test_a_wall_under_the_car_is_refused_new_grids_drop_it_and_delete_clears(live_server):
    free = np.ones((30, 60), dtype=bool)
    sid = session(live_server, free)
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.3), (5.55, 1.55, 0.0))
    assert status == 200, s
    at = s["car"]["pose"]
    under = footprint_hits(np.zeros_like(free), at, LENGTH, WIDTH, RES)
    assert len(under) > 4
    for cell in (under[0], under[-1]):
        status, out = call(
            live_server, "POST", sid, "/paint", {"cells": [list(cell)], "obstacle": True}
        )
        assert status == 422, out
        assert out["detail"] == (
            f"cells: [{cell[0]}, {cell[1]}] is under the car's footprint at its pose "
            f"({at[0]:.3f}, {at[1]:.3f}, {at[2]:.3f}); drop the car before painting an "
            "obstacle there"
        )
    status, s = call(live_server, "GET", sid, "")
    assert s["car"]["replans"] == 0 and s["car"]["pose"] == at  # nothing changed
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        rows = free.copy()
        rows[under[0]] = False  # a new grid with a wall under it drops it
        status, s = call(live_server, "PATCH", sid, "", {"grid": {"rows": format_rows(rows)}})
        assert status == 200 and s["car"] is None, s
        (event,) = car_events(ws, lambda e: True)
        assert event["reason"] == (
            f"dropped: the car's footprint touches the obstacle {list(under[0])} now"
        )
        assert event["car"] is None
        status, s = put_car(live_server, sid, (2.5, 2.5, 0.0), (5.55, 1.55, 0.0))
        assert status == 200, s
        assert car_events(ws, lambda e: True)[0]["reason"] == "set"
        status, s = call(live_server, "DELETE", sid, "/car")
        assert status == 200 and s["car"] is None, s
        (event,) = car_events(ws, lambda e: True)
        assert (event["reason"], event["car"]) == ("cleared", None)
        assert put_car(live_server, sid, (2.5, 2.5, 0.0), (5.55, 1.55, 0.0))[0] == 200
        status, s = call(live_server, "PATCH", sid, "", {"grid": {"rows": ["." * 10] * 5}})
        assert status == 200 and s["car"] is None, s
        events = car_events(ws, lambda e: e["reason"].startswith("dropped"))
        assert events[-1]["reason"] == "dropped: the grid is 5 x 10 now"
    status, s = call(live_server, "POST", sid, "/paint", {"cells": [[2, 2]], "obstacle": True})
    assert status == 200, s  # no car: nothing to keep free


def test_a_car_drives_a_session_without_a_goal_or_frame(live_server):
    status, s = http("POST", f"{live_server.url}/api/sessions", {"grid": {"rows": ["." * 30] * 20}})
    assert status == 201 and s["goal"] is None and s["resolution"] is None, s
    sid = s["id"]
    start, goal = (0.5, 1.0, 0.0), (2.5, 1.0, 0.0)
    status, out = put_car(live_server, sid, start, goal)
    assert status == 422, out
    assert out["detail"] == (
        "resolution: required (metres per cell): the session has no world frame (create it "
        "with resolution and origin, or give them here)"
    )
    status, s = put_car(live_server, sid, start, goal, resolution=RES, origin=[0.0, 0.0])
    assert status == 200 and s["car"]["resolution"] == RES, s
    wall = [[r, 20] for r in range(20)]
    status, s = call(live_server, "POST", sid, "/paint", {"cells": wall, "obstacle": True})
    assert status == 200 and s["car"]["state"] == "blocked", s
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 120})[0] == 200
        # blocked, it keeps the session playing (no goal, no field): an edit sets it off
        door = [[r, 20] for r in range(5, 15)]
        status, s = call(live_server, "POST", sid, "/paint", {"cells": door, "obstacle": False})
        assert status == 200 and s["playing"] and s["car"]["state"] == "driving", s["car"]["reason"]
        path = s["car"]["path"]
        events = car_events(ws, lambda e: e.get("state") == "reached")
    steps = drove_the_path(events, path)
    assert steps[-1]["pose"] == path["poses"][-1]
    assert call(live_server, "GET", sid, "")[1]["playing"]


@pytest.mark.parametrize(
    ("start", "goal", "extra", "detail"),
    [
        (
            (1.05, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {},
            "start: the footprint at (1.05, 1.55, 0) is on an obstacle (lattice state row 14, "
            "col 10, heading bin 0); move it or turn it",
        ),
        (
            (0.55, 1.55, 0.0),
            (1.15, 1.45, 0.0),
            {},
            "goal: the footprint at (1.15, 1.45, 0) touches an obstacle or leaves the map",
        ),
        (
            (0.55, 1.55, 0.0),
            (6.5, 1.5, 0.0),
            {},
            "goal: (6.5, 1.5) is off the map, which covers x in [0, 6) and y in [0, 3) [m]",
        ),
        (
            (0.55, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {"vehicle": {**CAR, "length": 8.0, "width": 4.0}},
            "vehicle: a 8 x 4 m footprint fits nowhere on this map (in no cell, at no heading)",
        ),
        (
            (0.55, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {"vehicle": {**CAR, "headings": 18}},
            "vehicle.headings: Input should be a multiple of 4",
        ),
        (
            (0.55, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {"vehicle": {**CAR, "turning_radius": 30.0}},
            "vehicle.turning_radius: 30 m is 300 cells at this resolution, more than 200",
        ),
        (
            (0.55, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {"resolution": 0.05},
            "resolution: the session has its own world frame (0.1 m a cell); leave resolution "
            "and origin out",
        ),
        (
            (0.55, 1.55, 0.0),
            (5.55, 1.55, 0.0),
            {"engine": "dijkstra"},
            "engine: Input should be 'auto', 'exact', 'astar', 'field' or 'hybrid'",
        ),
    ],
)
def test_bad_cars_name_what_is_wrong(live_server, start, goal, extra, detail):
    free = np.ones((30, 60), dtype=bool)
    free[14, 10] = False  # a post
    sid = session(live_server, free)
    status, out = put_car(live_server, sid, start, goal, **extra)
    assert status == 422, out
    assert out["detail"].startswith(detail), out
    assert call(live_server, "GET", sid, "")[1]["car"] is None


@pytest.mark.parametrize(
    ("body", "detail"),
    [
        (
            {"grid": {"rows": ["." * 20] * 10}, "resolution": RES, "periodic": True},
            "car: cars do not drive wrapping (periodic) sessions",
        ),
        (
            {"grid": packed(np.ones((3, 10, 20), dtype=bool))},
            "car: cars drive 2-D sessions only, this one has 3 axes",
        ),
    ],
)
def test_cars_drive_flat_maps_only(live_server, body, detail):
    status, s = http("POST", f"{live_server.url}/api/sessions", body)
    assert status == 201, s
    status, out = put_car(live_server, s["id"], (0.55, 0.55, 0.0), (1.55, 0.55, 0.0))
    assert (status, out["detail"]) == (422, detail), out


def test_a_lattice_over_the_limit_is_a_413_naming_it(live_server):
    free = np.ones((400, 400), dtype=bool)
    status, s = http(
        "POST", f"{live_server.url}/api/sessions", {"grid": packed(free), "resolution": 0.05}
    )
    assert status == 201, s
    vehicle = {**CAR, "headings": 72}
    status, out = put_car(live_server, s["id"], (1, 1, 0), (5, 5, 0), vehicle=vehicle)
    assert status == 413, out
    assert out["detail"] == (
        f"vehicle: the session's 400 x 400 grid at 72 headings is {400 * 400 * 72} lattice "
        f"states, over this server's car_max_states limit of {CAR_MAX_STATES} "
        "(NEUROFIELD_CAR_MAX_STATES); use fewer headings"
    )


def test_a_car_needs_a_session(live_server):
    status, out = put_car(live_server, "no-such-session", (0.5, 0.5, 0.0), (1.5, 0.5, 0.0))
    assert status == 404, out
    status, out = call(live_server, "DELETE", "no-such-session", "/car")
    assert status == 404, out
