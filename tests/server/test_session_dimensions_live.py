"""A session's limits follow its dimension, on a real `neurofield serve`: the inhibition
bound and the slider range a 3-D session serves are the 3-D ones (issue 24, defect 3)."""

from __future__ import annotations

import pytest
from test_live import http

pytestmark = pytest.mark.slow


def test_a_3d_session_serves_its_own_inhibition_bound_and_range(live_server):
    status, config = http("GET", f"{live_server.url}/api/config")
    assert status == 200
    assert config["inhibition_by_ndim"] == {
        "2": {"bound": 10.0, "default": 18.0, "range": {"min": 1.0, "max": 40.0, "step": 0.5}},
        "3": {"bound": 28.0, "default": 54.0, "range": {"min": 1.0, "max": 120.0, "step": 0.5}},
    }
    assert config["inhibition_bound"]["value"] == 10.0  # unchanged: the 2-D sheet's
    status, s = http("POST", f"{live_server.url}/api/sessions", {"map": "building-3d"})
    assert status == 201, s
    assert s["params"]["inhibition"] == 54.0
    assert s["inhibition_bound"] == {"formula": "A >= 3^N - 1 + 2y", "ndim": 3, "value": 28.0}
    assert s["inhibition_range"] == {"min": 1.0, "max": 120.0, "step": 0.5}
    url = f"{live_server.url}/api/sessions/{s['id']}"
    status, s = http("PATCH", url, {"params": {"disturbance": 0.5}})
    assert status == 200 and s["inhibition_bound"]["value"] == 27.0  # 3^3 - 1 + 2y
    status, s = http(
        "PATCH", url, {"grid": {"rows": ["....", "...."]}, "start": [0, 0], "goal": [1, 3]}
    )
    assert status == 200, s
    assert s["params"]["inhibition"] == 18.0 and s["inhibition_range"]["max"] == 40.0
    assert s["inhibition_bound"] == {"formula": "A >= 3^N - 1 + 2y", "ndim": 2, "value": 9.0}
