"""Metres where the map has them, on a real `neurofield serve` (issue 24): `/api/plan` takes
`start_xy`/`goal_xy` with a grid's world frame (ROS map_server convention) and answers
`path_xy`; it plans on a stored map by name, with the map's frame; an imported map opens
with a start and a goal on free cells."""

from __future__ import annotations

import base64

import httpx
import numpy as np
import pytest
from neurofield.core.maps import format_rows, write_ros_map

from neurofield import core

pytestmark = pytest.mark.slow

RES, OX, OY = 0.5, 10.0, -3.0


def centre(cell, height):
    """docs/design.md §11: x = ox + (col + 0.5) * res, y = oy + (H - row - 0.5) * res."""
    row, col = cell
    return [OX + (col + 0.5) * RES, OY + (height - row - 0.5) * RES]


@pytest.fixture
def http(live_server):
    with httpx.Client(base_url=live_server.url, timeout=30) as client:
        yield client


def test_a_plan_in_metres_answers_cells_and_metres(http):
    free = np.ones((5, 6), dtype=bool)
    free[1:4, 3] = False
    rows = format_rows(free)
    frame = {"resolution": RES, "origin": [OX, OY, 0.0]}
    body = {"grid": {"rows": rows}, **frame, "start_xy": [11.2, -1.8], "goal_xy": [12.9, -2.9]}
    r = http.post("/api/plan", json=body)
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["path"][0] == [2, 2] and out["path"][-1] == [4, 5] and out["reached"]
    assert out["path_xy"] == [centre(c, 5) for c in out["path"]]
    assert out["path"] == core.plan(free, (2, 2), (4, 5)).path.tolist()
    cells = {"grid": {"rows": rows}, "start": [2, 2], "goal": [4, 5]}
    assert http.post("/api/plan", json={**cells, **frame}).json()["path_xy"] == out["path_xy"]
    assert "path_xy" not in http.post("/api/plan", json=cells).json()  # no frame, no metres


@pytest.mark.parametrize(
    ("change", "detail"),
    [
        (
            {"resolution": None, "origin": None},
            "start_xy: metres need the map's world frame: give resolution (and origin) with "
            "the grid, or a stored map imported from ROS (map)",
        ),
        (
            {"start_xy": [9.0, 0.0]},
            "start_xy: (9, 0) m is outside the map (x from 10 to 13, y from -3 to -0.5)",
        ),
        ({"start": [2, 2]}, "start: give start (cells) or start_xy (metres), not both"),
        ({"map": "paper-demo"}, "grid: give exactly one of `grid` and `map`"),
        ({"resolution": None}, "origin: give the resolution [m/cell] with it"),
        (
            {"grid": {"shape": [2, 2, 2], "packed": "/w=="}},
            "resolution: metres are for 2-D maps; this one has 3 axes",
        ),
    ],
)
def test_bad_metres_are_a_422_naming_the_field(http, change, detail):
    body = {
        "grid": {"rows": ["......"] * 5},
        "resolution": RES,
        "origin": [OX, OY],
        "start_xy": [11.2, -1.8],
        "goal_xy": [12.9, -2.9],
    }
    body.update(change)
    r = http.post("/api/plan", json={k: v for k, v in body.items() if v is not None})
    assert (r.status_code, r.json()) == (422, {"detail": detail})


def test_an_imported_ros_map_plans_by_name_in_metres_from_its_own_start(http, tmp_path):
    free = np.ones((6, 9), dtype=bool)
    free[0:4, 4] = False
    write_ros_map(tmp_path / "lab.yaml", free, resolution=RES, origin=(OX, OY, 0.0))
    files = [
        ("files", ("lab.yaml", (tmp_path / "lab.yaml").read_bytes(), "text/yaml")),
        ("files", ("lab.pgm", (tmp_path / "lab.pgm").read_bytes(), "image/x-portable-graymap")),
    ]
    r = http.post("/api/maps/metres-lab/import", files=files)
    assert r.status_code == 201, r.text
    stored = http.get("/api/maps/metres-lab").json()
    start, goal = core.far_apart_pair(free)
    assert stored["start"] == list(start) and stored["goal"] == list(goal)  # on free cells
    r = http.post("/api/plan", json={"map": "metres-lab"})  # its own start and goal
    assert r.status_code == 200, r.text
    out = r.json()
    assert out["reached"] and out["path"][0] == list(start) and out["path"][-1] == list(goal)
    assert out["path_xy"] == [centre(c, 6) for c in out["path"]]
    r = http.post("/api/plan", json={"map": "metres-lab", "start_xy": [10.3, -0.2], "goal": [0, 8]})
    out = r.json()
    assert r.status_code == 200 and out["path"][0] == [0, 0] and out["path"][-1] == [0, 8]
    assert [4, 4] in out["path"]  # round the wall's foot
    r = http.post("/api/plan", json={"map": "no-such-map"})
    assert (r.status_code, r.json()) == (404, {"detail": "map: no map named 'no-such-map'"})


def test_a_session_on_a_ros_map_speaks_metres_and_inflates_with_nav2_parameters(http, tmp_path):
    free = np.ones((12, 16), dtype=bool)
    free[:, 8] = False
    free[5:7, 8] = True  # a door
    write_ros_map(tmp_path / "door.yaml", free, resolution=0.05, origin=(1.0, 2.0, 0.0))
    files = [
        ("files", ("door.yaml", (tmp_path / "door.yaml").read_bytes(), "text/yaml")),
        ("files", ("door.pgm", (tmp_path / "door.pgm").read_bytes(), "image/x-portable-graymap")),
    ]
    assert http.post("/api/maps/door/import", files=files).status_code == 201
    # cell (6, 1) has its centre at x = 1 + 1.5 * 0.05, y = 2 + (12 - 6 - 0.5) * 0.05
    body = {"map": "door", "start_xy": [1.075, 2.275], "goal_xy": [1.725, 2.275]}
    r = http.post("/api/sessions", json=body)
    assert r.status_code == 201, r.text
    s = r.json()
    assert (s["resolution"], s["origin"]) == (0.05, [1.0, 2.0])
    assert s["start"] == [6, 1] and s["goal"] == [6, 14]
    url = f"/api/sessions/{s['id']}"
    out = http.post(f"{url}/path", json={}).json()
    assert out["engine"] == "field" and out["reached"]
    xy = [[1.0 + (c + 0.5) * 0.05, 2.0 + (12 - r - 0.5) * 0.05] for r, c in out["path"]]
    np.testing.assert_allclose(out["path_xy"], xy, rtol=0, atol=1e-12)
    r = http.patch(url, json={"goal_xy": [1.725, 2.525]})
    assert r.status_code == 200 and r.json()["goal"] == [1, 14]
    # the robot placed in metres: cell (2, 3)'s centre
    r = http.post(f"{url}/robot", json={"action": "place", "cell_xy": [1.175, 2.475]})
    assert r.status_code == 200, r.text
    assert r.json()["robot"]["cell"] == [2, 3]
    r = http.post(f"{url}/robot", json={"action": "place", "cell": [2, 3], "cell_xy": [1.2, 2.5]})
    assert (r.status_code, r.json()["detail"]) == (
        422,
        "cell: give cell (cells) or cell_xy (metres), not both",
    )
    # nav2's parameters in metres: 0.2 m is 4 cells of 0.05 m
    r = http.post(f"{url}/inflate", json={"inflation_radius": 0.2, "cost_scaling_factor": 10})
    assert r.status_code == 200, r.text
    cost = np.frombuffer(base64.b64decode(r.json()["cost"]["data"]), "<f4")
    cost = cost.reshape(free.shape)
    assert cost[0, 7] > 1 and cost[0, 4] > 1 and cost[0, 3] == 1  # 4 cells out, not 5
    for change, detail in (
        (
            {"inflation_radius": 0},
            "inflation_radius: 0 m inflates no cell; give how far the cost spreads, at least "
            "one cell (0.05 m)",
        ),
        (
            {"inflation_radius": 0.2, "factor": 0},
            "factor: 0 makes every inflated cell cost 1, as it is; give a factor above 0",
        ),
    ):
        http.patch(url, json={"cost": None})
        r = http.post(f"{url}/inflate", json=change)
        assert (r.status_code, r.json()) == (422, {"detail": detail})
    r = http.post(
        "/api/sessions", json={"grid": {"rows": ["...."]}, "start_xy": [0, 0], "goal": [0, 3]}
    )
    assert (r.status_code, r.json()["detail"]) == (
        422,
        "start_xy: metres need the map's world frame: give resolution (and origin), or open "
        "a stored map imported from ROS (map)",
    )
    r = http.post(
        "/api/sessions", json={"grid": {"rows": ["...."]}, "start": [0, 0], "goal": [0, 3]}
    )
    sid = r.json()["id"]
    r = http.post(f"/api/sessions/{sid}/inflate", json={"inflation_radius": 3})
    assert (r.status_code, r.json()["detail"]) == (
        422,
        "inflation_radius: the map has no obstacles to inflate; paint some first",
    )


def test_a_session_plan_gives_its_length_time_and_work_in_metres_where_the_map_has_them(
    http, tmp_path
):
    # The page's Stats show each plan's length (metres on a map with a resolution), how
    # long it took and the work done (the field's ticks, or the cells an exact engine
    # labelled); the path event the viewers get carries the same figures (issue 24).
    free = np.ones((6, 9), dtype=bool)
    free[0:4, 4] = False
    write_ros_map(tmp_path / "lab.yaml", free, resolution=RES, origin=(OX, OY, 0.0))
    files = [
        ("files", ("lab.yaml", (tmp_path / "lab.yaml").read_bytes(), "text/yaml")),
        ("files", ("lab.pgm", (tmp_path / "lab.pgm").read_bytes(), "image/x-portable-graymap")),
    ]
    assert http.post("/api/maps/figures-lab/import", files=files).status_code == 201
    rows = format_rows(free)
    ends = {"start": [0, 0], "goal": [0, 8]}
    plain = http.post("/api/sessions", json={"grid": {"rows": rows}, **ends})
    ros = http.post("/api/sessions", json={"map": "figures-lab", **ends})
    assert plain.status_code == ros.status_code == 201
    for session, metres in ((plain.json(), None), (ros.json(), RES)):
        url = f"/api/sessions/{session['id']}"
        out = http.post(f"{url}/path", json={}).json()
        steps = np.abs(np.diff(np.array(out["path"]), axis=0))
        length = float(np.sqrt((steps**2).sum(axis=1)).sum())
        assert out["reached"] and out["engine"] == "field"
        assert out["length"] == pytest.approx(length, abs=1e-12)
        assert length >= 2 * 4 + 2 * 2**0.5  # down the wall, round its foot, back up
        assert out["work"] == {"unit": "ticks", "count": out["ticks"]}
        assert isinstance(out["seconds"], float) and out["seconds"] >= 0
        if metres is None:
            assert "length_m" not in out and "path_xy" not in out
        else:
            assert out["length_m"] == pytest.approx(length * metres, abs=1e-12)
        r = http.patch(url, json={"params": {"engine": "exact"}})
        assert r.status_code == 200, r.text
        out = http.post(f"{url}/path", json={}).json()
        assert out["engine"] == "exact" and out["length"] == pytest.approx(length, abs=1e-12)
        assert out["work"] == {"unit": "cells", "count": int(free.sum())}  # every free cell


def test_plan_many_takes_metres_and_stored_maps_and_answers_metres(http):
    free = np.ones((5, 6), dtype=bool)
    free[1:4, 3] = False
    rows = format_rows(free)
    frame = {"resolution": RES, "origin": [OX, OY, 0.0]}
    starts = [(2, 2), (0, 0)]
    body = {
        "grid": {"rows": rows},
        **frame,
        "starts_xy": [centre(c, 5) for c in starts],
        "goal_xy": centre((4, 5), 5),
    }
    r = http.post("/api/plan/many", json=body)
    assert r.status_code == 200, r.text
    results = r.json()["results"]
    for s, out in zip(starts, results, strict=True):
        assert out["path"] == core.plan(free, s, (4, 5)).path.tolist()
        assert out["path_xy"] == [centre(c, 5) for c in out["path"]]
    cells = {"grid": {"rows": rows}, "starts": [list(s) for s in starts], "goal": [4, 5]}
    plain = http.post("/api/plan/many", json=cells).json()["results"]
    assert [p["path"] for p in plain] == [p["path"] for p in results]
    assert all("path_xy" not in p for p in plain)  # no frame, no metres
    # a stored map by name: its grid and goal (paper-demo's: no frame, cells)
    demo, _start, demo_goal = core.paper_setup()
    named = http.post("/api/plan/many", json={"map": "paper-demo", "starts": [[10, 90]]})
    assert named.status_code == 200, named.text
    want = core.plan(demo, (10, 90), demo_goal).path.tolist()
    assert named.json()["results"][0]["path"] == want


@pytest.mark.parametrize(
    ("change", "detail"),
    [
        (
            {"starts": [[0, 0]]},
            "starts: give exactly one of `starts` (cells) and `starts_xy` (metres)",
        ),
        (
            {"resolution": None, "origin": None},
            "starts_xy[0]: metres need the map's world frame: give resolution (and origin) with "
            "the grid, or a stored map imported from ROS (map)",
        ),
        (
            {"starts_xy": [[11.2, -1.8], [9.0, 0.0]]},
            "starts_xy[1]: (9, 0) m is outside the map (x from 10 to 13, y from -3 to -0.5)",
        ),
    ],
)
def test_bad_plan_many_metres_are_a_422_naming_the_field(http, change, detail):
    body = {
        "grid": {"rows": ["......"] * 5},
        "resolution": RES,
        "origin": [OX, OY],
        "starts_xy": [[11.2, -1.8]],
        "goal_xy": [12.9, -2.9],
    }
    r = http.post("/api/plan/many", json={**body, **change})
    assert (r.status_code, r.json()["detail"]) == (422, detail)
