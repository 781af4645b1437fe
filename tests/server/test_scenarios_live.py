"""MAPF scenarios on a real `neurofield serve`: MovingAI .scen files stored by name beside
the map library, and POST /api/mapf taking a scenario and a count (its first k agents)."""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from neurofield.core.mapf import read_instance, validate

pytestmark = pytest.mark.slow
DATA = Path(__file__).resolve().parents[1] / "data" / "mapf"
MAP, SCEN = DATA / "random-32-32-20.map", DATA / "random-32-32-20-random-1.scen"
ROOM_SCEN = DATA / "room-32-32-4-even-1.scen"


def call(server, method, path, body=None, *, raw: bytes | None = None):
    """``(status, answer)``: JSON answers decoded, text ones as str."""
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    headers = {"content-type": "text/plain" if raw is not None else "application/json"}
    req = urllib.request.Request(f"{server.url}{path}", data=data, method=method, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=120) as r:
            status, text, ctype = r.status, r.read(), r.headers.get("content-type", "")
    except urllib.error.HTTPError as exc:
        status, text, ctype = exc.code, exc.read(), exc.headers.get("content-type", "")
    if ctype.startswith("application/json"):
        return status, json.loads(text or b"null")
    return status, text.decode()


def rows(free):
    return ["".join("." if v else "@" for v in row) for row in free]


@pytest.fixture(scope="module")
def stored(live_server):
    """The random-32-32-20 map in the library and its first random scenario stored."""
    free, inst = read_instance(MAP, SCEN)
    status, out = call(
        live_server, "PUT", "/api/maps/random-32-32-20", {"grid": {"rows": rows(free)}}
    )
    assert status == 200, out
    status, info = call(live_server, "PUT", "/api/scenarios/r1", raw=SCEN.read_bytes())
    assert status == 200, info
    return free, inst, info


def test_a_stored_scenario_is_listed_and_read_back(live_server, stored):
    _, inst, info = stored
    assert {k: info[k] for k in ("name", "map", "height", "width", "agents")} == {
        "name": "r1",
        "map": "random-32-32-20.map",
        "height": 32,
        "width": 32,
        "agents": len(inst.starts),
    }
    assert len(inst.starts) == 409  # the file's lines after 'version 1'
    status, listed = call(live_server, "GET", "/api/scenarios")
    assert status == 200 and [s["name"] for s in listed] == ["r1"]
    assert listed[0] == info
    status, text = call(live_server, "GET", "/api/scenarios/r1")
    assert status == 200 and text == SCEN.read_text()


def test_mapf_takes_the_scenarios_first_k_agents(live_server, stored):
    free, inst, _ = stored
    body = {"map": "random-32-32-20", "scenario": "r1", "agents_count": 100}
    status, out = call(live_server, "POST", "/api/mapf", body)
    assert status == 200, out
    assert out["solved"] and len(out["paths"]) == 100
    starts, goals = inst.starts[:100], inst.goals[:100]
    assert [tuple(p[0]) for p in out["paths"]] == starts
    check = validate(free, starts, goals, out["paths"])
    assert (check.sum_of_costs, check.makespan) == (out["sum_of_costs"], out["makespan"])
    # the same instance spelled out as agents (and on the grid as rows) plans the same
    agents = [{"start": list(s), "goal": list(g)} for s, g in zip(starts, goals, strict=True)]
    status, spelled = call(
        live_server, "POST", "/api/mapf", {"grid": {"rows": rows(free)}, "agents": agents}
    )
    assert status == 200, spelled
    assert spelled["paths"] == out["paths"] and spelled["lower_bound"] == out["lower_bound"]
    # without a count: every agent of the scenario
    status, every = call(
        live_server, "POST", "/api/mapf", {"map": "random-32-32-20", "scenario": "r1"}
    )
    assert status == 200 and every["solved"] and len(every["paths"]) == 409, every
    validate(free, inst.starts, inst.goals, every["paths"])


@pytest.mark.parametrize(
    ("body", "status", "detail"),
    [
        (
            {"scenario": "nope", "agents_count": 3},
            404,
            "scenario: no scenario named 'nope'",
        ),
        (
            {"scenario": "r1", "agents_count": 410},
            422,
            "agents_count: scenario 'r1' has 409 agents, 410 were asked for",
        ),
        (
            {"scenario": "r1", "agents_count": 0},
            422,
            "agents_count: Input should be greater than or equal to 1",
        ),
        (
            {"scenario": "r1", "agents": [{"start": [0, 0], "goal": [0, 1]}]},
            422,
            "agents: give exactly one of `agents` and `scenario`",
        ),
        ({}, 422, "agents: give exactly one of `agents` and `scenario`"),
        (
            {"agents": [{"start": [0, 0], "goal": [0, 1]}], "agents_count": 1},
            422,
            "agents_count: only with `scenario`",
        ),
    ],
)
def test_bad_scenario_requests_name_what_is_wrong(live_server, stored, body, status, detail):
    got, out = call(live_server, "POST", "/api/mapf", {"map": "random-32-32-20", **body})
    assert got == status, out
    assert out["detail"].startswith(detail), out


def test_a_scenario_for_another_map_is_refused(live_server, stored):
    # paper-demo is not 32 x 32: the .scen names its map's size, and it is checked
    status, out = call(
        live_server, "POST", "/api/mapf", {"map": "paper-demo", "scenario": "r1", "agents_count": 5}
    )
    assert status == 422, out
    assert out["detail"].startswith(
        "scenario: 'r1' is for random-32-32-20.map, a 32 x 32 map; map 'paper-demo' is "
    ), out
    body = {"grid": {"rows": ["..."]}, "scenario": "r1", "agents_count": 1}
    status, out = call(live_server, "POST", "/api/mapf", body)
    assert status == 422, out
    assert out["detail"] == (
        "scenario: 'r1' is for random-32-32-20.map, a 32 x 32 map; the grid is 1 x 3"
    )
    # a map of the right size that walls in agent 2's start: the agent is named
    free, inst, _ = stored
    walled = free.copy()
    walled[inst.starts[2]] = False
    body = {"grid": {"rows": rows(walled)}, "scenario": "r1", "agents_count": 3}
    status, out = call(live_server, "POST", "/api/mapf", body)
    assert status == 422, out
    assert out["detail"] == f"scenario 'r1' agent 2's start {inst.starts[2]} is on an obstacle"


def test_scenarios_are_replaced_deleted_and_refused_when_not_scen(live_server, stored):
    status, info = call(live_server, "PUT", "/api/scenarios/room", raw=ROOM_SCEN.read_bytes())
    assert status == 200 and info["map"] == "room-32-32-4.map" and info["agents"] == 130, info
    first = SCEN.read_text().splitlines()[:3]
    status, info = call(live_server, "PUT", "/api/scenarios/room", raw="\n".join(first).encode())
    assert status == 200 and info["map"] == "random-32-32-20.map" and info["agents"] == 2, info
    assert call(live_server, "DELETE", "/api/scenarios/room")[0] == 204
    status, out = call(live_server, "GET", "/api/scenarios/room")
    assert (status, out["detail"]) == (404, "scenario: no scenario named 'room'")
    assert call(live_server, "DELETE", "/api/scenarios/room")[0] == 404
    bad = {
        b"version 1\n0\tm.map\t4\t3\t1\t2\n": "x: line 2: expected 9 tab-separated fields",
        b"version 1\n0\tm.map\t4\t3\t9\t2\t3\t0\t2\n": "x: line 2: start (x=9, y=2) is outside",
        b"version 1\n0\ta.map\t4\t3\t1\t2\t3\t0\t2\n0\tb.map\t4\t3\t1\t2\t3\t0\t2\n": (
            "x: agent 1 is for b.map (3 x 4), agent 0 for a.map (3 x 4): one map a scenario"
        ),
        b"version 1\n": "x: no agents in the scenario",
        b"  \n": "body: empty",
        b"\xff\xfe": "body: not UTF-8 text (byte 0)",
    }
    for raw, detail in bad.items():
        status, out = call(live_server, "PUT", "/api/scenarios/x", raw=raw)
        assert status == 422 and out["detail"].startswith(detail), (raw, out)
    status, out = call(live_server, "PUT", "/api/scenarios/-x", raw=SCEN.read_bytes())
    assert status == 422, out
    assert [s["name"] for s in call(live_server, "GET", "/api/scenarios")[1]] == ["r1"]


def test_scenarios_survive_a_restart(server_factory, tmp_path):
    server = server_factory(tmp_path / "data")
    assert call(server, "PUT", "/api/scenarios/s", raw=SCEN.read_bytes())[0] == 200
    server.stop()
    again = server_factory(tmp_path / "data")
    status, text = call(again, "GET", "/api/scenarios/s")
    assert status == 200 and text == SCEN.read_text()
    free = np.ones((32, 32), dtype=bool)
    body = {"grid": {"rows": rows(free)}, "scenario": "s", "agents_count": 20}
    status, out = call(again, "POST", "/api/mapf", body)
    assert status == 200 and out["solved"], out


def test_a_scenario_over_the_request_limit_needs_a_count(live_server):
    from neurofield.server.schemas import MAX_AGENTS

    side = 70  # 4,900 cells: room for MAX_AGENTS + 1 distinct starts and goals
    cells = [(r, c) for r in range(side) for c in range(side)][: MAX_AGENTS + 1]
    lines = [f"0\tempty.map\t{side}\t{side}\t{c}\t{r}\t{side - 1 - c}\t{r}\t1" for r, c in cells]
    text = "version 1\n" + "\n".join(lines) + "\n"
    status, info = call(live_server, "PUT", "/api/scenarios/big", raw=text.encode())
    assert status == 200 and info["agents"] == MAX_AGENTS + 1, info
    body = {"grid": {"rows": ["." * side] * side}, "scenario": "big"}
    status, out = call(live_server, "POST", "/api/mapf", body)
    assert status == 422, out
    assert out["detail"] == (
        f"agents_count: scenario 'big' has {MAX_AGENTS + 1} agents, at most {MAX_AGENTS} plan "
        "in one request; give agents_count"
    )
    status, out = call(live_server, "POST", "/api/mapf", {**body, "agents_count": 3})
    assert status == 200 and out["solved"] and len(out["paths"]) == 3, out
    assert call(live_server, "DELETE", "/api/scenarios/big")[0] == 204


def test_a_sessions_fleet_takes_a_stored_scenarios_first_agents(live_server, stored):
    # issue 23's gap: a fleet on a session from a stored scenario, as POST /api/mapf takes one
    free, inst, _ = stored
    status, s = call(live_server, "POST", "/api/sessions", {"map": "random-32-32-20"})
    assert status == 201, s
    sid = s["id"]
    body = {"scenario": "r1", "agents_count": 20}
    status, s = call(live_server, "PUT", f"/api/sessions/{sid}/fleet", body)
    assert status == 200, s
    fleet = s["fleet"]
    starts = [list(c) for c in inst.starts[:20]]
    goals = [list(c) for c in inst.goals[:20]]
    assert [a["start"] for a in fleet["agents"]] == starts
    assert [a["goal"] for a in fleet["agents"]] == goals
    assert fleet["solved"] and fleet["cells"] == starts
    check = validate(free, inst.starts[:20], inst.goals[:20], fleet["paths"])
    assert check.sum_of_costs == fleet["sum_of_costs"]
    # the same words as POST /api/mapf's for what is wrong
    bad = [
        ({"scenario": "nope"}, 404, "scenario: no scenario named 'nope'"),
        ({"scenario": "r1", "agents": [{"start": [0, 0], "goal": [0, 1]}]}, 422, "agents: give"),
        ({"agents_count": 3}, 422, "agents: give exactly one of `agents` and `scenario`"),
    ]
    for body, code, detail in bad:
        status, out = call(live_server, "PUT", f"/api/sessions/{sid}/fleet", body)
        assert status == code and out["detail"].startswith(detail), (body, out)
    status, small = call(live_server, "POST", "/api/sessions", {"grid": {"rows": ["...."] * 4}})
    status, out = call(live_server, "PUT", f"/api/sessions/{small['id']}/fleet", {"scenario": "r1"})
    assert status == 422 and out["detail"] == (
        "scenario: 'r1' is for random-32-32-20.map, a 32 x 32 map; the session's grid is 4 x 4"
    ), out
