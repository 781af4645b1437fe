"""A session's car can plan with the hybrid engine's options (issue 22): what PUT
/api/sessions/{id}/car takes is what POST /api/car/plan takes, it is echoed in the car's
JSON, and a replan after an edit plans with it again; the options with another engine are a
422 in core's words."""

from __future__ import annotations

import numpy as np
import pytest
from test_car_live import call, collision_free, put_car, session

pytestmark = pytest.mark.slow


def test_a_sessions_car_plans_hybrid_with_its_weight_and_replans_so(live_server):
    free = np.ones((30, 60), dtype=bool)
    sid = session(live_server, free)
    options = {"engine": "hybrid", "heuristic_weight": 3.0, "analytic_expansion": False}
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0), **options)
    assert status == 200, s
    car = s["car"]
    assert (car["engine"], car["heuristic_weight"], car["analytic_expansion"]) == (
        "hybrid",
        3.0,
        False,
    )
    path = car["path"]
    assert path["engine"] == "hybrid" and path["weight"] == 3.0 and path["optimal"] is False
    assert path["analytic_tries"] == 0  # analytic expansion off, as put
    wall = [[r, 40] for r in range(5, 30)]
    status, s = call(live_server, "POST", sid, "/paint", {"cells": wall, "obstacle": True})
    assert status == 200, s
    again = s["car"]["path"]
    assert s["car"]["replans"] == 1 and again["weight"] == 3.0 and again["analytic_tries"] == 0
    free[tuple(np.array(wall).T)] = False
    collision_free(free, again["poses"])
    # the default engine's car echoes no options; with them it is core's 422
    status, s = put_car(live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0))
    assert status == 200 and s["car"]["heuristic_weight"] is None, s
    status, out = put_car(
        live_server, sid, (0.55, 1.55, 0.0), (5.55, 1.55, 0.0), heuristic_weight=2.0
    )
    assert status == 422 and out["detail"] == (
        "heuristic_weight: needs engine='hybrid', not 'astar'"  # auto plans with astar
    ), out
