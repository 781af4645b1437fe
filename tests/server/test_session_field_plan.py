"""A session plans with the field its viewers watch, on a real `neurofield serve`: `/path`
climbs the session's own LTA at the tick it has reached (running on until the start fires),
answers engine "field" and says so; the stateless `/api/plan` keeps "auto"."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.core.maps import format_rows
from serversupport import hop_distance
from test_live import create_session, http, maze

from neurofield import core

pytestmark = pytest.mark.slow

START, GOAL = (1, 38), (22, 2)


def post(server, path, body=None):
    status, out = http("POST", f"{server.url}{path}", {} if body is None else body)
    assert status == 200, out
    return out


def test_a_session_path_climbs_its_own_field_run_until_the_start_fires(live_server):
    free = maze()
    sid = create_session(live_server, free, START, GOAL)
    out = post(live_server, f"/api/sessions/{sid}/path", {"check": True})
    hops = int(hop_distance(free, GOAL)[START])
    assert out["engine"] == "field" and out["reached"]
    assert out["ticks"] == hops + 1  # the start fired at tick rho + 1 (docs/design.md §1)
    assert out["engine_reason"].startswith(f"field, tick {hops + 1}: the session's own wave")
    assert out["engine_reason"].endswith("; equal to the exact distance")
    assert out["exact_cost"] == hops == out["cost"]
    status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
    assert status == 200
    assert s["tick"] == hops + 1 and s["reached_tick"] == hops + 1  # the viewers' field ran
    fresh = core.plan(free, START, GOAL, engine="field")
    assert out["path"] == fresh.path.tolist()


def test_a_session_run_past_the_start_plans_at_the_tick_it_has_reached(live_server):
    free = maze()
    sid = create_session(live_server, free, START, GOAL)
    post(live_server, f"/api/sessions/{sid}/step", {"ticks": 90})
    out = post(live_server, f"/api/sessions/{sid}/path")
    assert out["engine"] == "field" and out["ticks"] == 90 and "exact_cost" not in out
    assert out["engine_reason"].startswith("field, tick 90:")
    status, s = http("GET", f"{live_server.url}/api/sessions/{sid}")
    assert status == 200
    assert s["tick"] == 90  # planning read the field, it did not tick it
    assert len(out["path"]) - 1 == out["cost"] == hop_distance(free, GOAL)[START]


def test_the_stateless_plan_keeps_auto(live_server):
    body = {"grid": {"rows": format_rows(maze())}, "start": list(START), "goal": list(GOAL)}
    out = post(live_server, "/api/plan", body)
    assert out["engine"] == "astar" and out["engine_reason"].startswith("auto chose astar")


def test_a_metric_the_wave_does_not_run_says_why_it_is_not_the_field(live_server):
    free = np.ones((6, 9), dtype=bool)
    sid = create_session(live_server, free, (0, 0), (5, 8))
    status, out = http(
        "PATCH", f"{live_server.url}/api/sessions/{sid}", {"params": {"metric": "octile"}}
    )
    assert status == 200, out
    out = post(live_server, f"/api/sessions/{sid}/path")
    assert out["engine"] == "exact"
    assert out["engine_reason"].startswith(
        "the session's field runs the chebyshev metric, not 'octile', so its LTA is not "
        "this metric's; auto chose exact"
    )
