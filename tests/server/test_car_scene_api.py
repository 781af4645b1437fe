"""POST /api/car/scene on a real `neurofield serve`: it plans the body as POST /api/car/plan
does and opens the lattice in 3-D on 127.0.0.1 (a viser page a browser loads, foreign Hosts
refused); at most `car_scenes` are open, one more stops the oldest; DELETE stops one; bad
bodies are 422s in the plan's words; the server's shutdown stops every scene."""

from __future__ import annotations

import http.client

import httpx
import pytest
from neurofield.server.settings import Settings

from tests.scenesupport import can_listen

pytestmark = pytest.mark.slow
RES = 0.05
BODY = {
    "grid": {"rows": ["." * 40] * 30},
    "resolution": RES,
    "vehicle": {"length": 0.5, "width": 0.3, "turning_radius": 0.5, "headings": 16},
    "start": {"x": 0.4, "y": 0.4, "theta": 0.0},
    "goal": {"x": 1.6, "y": 1.1, "theta": 1.5708},
}


def get(port, host):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.request("GET", "/", headers={"Host": host})
        resp = conn.getresponse()
        return resp.status, resp.read()
    finally:
        conn.close()


def open_scene(server, body=BODY):
    return httpx.post(f"{server.url}/api/car/scene", json=body, timeout=300)


def test_scenes_open_on_localhost_at_most_the_limit_and_close(server_factory):
    server = server_factory(extra_env={"NEUROFIELD_CAR_SCENES": "2", "NEUROFIELD_DEMO": "0"})
    plan = httpx.post(f"{server.url}/api/car/plan", json=BODY, timeout=300).json()
    first = open_scene(server)
    assert first.status_code == 201, first.text
    a = first.json()
    assert a["url"] == f"http://127.0.0.1:{a['port']}/"
    assert a["reached"] and a["poses"] == len(plan["poses"]) and a["voxels"] > 0
    assert (a["open"], a["limit"], a["closed"]) == (1, 2, [])
    status, page = get(a["port"], f"127.0.0.1:{a['port']}")
    assert status == 200 and b"<html" in page.lower()
    status, page = get(a["port"], "evil.example")
    assert status == 400 and b"evil.example" in page
    b = open_scene(server).json()
    assert b["open"] == 2 and b["closed"] == [] and b["port"] != a["port"]
    c = open_scene(server).json()
    assert c["open"] == 2 and c["closed"] == [a["id"]]  # the oldest made room
    assert can_listen(a["port"])  # its viser server is gone
    r = httpx.delete(f"{server.url}/api/car/scene/{b['id']}", timeout=30)
    assert r.status_code == 204 and can_listen(b["port"])
    r = httpx.delete(f"{server.url}/api/car/scene/{b['id']}", timeout=30)
    assert r.status_code == 404
    assert r.json()["detail"] == f"scene: no open scene with id {b['id']!r}"
    # a refusal is the plan's own 422, and opens nothing
    off = {**BODY, "goal": {"x": 9.0, "y": 1.0, "theta": 0.0}}
    r = open_scene(server, off)
    plan_r = httpx.post(f"{server.url}/api/car/plan", json=off, timeout=300)
    assert r.status_code == plan_r.status_code == 422
    assert r.json()["detail"] == plan_r.json()["detail"]
    assert r.json()["detail"].startswith("goal: (9, 1) is off the map")
    # an unreachable goal opens the voxels without a path
    walled = {**BODY, "grid": {"rows": ["." * 40] * 14 + ["#" * 40] + ["." * 40] * 15}}
    d = open_scene(server, walled).json()
    assert not d["reached"] and d["poses"] == 0 and d["reason"]
    assert d["closed"] == [] and d["open"] == 2  # (b was closed)
    # the hybrid engine's arguments reach the scene's plan as they reach POST /api/car/plan
    default = {**BODY, "engine": "hybrid"}  # weight 2, with curves
    d_plan = httpx.post(f"{server.url}/api/car/plan", json=default, timeout=300).json()
    hybrid = {**default, "heuristic_weight": 1.0, "analytic_expansion": False}
    h_plan = httpx.post(f"{server.url}/api/car/plan", json=hybrid, timeout=300).json()
    assert d_plan["primitives"][-1]["analytic"] and not h_plan["primitives"][-1]["analytic"]
    assert len(h_plan["poses"]) != len(d_plan["poses"])
    e = open_scene(server, hybrid).json()
    assert e["reached"] and e["poses"] == len(h_plan["poses"])
    assert server.stop() == 0
    assert can_listen(d["port"])  # shutdown stopped the open scenes


def test_the_limit_is_a_setting_within_bounds():
    assert Settings().car_scenes == 2
    with pytest.raises(ValueError, match="car_scenes"):
        Settings(car_scenes=0)
