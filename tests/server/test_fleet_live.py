"""A fleet on a session, on a real `neurofield serve` watched over a real websocket: its
plan passes the independent validator, the agents walk it a step a tick while the session
plays, a wall painted across their way replans them from where they stand (and nobody
steps on it), a goal walled off blocks the fleet until it opens, and bad fleets are 422s
naming the agent."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.core.mapf import validate
from neurofield.server.schemas.fleet import MAX_FLEET_AGENTS
from neurofield.server.sessions import MAX_FLEET_AGENTS as SESSION_MAX
from serversupport import call, create_session, http, stream_events
from websockets.sync.client import connect

pytestmark = pytest.mark.slow


def fleet_events(ws, until, timeout=60.0):
    """Fleet events until ``until(event)`` is true (that one included)."""
    return stream_events(ws, "fleet", until, timeout)


def put_fleet(server, sid, pairs, **extra):
    agents = [{"start": list(s), "goal": list(g)} for s, g in pairs]
    return http("PUT", f"{server.url}/api/sessions/{sid}/fleet", {"agents": agents, **extra})


def walked_the_plan(events, plan):
    """Every step event's cells are the plan's cells at that step (agents stay home)."""
    steps = [e for e in events if e["reason"] == "step"]
    for e in steps:
        assert e["cells"] == [p[min(e["step"], len(p) - 1)] for p in plan], e
    return steps


def test_the_schemas_limit_is_the_sessions():
    assert MAX_FLEET_AGENTS == SESSION_MAX


def test_a_fleet_is_planned_and_walks_its_plan_home(live_server):
    free = np.ones((6, 8), dtype=bool)
    free[2:4, 2:6] = False  # a block the agents go round
    pairs = [((0, 0), (5, 7)), ((5, 7), (0, 0)), ((0, 7), (5, 0)), ((5, 0), (0, 7))]
    sid = create_session(live_server, free, (0, 3), (5, 3))
    status, s = call(live_server, "GET", sid, "")
    assert status == 200 and s["fleet"] is None  # the summary has it, null without one
    status, s = put_fleet(live_server, sid, pairs)
    assert status == 200, s
    fleet = s["fleet"]
    assert fleet["state"] == "walking" and fleet["solved"] and fleet["step"] == 0
    assert fleet["cells"] == [list(a) for a, _ in pairs]
    assert [a["goal"] for a in fleet["agents"]] == [list(g) for _, g in pairs]
    starts, goals = [a for a, _ in pairs], [g for _, g in pairs]
    check = validate(free, starts, goals, fleet["paths"])
    assert (check.sum_of_costs, check.makespan) == (fleet["sum_of_costs"], fleet["makespan"])
    assert fleet["lower_bound"] == 4 * 12  # each agent's own way round the block
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 60})[0] == 200
        events = fleet_events(ws, lambda e: e.get("state") == "reached")
    steps = walked_the_plan(events, fleet["paths"])
    assert steps[-1]["step"] == fleet["makespan"] and steps[-1]["cells"] == [list(g) for g in goals]
    status, s = call(live_server, "GET", sid, "")
    assert s["fleet"]["state"] == "reached" and s["fleet"]["steps"] == fleet["makespan"]
    assert s["fleet"]["cells"] == [list(g) for g in goals]
    # the agents stay home while the session plays on
    assert call(live_server, "POST", sid, "/pause")[0] == 200
    assert call(live_server, "GET", sid, "")[1]["fleet"]["steps"] == fleet["makespan"]


def test_a_wall_painted_across_their_way_replans_from_where_they_stand(live_server):
    free = np.ones((7, 40), dtype=bool)
    pairs = [((r, 0), (6 - r, 39)) for r in range(0, 7, 2)] + [((1, 39), (5, 0))]
    sid = create_session(live_server, free, (3, 19), (3, 21))
    status, s = put_fleet(live_server, sid, pairs)
    assert status == 200 and s["fleet"]["state"] == "walking", s
    wall = [[r, 20] for r in range(0, 6)]  # a door at row 6 only
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 10})[0] == 200
        before = fleet_events(ws, lambda e: e["reason"] == "step" and e["step"] >= 2)
        status, out = call(live_server, "POST", sid, "/paint", {"cells": wall, "obstacle": True})
        assert status == 200, out
        events = fleet_events(ws, lambda e: e["reason"] == "replan")
        replan = events[-1]["fleet"]
        stood = events[-2]["cells"] if len(events) > 1 else before[-1]["cells"]
        after = fleet_events(ws, lambda e: e.get("state") == "reached")
    walked_the_plan(before, s["fleet"]["paths"])
    assert replan["replans"] == 1 and replan["step"] == 0 and replan["state"] == "walking"
    assert replan["cells"] == stood  # replanned from where they stood
    assert [p[0] for p in replan["paths"]] == stood
    free[tuple(np.array(wall).T)] = False
    goals = [g for _, g in pairs]
    check = validate(free, [tuple(c) for c in stood], goals, replan["paths"])
    assert check.makespan == replan["makespan"]
    steps = walked_the_plan(after, replan["paths"])
    assert all(free[tuple(c)] for e in steps for c in e["cells"]), "an agent stood on the wall"
    assert steps[-1]["cells"] == [list(g) for g in goals]


def test_a_goal_walled_off_blocks_the_fleet_until_it_opens(live_server):
    free = np.ones((8, 8), dtype=bool)
    sid = create_session(live_server, free, (0, 0), (0, 7))
    status, s = put_fleet(live_server, sid, [((7, 0), (4, 4)), ((7, 7), (0, 4))])
    assert status == 200, s
    ring = [[r, c] for r in range(3, 6) for c in range(3, 6) if (r, c) != (4, 4)]
    status, s = call(live_server, "POST", sid, "/paint", {"cells": ring, "obstacle": True})
    assert status == 200, s
    fleet = s["fleet"]
    assert fleet["state"] == "blocked" and fleet["paths"] == [] and fleet["replans"] == 1
    assert fleet["reason"] == (
        "agents[0].goal (4, 4) cannot be reached from agents[0].cell (7, 0) (agent 0)"
    )
    status, s = call(live_server, "POST", sid, "/paint", {"cells": [[5, 4]], "obstacle": False})
    assert status == 200, s
    assert s["fleet"]["state"] == "walking" and s["fleet"]["replans"] == 2
    free[tuple(np.array(ring).T)] = False
    free[5, 4] = True
    validate(free, [(7, 0), (7, 7)], [(4, 4), (0, 4)], s["fleet"]["paths"])


def test_walls_on_agents_are_refused_new_grids_drop_the_fleet_and_delete_clears(live_server):
    free = np.ones((5, 5), dtype=bool)
    sid = create_session(live_server, free, (0, 0), (4, 4))
    assert put_fleet(live_server, sid, [((1, 1), (3, 3)), ((3, 1), (1, 3))])[0] == 200
    for cell, name in (([3, 1], "fleet agent 1's cell"), ([3, 3], "fleet agent 0's goal")):
        status, out = call(live_server, "POST", sid, "/paint", {"cells": [cell], "obstacle": True})
        assert status == 422, out
        assert out["detail"] == (
            f"cells: [{cell[0]}, {cell[1]}] is {name}; drop the fleet before painting an "
            "obstacle there"
        )
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        rows = [".....", ".....", ".....", ".#...", "....."]  # a wall on agent 1's start
        status, s = call(live_server, "PATCH", sid, "", {"grid": {"rows": rows}})
        assert status == 200 and s["fleet"] is None, s
        (event,) = fleet_events(ws, lambda e: True)
        assert event["reason"] == "dropped: fleet agent 1's cell [3, 1] is an obstacle now"
        assert event["fleet"] is None
        assert put_fleet(live_server, sid, [((0, 1), (0, 3))])[0] == 200
        assert fleet_events(ws, lambda e: True)[0]["reason"] == "set"
        status, s = call(live_server, "DELETE", sid, "/fleet")
        assert status == 200 and s["fleet"] is None, s
        (event,) = fleet_events(ws, lambda e: True)
        assert (event["reason"], event["fleet"]) == ("cleared", None)
    status, s = call(live_server, "POST", sid, "/paint", {"cells": [[3, 3]], "obstacle": True})
    assert status == 200, s  # no fleet: nothing to keep free


@pytest.mark.parametrize(
    ("pairs", "extra", "detail"),
    [
        (
            [((0, 0), (0, 2)), ((0, 0), (2, 2))],
            {},
            "agents[1].start (0, 0) is also agents[0].start: two agents on one cell",
        ),
        ([((1, 1), (0, 2))], {}, "agents[0].start (1, 1) is on an obstacle"),
        ([((0, 0), (9, 0))], {}, "agents[0].goal (9, 0) is off the 3 x 3 map"),
        ([((0, 0), (0, 2))], {"time_limit": 11}, "time_limit: at most 10 s on this server"),
        ([((0, 0), (0, 2))], {"solver": "cbs"}, "solver: Input should be 'lacam'"),
    ],
)
def test_bad_fleets_name_what_is_wrong(live_server, pairs, extra, detail):
    free = np.ones((3, 3), dtype=bool)
    free[1, 1] = False
    sid = create_session(live_server, free, (0, 0), (2, 2))
    status, out = put_fleet(live_server, sid, pairs, **extra)
    assert status == 422, out
    assert out["detail"].startswith(detail), out
    assert call(live_server, "GET", sid, "")[1]["fleet"] is None


def test_a_fleet_needs_a_session(live_server):
    status, out = put_fleet(live_server, "no-such-session", [((0, 0), (0, 1))])
    assert status == 404, out


def test_a_fleet_walks_a_session_without_a_goal(live_server):
    status, s = http("POST", f"{live_server.url}/api/sessions", {"grid": {"rows": ["." * 6] * 5}})
    assert status == 201 and s["goal"] is None, s
    sid = s["id"]
    status, out = call(live_server, "POST", sid, "/play", {"fps": 30})
    assert status == 422 and out["detail"].startswith("goal: the session has no goal"), out
    pairs = [((0, 0), (2, 5)), ((2, 5), (0, 0)), ((1, 0), (1, 5))]
    status, s = put_fleet(live_server, sid, pairs)
    assert status == 200, s
    with connect(f"{live_server.ws_url}/api/sessions/{sid}/stream") as ws:
        assert call(live_server, "POST", sid, "/play", {"fps": 10})[0] == 200
        fleet_events(ws, lambda e: e["reason"] == "step")
        # a paint restarts a session without a goal (no field to follow it): it plays on
        used = {tuple(c) for p in s["fleet"]["paths"] for c in p}
        wall = next([r, c] for r in range(5) for c in range(6) if (r, c) not in used)
        status, out = call(live_server, "POST", sid, "/paint", {"cells": [wall]})
        assert status == 200 and out["playing"], out
        events = fleet_events(ws, lambda e: e["reason"] == "replan")
        replan = events[-1]["fleet"]
        events = fleet_events(ws, lambda e: e.get("state") == "reached")
    steps = walked_the_plan(events, replan["paths"])
    assert steps[-1]["cells"] == [list(g) for _, g in pairs]
    assert replan["replans"] == 1 and wall not in [c for e in steps for c in e["cells"]]
