"""The start-up warm-up: numba's kernels compile before a user's first plan needs them."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.server.app import create_app
from neurofield.server.warmup import WarmUp
from serversupport import app_settings

from neurofield import core

ROOT = Path(__file__).resolve().parents[2]

# In a fresh process: core.warm_up(), then the requests users send first, through the app;
# prints the kernels (numba dispatchers) that got a signature the warm-up did not compile.
_PROBE = textwrap.dedent(
    """
    import json, sys, tempfile
    import numba
    from neurofield import core

    def signatures():
        out = {}
        for name, mod in list(sys.modules.items()):
            if not name.startswith(("neurofield.core", "neurofield.server")):
                continue
            for key, value in vars(mod).items():
                if isinstance(value, numba.core.dispatcher.Dispatcher):
                    out[f"{value.py_func.__module__}.{key}"] = len(value.signatures)
        return out

    core.warm_up()
    before = signatures()
    from fastapi.testclient import TestClient
    from neurofield.core.maps import format_rows
    from neurofield.server.app import create_app
    from neurofield.server.settings import Settings

    free = core.random_map((48, 48), 0.2, seed=3, keep_free=[(0, 0), (47, 47)])
    rows = format_rows(free)
    settings = Settings(
        data_dir=tempfile.mkdtemp(), scene=False, demo=False, warm_up=False,
        allowed_hosts=["testserver"],
    )
    with TestClient(create_app(settings)) as c:
        def ok(r):
            assert r.status_code in (200, 201), r.text
            return r.json()
        base = {"grid": {"rows": rows}, "start": [0, 0], "goal": [47, 47]}
        for metric in core.METRIC_PRESETS:
            for cut in (True, False):
                for lta in (False, True):
                    ok(c.post("/api/plan", json={**base, "metric": metric,
                                                 "corner_cutting": cut, "include_lta": lta}))
        for engine in core.ENGINES:
            ok(c.post("/api/plan", json={**base, "engine": engine}))
        ok(c.post("/api/plan", json={**base, "periodic": True}))
        sid = ok(c.post("/api/sessions", json=base))["id"]
        ok(c.post(f"/api/sessions/{sid}/step", json={"ticks": 20}))
        ok(c.post(f"/api/sessions/{sid}/run", json={}))
        ok(c.post(f"/api/sessions/{sid}/path", json={}))
        ok(c.get(f"/api/sessions/{sid}/lta"))
        ok(c.post(f"/api/sessions/{sid}/paint", json={"cells": [[5, 5]], "obstacle": True}))
        ok(c.post(f"/api/sessions/{sid}/paint", json={"cells": [[6, 6], [6, 7]], "cost": 3}))
        ok(c.post(f"/api/sessions/{sid}/step", json={"ticks": 5}))
        ok(c.post(f"/api/sessions/{sid}/run", json={}))
        ok(c.get(f"/api/sessions/{sid}/lta"))
        agents = [{"start": [0, 0], "goal": [47, 47]}, {"start": [47, 47], "goal": [0, 0]}]
        for solver in ("lacam", "lacam*", "pibt"):
            ok(c.post("/api/mapf", json={"grid": {"rows": rows}, "agents": agents,
                                         "solver": solver, "time_limit": 5}))
        wide = ["." * 300] * 300  # 90,000 free cells: uint32 distance fields
        swap = [{"start": [0, 0], "goal": [0, 1]}, {"start": [0, 1], "goal": [0, 0]}]
        for solver in ("lacam", "pibt"):
            ok(c.post("/api/mapf", json={"grid": {"rows": wide}, "agents": swap,
                                         "solver": solver}))
    after = signatures()
    print(json.dumps({
        "new": sorted(k for k in after if after[k] != before.get(k, 0)),
        "before": before,
    }))
    """
)


def test_warm_up_compiles_every_kernel_the_first_requests_use():
    out = subprocess.run(
        [sys.executable, "-c", _PROBE], cwd=ROOT, capture_output=True, text=True, timeout=900
    )
    assert out.returncode == 0, out.stderr[-3000:]
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["new"] == []  # nothing compiled on a user's request
    compiled = {k for k, n in report["before"].items() if n > 0}
    for kernel in (
        "neurofield.core._jps.jps_search",
        "neurofield.core._astar.astar_search",
        "neurofield.core._exact.bfs_hops",
        "neurofield.core.mapf._fields._bfs_fields",
        "neurofield.core.mapf._pibt.pibt_step",
        "neurofield.core.mapf._pibt.pibt_run",
    ):
        assert kernel in compiled


def test_warm_up_names_a_wrong_group():
    with pytest.raises(ValueError, match="groups: unknown group 'plans'"):
        core.warm_up(("plans",))


def test_health_answers_503_warming_until_the_plan_kernels_are_ready(tmp_path):
    app = create_app(app_settings(data_dir=tmp_path / "d", scene=False, demo=False))
    with TestClient(app) as client:
        warm = WarmUp()  # not started yet: what a server sees in its first moments
        app.state.warm_up = warm
        r = client.get("/api/health")
        assert r.status_code == 503 and r.headers["retry-after"] == "1"
        assert r.json()["status"] == "warming"
        assert r.json()["warm_up"] == {"plan": None, "more": None, "field": None}
        warm.start()
        assert all(warm.wait(group, timeout=600) for group in warm.groups)
        r = client.get("/api/health")
        assert r.status_code == 200 and r.json()["status"] == "ok"
        seconds = r.json()["warm_up"]
        assert set(seconds) == {"plan", "more", "field"} and all(s >= 0 for s in seconds.values())
        assert warm.error is None


def test_a_real_server_warms_up_at_start_and_plans_at_once(server_factory):
    server = server_factory(extra_env={"NEUROFIELD_SCENE": "false"})
    with urllib.request.urlopen(f"{server.url}/api/health", timeout=10) as r:
        health = json.loads(r.read())
    assert health["status"] == "ok" and health["warm_up"]["plan"] >= 0  # ready before 200
    deadline = time.monotonic() + 600
    while health["warm_up"]["field"] is None and time.monotonic() < deadline:
        time.sleep(0.2)  # the field's kernels follow in the background
        with urllib.request.urlopen(f"{server.url}/api/health", timeout=10) as r:
            health = json.loads(r.read())
    assert health["warm_up"]["field"] >= 0
    free = np.ones((16, 16), dtype=bool)
    body = json.dumps({"grid": {"rows": core.maps.format_rows(free)}, "start": [0, 0],
                       "goal": [15, 15]}).encode()  # fmt: skip
    req = urllib.request.Request(
        f"{server.url}/api/plan", body, headers={"content-type": "application/json"}
    )
    with urllib.request.urlopen(req, timeout=60) as r:
        answer = json.loads(r.read())
    assert answer["engine"] == "astar" and answer["cost"] == 15.0


def test_warm_up_can_be_turned_off(server_factory):
    server = server_factory(extra_env={"NEUROFIELD_SCENE": "false", "NEUROFIELD_WARM_UP": "0"})
    with urllib.request.urlopen(f"{server.url}/api/health", timeout=10) as r:
        assert json.loads(r.read())["warm_up"] == {}
