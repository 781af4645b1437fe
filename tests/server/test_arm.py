"""The arm service: POST /api/arm/plan and arm sessions (C-space torus) over real HTTP
and websocket traffic through Starlette's TestClient."""

from __future__ import annotations

import base64
import math

import numpy as np
import pytest
from fastapi.testclient import TestClient
from neurofield.core.cspace import PlanarArm
from neurofield.server import wire
from neurofield.server.app import create_app
from serversupport import app_settings

from neurofield import core

TWO_PI = 2 * math.pi
ARM = {"links": [1.0, 0.8], "circles": [[0.0, 1.3, 0.25]], "resolution": 60}


@pytest.fixture
def settings(tmp_path):
    return app_settings(
        data_dir=tmp_path / "data",
        scene=False,
        demo=False,
        max_sessions=4,
        arm_max_links=3,
        arm_max_resolution=200,
        arm_max_cells=100_000,
        arm_max_obstacles=8,
    )


@pytest.fixture
def client(settings):
    with TestClient(create_app(settings)) as c:
        yield c


def unpack(grid) -> np.ndarray:
    bits = np.frombuffer(base64.b64decode(grid["packed"]), dtype=np.uint8)
    n = int(np.prod(grid["shape"]))
    return np.unpackbits(bits, count=n, bitorder="little").astype(bool).reshape(grid["shape"])


# -- POST /api/arm/plan -----------------------------------------------------------------------
def test_plan_goes_the_short_way_through_the_seam(client):
    body = {**ARM, "start": [0.4, 0.3], "goal": [TWO_PI - 0.4, 0.3], "include_cspace": True}
    r = client.post("/api/arm/plan", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["reached"] is True and out["reason"] is None
    path = np.array(out["path"])
    np.testing.assert_allclose(path[0], [0.4, 0.3])
    np.testing.assert_allclose(path[-1], [-0.4, 0.3])  # the goal, one turn down
    assert np.abs(np.diff(path, axis=0)).max() <= TWO_PI / 60 + 1e-12  # no jump at the seam
    np.testing.assert_allclose(out["tip"], PlanarArm([1.0, 0.8]).tip(path))
    cs = PlanarArm([1.0, 0.8]).cspace(circles=[(0.0, 1.3, 0.25)], resolution=60)
    np.testing.assert_array_equal(unpack(out["cspace"]), cs.free)
    ref = core.plan(cs.free, cs.cell(body["start"]), cs.cell(body["goal"]), periodic=True)
    assert out["cells"] == ref.path.tolist()
    assert out["cost"] == ref.cost == 7.0  # cells 3, 2, 1, 0, 59, 58, 57, 56
    assert out["periodic"] == [True, True] and out["resolution"] == 60


def test_a_plan_with_start_equal_to_goal_is_just_the_start(client):
    """Issue 24 defect 7: it went out to the cell's centre and back,
    [[0, 0], [0.035, 0.035], [0, 0]]; within one cell it is the straight move."""
    for start, goal, path in (
        ([0.0, 0.0], [0.0, 0.0], [[0.0, 0.0]]),
        ([0.0, 0.0], [TWO_PI, 0.0], [[0.0, 0.0]]),  # the same pose, a turn apart
        ([0.01, 0.0], [0.02, 0.05], [[0.01, 0.0], [0.02, 0.05]]),  # one cell, two poses
    ):
        r = client.post("/api/arm/plan", json={**ARM, "start": start, "goal": goal})
        assert r.status_code == 200, r.text
        out = r.json()
        assert out["reached"] and out["cost"] == 0.0 and out["cells"] == [[0, 0]]
        np.testing.assert_allclose(out["path"], path, atol=1e-12)
        assert len(out["tip"]) == len(path)


def test_plan_of_three_links_with_polygons_and_limits(client):
    body = {
        "links": [0.6, 0.5, 0.4],
        "polygons": [[[0.8, 0.6], [1.4, 0.6], [1.4, 1.2], [0.8, 1.2]]],
        "joint_limits": [[-2.0, 2.0], None, None],
        "thickness": 0.05,
        "resolution": 24,
        "start": [-1.0, 0.2, 0.2],
        "goal": [1.5, 0.2, 0.2],
        "metric": "octile",
    }
    out = client.post("/api/arm/plan", json=body).json()
    assert out["reached"] is True
    assert out["periodic"] == [False, True, True] and out["origins"] == [-2.0, 0.0, 0.0]
    path = np.array(out["path"])
    assert path[:, 0].min() >= -2.0 and path[:, 0].max() <= 2.0
    np.testing.assert_allclose(path[[0, -1]], [body["start"], body["goal"]])


def test_an_unreachable_goal_is_an_answer_not_an_error(client):
    posts = [[0.5 * math.cos(a), 0.5 * math.sin(a), 0.08] for a in (1.2, math.pi - 1.2)]
    body = {"links": [1.0, 0.8], "circles": posts, "resolution": 72}
    r = client.post("/api/arm/plan", json={**body, "start": [4.712, 0.0], "goal": [1.571, 0.0]})
    assert r.status_code == 200
    assert r.json()["reached"] is False
    assert r.json()["reason"] == "goal is not reachable from start"


@pytest.mark.parametrize(
    ("change", "status", "detail"),
    [
        ({"links": [1.0, -0.8]}, 422, "links[1]: Input should be greater than 0"),
        ({"links": []}, 422, "links: List should have at least 1 item after validation"),
        ({"links": [1, 1, 1, 1], "start": [0, 0, 0, 0]}, 422, "links: at most 3 links, got 4"),
        ({"resolution": 2}, 422, "resolution: Input should be greater than or equal to 3"),
        ({"resolution": 201}, 422, "resolution: must be from 3 to 200, got 201"),
        (
            {"links": [1, 1, 0.5], "resolution": 50, "start": [2, 0, 0], "goal": [3, 0, 0]},
            413,
            "resolution: 50^3 = 125000 C-space cells is over the limit of 100000 cells",
        ),
        ({"start": [0.0, 0.0]}, 422, "start: the pose collides with an obstacle (cell [0, 0])"),
        ({"goal": [1.0]}, 422, "goal: must be 2 finite joint angles [rad], got [1.0]"),
        ({"circles": [[0, 3, -1]]}, 422, "circles[0]: has a negative radius -1.0"),
        ({"circles": [[0, 3]]}, 422, "circles[0]: List should have at least 3 items"),
        ({"circles": [[5, 5, 0.1]] * 9}, 422, "circles: 9 circles and polygons is over the limit"),
        ({"polygons": [[[0, 3], [1, 3]]]}, 422, "polygons[0]: List should have at least 3 items"),
        ({"joint_limits": [[1.0, 0.0], None]}, 422, "joint_limits[0]: must be finite with lo < hi"),
        ({"joint_limits": [None]}, 422, "joint_limits: one [lo, hi] or null per link (2), got 1"),
        ({"thickness": -0.1}, 422, "thickness: Input should be greater than or equal to 0"),
        ({"resolution": 60.5}, 422, "resolution: Input should be a valid integer"),
        ({"metric": "taxi"}, 422, "metric: Input should be"),
    ],
)
def test_bad_input_is_a_clear_error_naming_the_field(client, change, status, detail):
    body = {"links": [1.0, 0.8], "circles": [[1.0, 0.0, 0.2]], "resolution": 60}
    body |= {"start": [2.0, 0.5], "goal": [3.0, -0.5]} | change
    r = client.post("/api/arm/plan", json=body)
    assert r.status_code == status, r.text
    assert r.json()["detail"].startswith(detail), r.json()["detail"]


# -- arm sessions -----------------------------------------------------------------------------
def new_arm_session(client, **extra) -> dict:
    r = client.post(
        "/api/arm/sessions", json={**ARM, "start": [0.4, 0.3], "goal": [5.9, 0.3]} | extra
    )
    assert r.status_code == 201, r.text
    return r.json()


def test_an_arm_session_holds_its_c_space_and_its_poses(client):
    s = new_arm_session(client)
    cs = PlanarArm([1.0, 0.8]).cspace(circles=[(0.0, 1.3, 0.25)], resolution=60)
    assert (s["height"], s["width"]) == (60, 60)
    assert s["grid"]["rows"] == core.maps.format_rows(cs.free)
    assert s["start"] == list(cs.cell([0.4, 0.3])) and s["goal"] == list(cs.cell([5.9, 0.3]))
    assert s["arm"] == {
        **ARM,
        "polygons": [],
        "thickness": 0.0,
        "joint_limits": None,
        "start": [0.4, 0.3],
        "goal": [5.9, 0.3],
        "start_free": True,
        "goal_free": True,
        "periodic": [True, True],
        "origins": [0.0, 0.0],
    }
    assert client.get(f"/api/sessions/{s['id']}").json()["arm"] == s["arm"]
    grid_session = client.post(
        "/api/sessions", json={"grid": {"rows": ["..."]}, "start": [0, 0], "goal": [0, 2]}
    ).json()
    assert grid_session["arm"] is None


def test_the_wave_runs_on_the_torus_and_wraps_at_the_seam(client):
    s = new_arm_session(client)
    sid = s["id"]
    cs = PlanarArm([1.0, 0.8]).cspace(circles=[(0.0, 1.3, 0.25)], resolution=60)
    hops = core.exact_distance(cs.free, tuple(s["goal"]), periodic=True)
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        ws.send_json({"type": "step", "ticks": 6})
        tick, active = wire.decode_frame(ws.receive_bytes())
    assert tick == 6 and active.shape == (60, 60)
    rho = np.where(np.isfinite(hops), hops, 10**6).astype(np.int64)
    expected = (rho < 6) & ((6 - 1 - rho) % 2 == 0)  # docs/design.md §1.3 closed form
    np.testing.assert_array_equal(active, expected)
    # the goal sits at q0 = 5.9 (cell 56): the wave has crossed to the cells at q0 ~ 0
    assert active[:3].any()
    r = client.post(f"/api/sessions/{sid}/run")
    assert r.json()["reached_tick"] == int(hops[tuple(s["start"])]) + 1 == 8


def test_moving_an_obstacle_rebuilds_the_c_space_and_restarts_the_wave(client):
    sid = new_arm_session(client)["id"]
    client.post(f"/api/sessions/{sid}/step", json={"ticks": 3})
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        r = client.patch(f"/api/arm/sessions/{sid}", json={"circles": [[-1.2, -0.6, 0.3]]})
        assert r.status_code == 200, r.text
        event = ws.receive_json()
        assert event["type"] == "reset" and event["reason"] == "arm"
        assert event["session"]["arm"]["circles"] == [[-1.2, -0.6, 0.3]]
        assert wire.decode_frame(ws.receive_bytes())[0] == 0
    moved = PlanarArm([1.0, 0.8]).cspace(circles=[(-1.2, -0.6, 0.3)], resolution=60)
    assert r.json()["grid"]["rows"] == core.maps.format_rows(moved.free)
    assert r.json()["tick"] == 0


def test_an_obstacle_moved_onto_the_start_pose_keeps_the_pose_without_a_cell(client):
    sid = new_arm_session(client)["id"]
    tip = PlanarArm([1.0, 0.8]).tip([0.4, 0.3])
    r = client.patch(f"/api/arm/sessions/{sid}", json={"circles": [[*tip, 0.1]]})
    s = r.json()
    assert s["arm"]["start"] == [0.4, 0.3] and s["arm"]["start_free"] is False
    assert s["start"] is None
    r = client.post(f"/api/arm/sessions/{sid}/path")
    assert r.status_code == 422
    assert r.json()["detail"].startswith("start: the pose collides with an obstacle")
    s = client.patch(f"/api/arm/sessions/{sid}", json={"circles": []}).json()
    assert s["arm"]["start_free"] is True and s["start"] is not None


def test_arm_session_path_answers_in_angles_and_tells_the_viewers(client):
    sid = new_arm_session(client)["id"]
    with client.websocket_connect(f"/api/sessions/{sid}/stream") as ws:
        ws.receive_json()
        ws.receive_bytes()
        out = client.post(f"/api/arm/sessions/{sid}/path").json()
        event = ws.receive_json()
    assert out["reached"] is True
    np.testing.assert_allclose(out["path"][0], [0.4, 0.3])
    np.testing.assert_allclose(out["path"][-1], [5.9 - TWO_PI, 0.3])
    assert event["type"] == "path" and event["path"] == out["cells"]
    assert event["angles"] == out["path"] and event["tip"] == out["tip"]
    generic = client.post(f"/api/sessions/{sid}/path").json()
    assert generic["path"] == out["cells"] and generic["angles"] == out["path"]


def test_new_poses_must_be_free_and_params_still_apply(client):
    sid = new_arm_session(client)["id"]
    r = client.patch(f"/api/arm/sessions/{sid}", json={"goal": [1.62, 0.0]})
    assert r.status_code == 422 and r.json()["detail"].startswith("goal: the pose collides")
    r = client.patch(f"/api/arm/sessions/{sid}", json={"goal": [3.0, 0.5]})
    assert r.json()["arm"]["goal"] == [3.0, 0.5]
    r = client.patch(f"/api/sessions/{sid}", json={"params": {"metric": "octile"}})
    assert r.status_code == 200 and r.json()["arm"]["goal"] == [3.0, 0.5]


@pytest.mark.parametrize(
    ("method", "path", "body", "detail"),
    [
        ("post", "/paint", {"cells": [[1, 1]]}, "cells: an arm session's grid is its C-space"),
        ("post", "/random", {"density": 0.2}, "density: an arm session's grid is its C-space"),
        ("post", "/demo", None, "grid: an arm session's grid is its C-space"),
        ("patch", "", {"grid": {"rows": ["..."]}}, "grid: an arm session's grid is its C-space"),
        ("patch", "", {"start": [1, 1]}, "start: an arm session's start and goal are poses"),
    ],
)
def test_grid_edits_of_an_arm_session_are_refused(client, method, path, body, detail):
    sid = new_arm_session(client)["id"]
    r = getattr(client, method)(f"/api/sessions/{sid}{path}", json=body)
    assert r.status_code == 422 and r.json()["detail"].startswith(detail), r.text


def test_arm_session_errors(client):
    r = client.post("/api/arm/sessions", json={**ARM, "links": [1.0, 0.5, 0.3]})
    assert r.status_code == 422
    assert r.json()["detail"].startswith("links: List should have at most 2 items")
    r = client.post("/api/arm/sessions", json={"links": [1.0, 0.8]})
    assert r.json()["detail"] == "resolution: Field required"
    assert client.patch("/api/arm/sessions/nope", json={}).status_code == 404
    grid = client.post("/api/sessions", json={"grid": {"rows": ["..."]}}).json()
    r = client.patch(f"/api/arm/sessions/{grid['id']}", json={"circles": []})
    assert r.status_code == 422 and r.json()["detail"].endswith("holds a grid, not an arm")


def test_the_document_states_the_settings_limits_and_the_routes_keep_them(client):
    """The schema's bounds are this server's (settings: 200 cells a joint, 3 links), and a
    session arm has exactly 2 links: valid by the document is accepted, past it refused."""
    parts = client.get("/openapi.json").json()["components"]["schemas"]
    for model in ("ArmPlanRequest", "ArmSessionCreate", "ArmSessionPatch"):
        res = parts[model]["properties"]["resolution"]
        res = next(x for x in res.get("anyOf", [res]) if x.get("type") == "integer")
        assert (res["minimum"], res["maximum"]) == (3, 200), model
    assert parts["ArmPlanRequest"]["properties"]["links"]["maxItems"] == 3
    links = parts["ArmSessionCreate"]["properties"]["links"]
    assert (links["minItems"], links["maxItems"]) == (2, 2)
    body = {"links": [1.0, 0.8], "start": [2.0, 0.5], "goal": [3.0, -0.5]}
    for resolution, status in ((3, 200), (200, 200), (200.0, 200), (201, 422)):
        r = client.post("/api/arm/plan", json={**body, "resolution": resolution})
        assert r.status_code == status, (resolution, r.text)
    sid = new_arm_session(client)["id"]
    r = client.patch(f"/api/arm/sessions/{sid}", json={"resolution": 72.0})
    assert r.status_code == 200 and r.json()["arm"]["resolution"] == 72


def test_two_changes_at_once_both_apply(settings, monkeypatch):
    """A PATCH of the obstacles rebuilds the C-space outside the lock; a PATCH of the goal
    that lands meanwhile must not be lost when the rebuilt arm is swapped in."""
    import threading

    from neurofield.server import arms
    from neurofield.server.sessions import SessionManager, arm_state

    manager = SessionManager()
    spec = arms.ArmSpec.from_body(ARM)
    session = manager.create_arm(arm_state(spec, [0.4, 0.3], [5.9, 0.3], settings))
    entered, release = threading.Event(), threading.Event()
    real_build = arms.build

    def slow_build(s):
        entered.set()
        release.wait(10)
        return real_build(s)

    monkeypatch.setattr(arms, "build", slow_build)
    moved = threading.Thread(
        target=session.change_arm,
        args=(settings,),
        kwargs={"spec_changes": {"circles": ((-1.2, -0.6, 0.3),)}},
    )
    moved.start()
    assert entered.wait(10)
    session.change_arm(settings, spec_changes={}, goal=[3.0, 0.5])  # no rebuild: lands first
    monkeypatch.setattr(arms, "build", real_build)
    release.set()
    moved.join(10)
    assert session.arm.goal == (3.0, 0.5)
    assert session.arm.spec.circles == ((-1.2, -0.6, 0.3),)
    manager.close()


# -- one rule for what an arm session accepts --------------------------------------------------
# An arm session's grid, cost layer, start and goal come from its arm: whatever would set them
# another way is a 422 naming the field (never a 500); everything else is the base session's.
@pytest.mark.parametrize(
    ("method", "path", "body", "detail"),
    [
        ("patch", "/api/arm/sessions/{}", {"resolution": None}, "resolution: Input should be"),
        ("patch", "/api/arm/sessions/{}", {"links": None}, "links: Input should be"),
        ("post", "/api/sessions/{}/inflate", {"inflation_radius": 1}, "inflation_radius: an arm"),
        ("patch", "/api/sessions/{}", {"cost": None}, "cost: an arm session's grid is its C-space"),
        ("patch", "/api/sessions/{}", {"cost": [[2.0]]}, "cost: an arm session's grid is its"),
        (
            "post",
            "/api/sessions/{}/movers",
            {"movers": [{"cells": [[1, 1], [2, 2]], "velocity": [1, 0]}]},
            "movers: an arm session's grid is its C-space",
        ),
    ],
)
def test_what_would_set_an_arm_sessions_grid_another_way_is_a_422(
    client, method, path, body, detail
):
    sid = new_arm_session(client)["id"]
    before = client.get(f"/api/sessions/{sid}").json()
    r = getattr(client, method)(path.format(sid), json=body)
    assert r.status_code == 422, r.text
    assert r.json()["detail"].startswith(detail), r.json()["detail"]
    after = client.get(f"/api/sessions/{sid}").json()
    assert after == before  # nothing changed


def test_an_arm_session_accepts_what_does_not_edit_its_grid(client):
    sid = new_arm_session(client)["id"]
    assert client.delete(f"/api/sessions/{sid}/movers").status_code == 200  # none to remove
    r = client.patch(f"/api/sessions/{sid}", json={"params": {"metric": "octile"}})
    assert r.status_code == 200 and r.json()["params"]["metric"] == "octile"
    assert client.post(f"/api/sessions/{sid}/step", json={"ticks": 3}).json()["tick"] == 3
    assert client.post(f"/api/sessions/{sid}/path").json()["reached"] is True
