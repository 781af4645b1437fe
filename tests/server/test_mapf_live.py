"""POST /api/mapf on a real `neurofield serve`: plans that pass the independent validator,
grids as rows, packed or a library map, and 422s that name the agent."""

from __future__ import annotations

import json
import typing
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from neurofield.core import paper_setup
from neurofield.core.mapf import SOLVERS, read_instance, validate
from neurofield.server.schemas import MapfSolver
from serversupport import packed

pytestmark = pytest.mark.slow
DATA = Path(__file__).resolve().parents[1] / "data" / "mapf"
POCKET = {"rows": ["...", "#.#"]}
SWAP = [{"start": [0, 0], "goal": [0, 2]}, {"start": [0, 2], "goal": [0, 0]}]


def post(server, body, timeout: float = 120.0):
    req = urllib.request.Request(
        f"{server.url}/api/mapf",
        data=json.dumps(body).encode(),
        method="POST",
        headers={"content-type": "application/json"},
    )
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read() or b"null")


def valid(free, agents, out):
    """The answer's plan checked by core.mapf.validate, its figures recomputed."""
    starts = [tuple(a["start"]) for a in agents]
    goals = [tuple(a["goal"]) for a in agents]
    check = validate(free, starts, goals, out["paths"])
    assert (out["sum_of_costs"], out["makespan"], out["costs"]) == (
        check.sum_of_costs,
        check.makespan,
        check.costs,
    )
    assert out["sum_of_costs"] >= out["lower_bound"]
    return check


def test_the_schemas_solvers_are_cores():
    assert typing.get_args(MapfSolver) == SOLVERS


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_corridor_swap_through_the_pocket(live_server, solver):
    status, out = post(live_server, {"grid": POCKET, "agents": SWAP, "solver": solver})
    assert status == 200, out
    assert out["solved"] and out["solver"] == solver
    assert (out["sum_of_costs"], out["makespan"], out["lower_bound"]) == (7, 4, 4)
    assert out["gap"] == pytest.approx(0.75)
    valid(np.array([[True] * 3, [False, True, False]]), SWAP, out)


def test_a_packed_grid_plans_the_same(live_server):
    free = np.array([[True] * 3, [False, True, False]])
    status, out = post(live_server, {"grid": packed(free), "agents": SWAP})
    assert status == 200, out
    assert out["sum_of_costs"] == 7
    valid(free, SWAP, out)


def test_a_library_map_by_name(live_server):
    free, _, _ = paper_setup(seed=0)
    cells = np.argwhere(free)
    rng = np.random.default_rng(3)
    picks = cells[rng.choice(len(cells), 40, replace=False)].tolist()
    agents = [{"start": s, "goal": g} for s, g in zip(picks[:20], picks[20:], strict=True)]
    status, out = post(live_server, {"map": "paper-demo", "agents": agents})
    assert status == 200, out
    assert out["solved"]
    valid(free, agents, out)


def test_a_movingai_instance_of_100_agents(live_server):
    free, inst = read_instance(
        DATA / "random-32-32-20.map", DATA / "random-32-32-20-random-1.scen", agents=100
    )
    rows = ["".join("." if v else "@" for v in row) for row in free]
    agents = [
        {"start": list(s), "goal": list(g)} for s, g in zip(inst.starts, inst.goals, strict=True)
    ]
    status, out = post(live_server, {"grid": {"rows": rows}, "agents": agents})
    assert status == 200, out
    assert out["solved"] and len(out["paths"]) == 100
    valid(free, agents, out)


def test_no_plan_is_an_answer_not_an_error(live_server):
    body = {"grid": {"rows": ["..."]}, "agents": SWAP, "time_limit": 5}
    status, out = post(live_server, body)
    assert status == 200, out
    assert not out["solved"] and out["paths"] == [] and out["sum_of_costs"] is None
    assert out["reason"].startswith("no plan exists")


@pytest.mark.parametrize(
    ("body", "status", "detail"),
    [
        (
            {"agents": [{"start": [0, 0], "goal": [0, 2]}, {"start": [0, 0], "goal": [1, 1]}]},
            422,
            "agents[1].start (0, 0) is also agents[0].start: two agents on one cell",
        ),
        (
            {"agents": [{"start": [0, 0], "goal": [0, 2]}, {"start": [1, 1], "goal": [0, 2]}]},
            422,
            "agents[1].goal (0, 2) is also agents[0].goal: two agents on one cell",
        ),
        (
            {"agents": [{"start": [1, 0], "goal": [0, 2]}]},
            422,
            "agents[0].start (1, 0) is on an obstacle",
        ),
        (
            {"agents": [{"start": [0, 0], "goal": [2, 0]}]},
            422,
            "agents[0].goal (2, 0) is off the 2 x 3 map",
        ),
        ({"agents": []}, 422, "agents: List should have at least 1 item after validation"),
        ({"agents": SWAP, "time_limit": 11}, 422, "time_limit: at most 10 s on this server"),
        ({"agents": SWAP, "time_limit": 0}, 422, "time_limit: Input should be greater than 0"),
        ({"agents": SWAP, "map": "paper-demo"}, 422, "grid: give exactly one of `grid` and `map`"),
    ],
)
def test_bad_requests_name_what_is_wrong(live_server, body, status, detail):
    got, out = post(live_server, {"grid": POCKET, **body})
    assert got == status, out
    assert out["detail"].startswith(detail), out["detail"]


def test_an_unreachable_goal_names_its_agent(live_server):
    body = {
        "grid": {"rows": ["..#..", "..#.."]},
        "agents": [{"start": [0, 0], "goal": [0, 1]}, {"start": [1, 0], "goal": [0, 4]}],
    }
    status, out = post(live_server, body)
    assert status == 422
    assert out["detail"] == (
        "agents[1].goal (0, 4) cannot be reached from agents[1].start (1, 0) (agent 1)"
    )


def test_library_maps_that_do_not_fit(live_server):
    status, out = post(live_server, {"map": "no-such-map", "agents": SWAP})
    assert (status, out["detail"]) == (404, "map: no map named 'no-such-map'")
    status, out = post(live_server, {"map": "building-3d", "agents": SWAP})
    assert status == 422
    assert out["detail"] == "map: 'building-3d' has 3 axes; MAPF needs a 2-D map"
