"""The car driving live, in a real Chromium against a real server: the car page's polygon
footprint and goal tolerances reach the API (and its refusals are shown in its words), Run
live puts the car on a session of its own (PUT /api/sessions/{id}/car) and draws it driving
from the websocket, a painted wall replans it, a wall under it is refused; the main page on
that session draws the same car at the same pose with its path; and the C-space button
opens a 3-D scene of the plan on 127.0.0.1 that a browser can load."""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest
from vehiclesupport import footprint_hits

from tests.carpagesupport import (
    PLAN_MS,
    RES,
    H,
    W,
    centre,
    drag_pose,
    open_car_page,
    plan,
    state,
    xy,
)
from tests.pagesupport import open_page

pytestmark = pytest.mark.browser
FORKLIFT = [[-0.12, -0.07], [0.12, -0.07], [0.12, 0.07], [-0.12, 0.07], [-0.14, 0.0]]


def set_input(page, selector, value):
    page.fill(selector, value)
    page.dispatch_event(selector, "change")


def post(server, body) -> httpx.Response:
    return httpx.post(f"{server.url}/api/car/plan", json=body, timeout=PLAN_MS / 1000)


def words(detail) -> str:
    """The page's sentence of a 422's detail (static/js/api.js describeDetail)."""
    if isinstance(detail, str):
        return detail
    return "; ".join(
        ".".join(str(p) for p in d["loc"] if p != "body") + ": " + d["msg"] for d in detail
    )


def outline(vehicle, pose):
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    if vehicle.get("footprint"):
        local = vehicle["footprint"]
    else:
        hl, hw = vehicle["length"] / 2, vehicle["width"] / 2
        local = [[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]]
    return [[x + c * u - s * v, y + s * u + c * v] for u, v in local]


def test_a_polygon_footprint_and_goal_tolerances_plan_as_the_api_does_and_refusals_are_its_words(
    browser, live_server
):
    page = open_car_page(browser, live_server)
    set_input(page, "#car-radius", "0.3")
    page.check("#car-reverse")
    page.select_option("#car-headings", "16")
    set_input(page, "#car-footprint", " ".join(f"{x},{y}" for x, y in FORKLIFT))
    set_input(page, "#goal-position-tol", "0.1")
    set_input(page, "#goal-heading-tol", "0.4")
    assert page.text_content("#goal-heading-deg") == "22.9°"
    drag_pose(page, "start", (0.5, 0.5), (0.9, 0.5))
    drag_pose(page, "goal", (2.2, 1.4), (2.2, 1.8))
    s = plan(page)
    body = s["body"]
    assert body["vehicle"] == {
        "footprint": FORKLIFT,
        "turning_radius": 0.3,
        "reverse": True,
        "headings": 16,
    }
    assert body["position_tolerance"] == 0.1 and body["heading_tolerance"] == 0.4
    direct = post(live_server, body)
    assert direct.status_code == 200, direct.text
    direct = direct.json()
    assert direct["reached"] and s["plan"]["reached"]
    for key in ("poses", "reverse", "states", "cost", "goal"):
        assert s["plan"][key] == direct[key], key
    # the goal's tolerance let the plan end off the goal's exact state, within them
    g = direct["goal"]
    assert g["offset"] <= 0.1 + RES and g["heading_offset"] <= 0.4 + 1e-9
    # the footprint drawn is the polygon at each stop
    assert s["drawn"]["footprints"][0] == direct["poses"][0]
    # a crossing polygon: the server's 422 in its words
    set_input(page, "#car-footprint", "0,0 0.2,0 0,0.2 0.2,0.2")
    s = plan(page)
    bad = post(live_server, s["body"])
    assert bad.status_code == 422
    assert page.text_content("#message") == words(bad.json()["detail"])
    assert page.text_content("#message").startswith("vehicle.footprint: ")
    # a negative tolerance: the server's words too
    set_input(page, "#car-footprint", " ".join(f"{x},{y}" for x, y in FORKLIFT))
    set_input(page, "#goal-position-tol", "-1")
    s = plan(page)
    bad = post(live_server, {**s["body"]})
    assert bad.status_code == 422
    assert page.text_content("#message") == words(bad.json()["detail"])
    assert page.text_content("#message").startswith("position_tolerance: ")
    # what is no polygon at all is the page's own sentence, and nothing is sent
    set_input(page, "#goal-position-tol", "0")
    set_input(page, "#car-footprint", "0,0 0.2,zero 0,0.2")
    before = state(page)["plans"]
    page.click("#btn-plan")
    page.wait_for_function(
        "document.getElementById('message').textContent.startsWith('vehicle.footprint: ')"
    )
    assert page.text_content("#message") == 'vehicle.footprint: "zero" is not a number of metres'
    assert state(page)["plans"] == before
    assert page.errors == []


def test_run_live_drives_the_car_on_a_session_the_main_page_draws_it_and_walls_replan_it(
    browser, live_server
):
    page = open_car_page(browser, live_server)
    set_input(page, "#car-radius", "0.5")
    page.select_option("#car-headings", "16")
    start = drag_pose(page, "start", (0.4, 1.0), (0.8, 1.0))
    goal = drag_pose(page, "goal", (2.6, 1.0), (3.0, 1.0))
    set_input(page, "#live-fps", "20")
    page.click("#btn-live")
    page.wait_for_function(
        "['driving', 'reached'].includes(document.body.dataset.live)", timeout=PLAN_MS
    )
    live = state(page)["live"]
    sid = live["id"]
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    assert session["resolution"] == RES and session["grid"]["rows"] == ["." * W] * H
    car = session["car"]
    assert car["vehicle"]["length"] == 0.5 and car["vehicle"]["width"] == 0.3
    assert car["start"] == start and car["goal"] == goal
    assert live["path"]["poses"] == car["path"]["poses"]
    href = page.get_attribute("#live-link", "href")
    assert href == f"/?session={sid}"
    # the main page on that session draws the same car
    main = open_page(browser, live_server, session_id=sid)
    main.wait_for_function(
        f"document.body.dataset.car === 'reached:' + {len(car['path']['poses']) - 1}",
        timeout=120_000,
    )
    page.wait_for_function("document.body.dataset.live === 'reached'", timeout=120_000)
    final = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()["car"]
    assert final["pose"] == final["path"]["poses"][-1]
    s = state(page)
    assert s["live"]["pose"] == final["pose"] and s["drawn"]["car"]["state"] == "reached"
    m = main.evaluate("window.neurofield.state()")
    assert m["car"]["pose"] == final["pose"] and m["car"]["state"] == "reached"
    view = m["view"]
    expected = [
        [view["ox"] + x / RES * view["scale"], view["oy"] + (H - y / RES) * view["scale"]]
        for x, y in outline(final["vehicle"], final["pose"])
    ]
    assert np.allclose(m["carDrawn"]["outline"], expected, atol=1e-6)
    assert m["carDrawn"]["path"] == len(final["path"]["poses"])
    assert main.text_content("#car-status").startswith("car reached at (")
    # a wall under the car: the server's 422 in words, the cell stays free on the page
    page.click("#tool-walls")
    x, y, _ = final["pose"]
    under = (H - 1 - math.floor(y / RES), math.floor(x / RES))
    page.mouse.click(*xy(page, *centre(*under)))
    page.wait_for_function(
        "document.getElementById('message').textContent.includes(\"under the car's footprint\")"
    )
    assert page.text_content("#message").startswith(
        f"cells: [{under[0]}, {under[1]}] is under the car's footprint at its pose"
    )
    page.wait_for_function(f"window.neurofieldCar.state().rows[{under[0]}][{under[1]}] === '.'")
    # a wall elsewhere: the session replans the car from where it stands; both pages see it
    wall = (5, 5)
    page.mouse.click(*xy(page, *centre(*wall)))
    page.wait_for_function("document.body.dataset.liveReplans === '1'", timeout=120_000)
    main.wait_for_function(
        "window.neurofield.state().car && window.neurofield.state().car.replans === 1",
        timeout=120_000,
    )
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    assert session["grid"]["rows"][wall[0]][wall[1]] == "#"
    assert main.evaluate("window.neurofield.state().rows")[wall[0]][wall[1]] == "#"
    free = np.ones((H, W), bool)
    free[wall] = False
    for p in session["car"]["path"]["poses"]:
        assert footprint_hits(free, p, 0.5, 0.3, RES) == []
    assert main.text_content("#car-status").endswith("1 replan")
    # Stop live deletes the session; the main page goes on with a new one, carless
    page.click("#btn-live")
    page.wait_for_function("document.body.dataset.live === 'off'")
    main.wait_for_function(
        f"window.neurofield.state().id && window.neurofield.state().id !== '{sid}'",
        timeout=60_000,
    )
    main.wait_for_function("document.body.dataset.car === ''")
    assert main.evaluate("window.neurofield.state().carDrawn") is None
    assert page.errors == [] and main.errors == []


def test_the_cspace_button_opens_a_3d_scene_of_the_plan_on_localhost(browser, live_server):
    page = open_car_page(browser, live_server)
    assert page.is_disabled("#btn-cspace")
    set_input(page, "#car-radius", "0.5")
    page.select_option("#car-headings", "16")
    drag_pose(page, "start", (0.4, 1.0), (0.8, 1.0))
    drag_pose(page, "goal", (2.6, 1.0), (3.0, 1.0))
    s = plan(page)
    assert s["plan"]["reached"] and not page.is_disabled("#btn-cspace")
    page.click("#btn-cspace")
    page.wait_for_function(
        "(document.body.dataset.cspace || '').startsWith('http://127.0.0.1:')", timeout=PLAN_MS
    )
    scene = state(page)["scene"]
    assert scene["url"] == f"http://127.0.0.1:{scene['port']}/"
    assert page.get_attribute("#cspace-link", "href") == scene["url"]
    assert scene["reached"] and scene["poses"] == len(s["plan"]["poses"]) and scene["voxels"] > 0
    viewer = page.context.new_page()
    viewer.goto(scene["url"])
    assert "viser" in viewer.title().lower() or viewer.locator("body").count() == 1
    viewer.close()
    r = httpx.delete(f"{live_server.url}/api/car/scene/{scene['id']}", timeout=30)
    assert r.status_code == 204
    assert page.errors == []


def test_the_main_pages_car_link_drives_a_car_on_its_own_session_in_its_frame(browser, live_server):
    rows = ["." * 40] * 20  # 4 x 2 m at 0.1 m, its lower-left corner at (1, 2) m
    body = {"grid": {"rows": rows}, "resolution": 0.1, "origin": [1.0, 2.0]}
    r = httpx.post(f"{live_server.url}/api/sessions", json=body, timeout=30)
    assert r.status_code == 201, r.text
    sid = r.json()["id"]
    main = open_page(browser, live_server, session_id=sid)
    assert main.get_attribute("#link-car", "href") == f"/car?session={sid}"
    main.click("#link-car")
    main.wait_for_url(f"**/car?session={sid}")
    main.wait_for_function("document.body.dataset.ready === 'true'", timeout=60_000)
    page = main
    s = state(page)
    assert (s["height"], s["width"], s["resolution"]) == (20, 40, 0.1)
    assert s["rows"] == rows and page.is_disabled("#resolution")
    assert page.evaluate("window.neurofieldCar.state().attached") == sid
    set_input(page, "#car-length", "0.4")
    set_input(page, "#car-width", "0.2")
    set_input(page, "#car-radius", "0.5")
    page.select_option("#car-headings", "16")
    start = drag_pose(page, "start", (1.5, 3.0), (1.9, 3.0))
    drag_pose(page, "goal", (4.5, 3.0), (4.9, 3.0))
    assert start["x"] == pytest.approx(1.5, abs=0.01) and start["y"] == pytest.approx(3.0, abs=0.01)
    # a wall painted before the run: Run live makes the page's map the session's
    page.click("#tool-walls")
    wall = (2, 20)  # row 2 (y = 3.75 m), far from the way
    page.mouse.click(*xy(page, 1.0 + 20.5 * 0.1, 2.0 + (20 - 2 - 0.5) * 0.1))
    page.wait_for_function(f"window.neurofieldCar.state().rows[{wall[0]}][{wall[1]}] === '#'")
    page.click("#btn-live")
    page.wait_for_function("document.body.dataset.live === 'reached'", timeout=PLAN_MS)
    live = state(page)["live"]
    assert live["id"] == sid and live["owned"] is False
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    assert session["grid"]["rows"][wall[0]][wall[1]] == "#"
    car = session["car"]
    assert car["resolution"] == 0.1 and car["origin"] == [1.0, 2.0] and car["state"] == "reached"
    assert car["start"] == start
    # the poses are in the session's frame: the car ends near the goal dragged, in metres
    assert car["pose"][0] == pytest.approx(4.5, abs=0.1) and car["pose"][1] == pytest.approx(
        3.0, abs=0.1
    )
    # the main page on the session draws it where it stands
    other = open_page(browser, live_server, session_id=sid)
    other.wait_for_function("(document.body.dataset.car || '').startsWith('reached:')")
    m = other.evaluate("window.neurofield.state()")
    view = m["view"]
    x, y = car["pose"][0], car["pose"][1]
    expected = [
        view["ox"] + (x - 1.0) / 0.1 * view["scale"],
        view["oy"] + (20 - (y - 2.0) / 0.1) * view["scale"],
    ]
    drawn = np.mean(m["carDrawn"]["outline"], axis=0)  # the rectangle's centre is its pose
    assert np.allclose(drawn, expected, atol=1e-6)
    # Stop live takes the car off; the session stays
    page.click("#btn-live")
    page.wait_for_function("document.body.dataset.live === 'off'")
    other.wait_for_function("document.body.dataset.car === ''", timeout=60_000)
    r = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30)
    assert r.status_code == 200 and r.json()["car"] is None
    assert page.errors == [] and other.errors == []
