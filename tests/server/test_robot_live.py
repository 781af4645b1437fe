"""The session's robot on a real `neurofield serve`, watched over a real websocket: it walks
the field while walls are painted in front of it, never stands on one, reaches the goal
by a way no longer than what it had walked plus the shortest way from where it stood,
and waits `blocked` while the only door is shut."""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from neurofield.core import exact_distance
from neurofield.core.maps import format_rows
from neurofield.server import wire
from serversupport import create_session, http, stream_events
from websockets.sync.client import connect

from neurofield import core

pytestmark = pytest.mark.slow


def robot_events(ws, until, timeout=30.0):
    """Robot events until ``until(event)`` is true (that one included)."""
    return stream_events(ws, "robot", until, timeout)


def robot(server, sid, **body):
    status, out = http("POST", f"{server.url}/api/sessions/{sid}/robot", body)
    assert status == 200, out
    return out


def paint(server, sid, cells, obstacle=True):
    status, out = http(
        "POST", f"{server.url}/api/sessions/{sid}/paint", {"cells": cells, "obstacle": obstacle}
    )
    assert status == 200, out
    return out


def test_a_wall_painted_across_its_way_mid_walk(live_server):
    free = np.ones((20, 32), dtype=bool)
    start, goal = (10, 2), (10, 29)
    sid = create_session(live_server, free, start, goal)
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    with connect(url) as ws:
        robot(live_server, sid, action="walk", speed=15)
        robot_events(ws, lambda e: e["step"] >= 4)
        wall = [[r, 16] for r in range(0, 18)]  # a gap at rows 18-19 only
        out = paint(live_server, sid, wall)
        assert out["tick"] > 0, "the paint restarted the wave"
        at = out["robot"]
        assert at["state"] in ("walking", "blocked") and at["cell"][1] < 16
        free[tuple(np.array(wall).T)] = False
        shortest = exact_distance(free, goal)[tuple(at["cell"])]
        events = robot_events(ws, lambda e: e["state"] == "reached", timeout=60)
    status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
    assert status == 200 and s["robot"]["state"] == "reached" and s["robot"]["cell"] == list(goal)
    after = [e for e in events if e["step"] > at["steps"]]
    assert after and all(free[tuple(e["cell"])] for e in after), "it stood on the wall"
    assert all(e["cell"][0] >= 17 for e in after if e["cell"][1] == 16), "through the wall"
    assert s["robot"]["cost"] <= at["cost"] + shortest
    assert s["robot"]["steps"] == s["robot"]["cost"] and s["robot"]["replans"] >= 1


def test_closing_the_only_door_blocks_it_and_opening_it_resumes(live_server):
    free = np.ones((15, 30), dtype=bool)
    free[:, 18] = False
    door = [7, 18]
    free[tuple(door)] = True
    start, goal = (7, 2), (7, 27)
    sid = create_session(live_server, free, start, goal)
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    with connect(url) as ws:
        robot(live_server, sid, action="walk", speed=10)
        robot_events(ws, lambda e: e["step"] >= 2)
        out = paint(live_server, sid, [door])
        assert out["robot"]["cell"][1] < 18
        events = robot_events(ws, lambda e: e["state"] == "blocked")
        stood = events[-1]["cell"]
        time.sleep(0.5)  # it waits where it is
        status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
        assert s["robot"]["state"] == "blocked" and s["robot"]["cell"] == stood
        paint(live_server, sid, [door], obstacle=False)
        events = robot_events(ws, lambda e: e["state"] == "reached", timeout=60)
    assert any(e["state"] == "walking" for e in events)
    assert [7, 18] in [e["cell"] for e in events], "it went through the door"
    free[tuple(door)] = True
    status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
    assert status == 200 and s["robot"]["cell"] == list(goal)
    assert s["robot"]["cost"] <= out["robot"]["cost"] + exact_distance(free, goal)[tuple(stood)]


def test_robot_requests_are_checked(live_server):
    free = np.ones((6, 6), dtype=bool)
    free[2, 2] = False
    sid = create_session(live_server, free, (0, 0), (5, 5))
    base = f"{live_server.url}/api/sessions/{sid}/robot"
    status, out = http("POST", base, {"action": "place", "cell": [2, 2]})
    assert status == 422 and "cell" in out["detail"]
    status, out = http("POST", base, {"action": "jump"})
    assert status == 422
    status, out = http("POST", base, {"action": "walk", "speed": 0})
    assert status == 422
    s = robot(live_server, sid, action="place", cell=[0, 5])
    assert s["robot"] == {
        "cell": [0, 5],
        "state": "idle",
        "steps": 0,
        "replans": 0,
        "cost": 0.0,
        "speed": 5.0,
    }
    status, out = http("POST", f"{live_server.url}/api/sessions/{sid}/paint", {"cells": [[0, 5]]})
    assert status == 422 and out["detail"] == (
        "cells: [0, 5] is the robot; move the robot before painting an obstacle there"
    )
    s = robot(live_server, sid, action="stop")
    assert s["robot"]["state"] == "stopped"


def test_a_goal_moved_while_it_walks_is_followed(live_server):
    free = np.ones((16, 30), dtype=bool)
    free[3:13, 14] = False
    sid = create_session(live_server, free, (8, 1), (8, 28))
    url = f"{live_server.ws_url}/api/sessions/{sid}/stream"
    with connect(url) as ws:
        robot(live_server, sid, action="walk", speed=15)
        robot_events(ws, lambda e: e["step"] >= 3)
        status, out = http("PATCH", f"{live_server.url}/api/sessions/{sid}", {"goal": [1, 2]})
        assert status == 200 and out["tick"] > 0, out  # followed, not restarted
        at = out["robot"]
        events = robot_events(ws, lambda e: e["state"] == "reached", timeout=60)
    assert events[-1]["cell"] == [1, 2]
    shortest = exact_distance(free, (1, 2))[tuple(at["cell"])]
    status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
    assert status == 200 and s["robot"]["cost"] <= at["cost"] + shortest


def test_walls_and_costs_painted_mid_wave_in_an_octile_session_with_a_cost_layer(live_server):
    """The field with a cost layer (conduction delays) follows a wall and a cost band painted
    while its wave runs and while the robot walks: `edit` events, never `reset`, the tick
    never goes back; the robot reaches the goal and never stands on the wall; once settled
    the LTA is the fresh field's on the final map at the same tick."""
    free = np.ones((20, 40), dtype=bool)
    cost = np.ones(free.shape)
    cost[:, 20:22] = 3.0
    start, goal = (10, 2), (10, 37)
    body = {
        "grid": {"rows": format_rows(free)},
        "start": list(start),
        "goal": list(goal),
        "cost": cost.tolist(),
        "params": {"metric": "octile"},
    }
    status, made = http("POST", f"{live_server.url}/api/sessions", body)
    assert status == 201, made
    sid = made["id"]
    base = f"{live_server.url}/api/sessions/{sid}"
    wall = [[r, 30] for r in range(0, 17)]  # a gap at rows 17-19
    band = [[r, c] for r in range(20) for c in (12, 13)]
    seen, ticks = [], []
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        robot(live_server, sid, action="walk", speed=15)

        def watch(until, timeout=60.0):
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                msg = ws.recv(timeout=deadline - time.monotonic())
                if isinstance(msg, bytes):
                    ticks.append(wire.decode_frame(msg)[0])
                    event = {"type": "frame", "tick": ticks[-1]}
                else:
                    event = json.loads(msg)
                    seen.append(event)
                if until(event):
                    return event
            raise AssertionError(f"timed out; events so far: {[e['type'] for e in seen[-8:]]}")

        watch(lambda e: e["type"] == "frame" and e["tick"] >= 4)
        out = paint(live_server, sid, wall)  # mid-wave: the start has not fired yet
        assert out["tick"] >= 4 and not out["start_active"], out
        edit = watch(lambda e: e["type"] == "edit")
        assert edit["reason"] == "paint" and edit["obstacle"] is True
        status, out = http("POST", f"{base}/paint", {"cells": band, "cost": 4})
        assert status == 200 and out["tick"] > 0, out
        edit = watch(lambda e: e["type"] == "edit")
        assert edit["cost"] == 4.0 and edit["cells"] == band
        watch(lambda e: e["type"] == "robot" and e["step"] >= 3)
        more = [[r, 31] for r in range(17, 19)]  # narrow the gap while it walks
        at = paint(live_server, sid, more)["robot"]
        watch(lambda e: e["type"] == "robot" and e["state"] == "reached", timeout=90)
    assert not [e for e in seen if e["type"] == "reset"], "an edit restarted the wave"
    assert ticks == sorted(ticks), "the tick went back"
    free[tuple(np.array(wall + more).T)] = False
    cost[tuple(np.array(band).T)] = 4.0
    walked = [tuple(e["cell"]) for e in seen if e["type"] == "robot"]
    assert all(free[c] for c in walked), "it stood on the wall"
    status, s = http("GET", base)
    assert s["robot"]["state"] == "reached" and s["robot"]["cell"] == list(goal)
    # from where it stood at the last paint it walked a cheapest way (the controller's step
    # on the settled field: LTA minus the cost of the move)
    shortest = exact_distance(free, goal, cost=cost)[tuple(at["cell"])]
    assert s["robot"]["cost"] == pytest.approx(at["cost"] + shortest)
    http("POST", f"{base}/pause", {})
    status, s = http("GET", base)
    deadline = time.monotonic() + 10
    while not s["settled"] and time.monotonic() < deadline:
        http("POST", f"{base}/step", {"ticks": 10})
        status, s = http("GET", base)
    status, lta = http("GET", f"{base}/lta")
    assert status == 200 and s["settled"]
    fresh = core.NeuralField(free, goal, cost=cost)
    fresh.run(lta["tick"])
    np.testing.assert_array_equal(np.array(lta["lta"]), fresh.lta)
    http("DELETE", base)


def test_the_robot_walks_the_path_the_session_plans(live_server):
    """Issue 24 defect 1: with a wall across the paper demo the robot took other tied ways
    than `/path` (up to the top edge); both follow the controller's tie rule."""
    status, s = http("POST", f"{live_server.url}/api/sessions", {"map": "paper-demo"})
    assert status == 201, s
    sid = s["id"]
    paint(live_server, sid, [[25, c] for c in range(40, 100)])
    status, _ = http("POST", f"{live_server.url}/api/sessions/{sid}/run", {})
    assert status == 200
    status, plan = http("POST", f"{live_server.url}/api/sessions/{sid}/path", {})
    assert status == 200 and plan["reached"], plan
    http("POST", f"{live_server.url}/api/sessions/{sid}/play", {"fps": 120})
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        robot(live_server, sid, action="walk", speed=120)
        events = robot_events(ws, lambda e: e["state"] == "reached", timeout=60)
    walked = [s["start"]] + [e["cell"] for e in events if e["step"] > 0]
    assert walked == plan["path"]


def test_a_walk_after_reaching_the_goal_walks_again_from_the_start(live_server):
    """Issue 24 defect 2: the second walk went walking -> reached at once, no step taken."""
    free = np.ones((6, 12), dtype=bool)
    start, goal = (3, 1), (3, 10)
    sid = create_session(live_server, free, start, goal)
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        robot(live_server, sid, action="walk", speed=60)
        robot_events(ws, lambda e: e["state"] == "reached")
        again = robot(live_server, sid, action="walk")["robot"]
        assert again["cell"] == list(start) and again["state"] == "walking"
        assert again["steps"] == 0 and again["speed"] == 60
        events = robot_events(ws, lambda e: e["state"] == "reached")
    assert events[-1]["cell"] == list(goal) and events[-1]["step"] == 9
    placed = robot(live_server, sid, action="place", cell=[0, 5])["robot"]
    assert placed["cell"] == [0, 5] and placed["state"] == "idle"
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        robot(live_server, sid, action="walk")
        robot_events(ws, lambda e: e["state"] == "reached")
        again = robot(live_server, sid, action="walk")["robot"]
        assert again["cell"] == [0, 5] and again["steps"] == 0  # from where it was placed
