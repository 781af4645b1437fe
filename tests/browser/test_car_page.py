"""The car page (/car) in a real Chromium: a wall painted by a drag, the start and goal poses
set by drags (the drag's direction is the heading), Plan draws what a direct POST
/api/car/plan answers for the same body (the path, its gears in their colours, the footprint
along it), the θ slider shows the answer's field for that heading, and refusals are shown
as messages."""

from __future__ import annotations

import base64
import math

import httpx
import numpy as np
import pytest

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

pytestmark = pytest.mark.browser
FORWARD = [94, 200, 229, 255]
REVERSE = [255, 138, 101, 255]
WALL = [120, 128, 146, 255]
FREE = [34, 41, 56, 255]


def post(server, body) -> dict:
    r = httpx.post(f"{server.url}/api/car/plan", json=body, timeout=PLAN_MS / 1000)
    assert r.status_code == 200, r.text
    return r.json()


def field_of(out) -> np.ndarray:
    raw = np.frombuffer(base64.b64decode(out["field"]), dtype="<f4")
    return raw.reshape(out["field_shape"])


def pixel(page, x, y):
    return page.evaluate("([x, y]) => window.neurofieldCar.pixel(x, y)", [x, y])


def figures(page) -> dict:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('#figures dd')]
             .map((d) => [d.id, d.textContent]))"""
    )


def test_dragged_poses_plan_as_the_api_does_and_the_page_draws_the_answer(
    browser, live_server, artifacts_dir
):
    page = open_car_page(browser, live_server)
    assert state(page)["height"] == H and state(page)["width"] == W
    # a wall up column 29 from the bottom to row 14, painted by one drag
    page.click("#tool-walls")
    page.mouse.move(*xy(page, *centre(39, 29)))
    page.mouse.down()
    page.mouse.move(*xy(page, *centre(14, 29)), steps=40)
    page.mouse.up()
    free = np.ones((H, W), bool)
    free[14:, 29] = False
    rows = ["".join("." if v else "#" for v in row) for row in free]
    assert state(page)["rows"] == rows

    page.fill("#car-radius", "0.5")
    page.dispatch_event("#car-radius", "change")
    start = drag_pose(page, "start", (0.5, 0.5), (0.9, 0.5))  # heading east
    goal = drag_pose(page, "goal", (2.5, 1.0), (2.5, 0.6))  # heading south
    px = RES / 12  # one canvas pixel (12 px a cell)
    assert start["x"] == pytest.approx(0.5, abs=px) and start["y"] == pytest.approx(0.5, abs=px)
    assert start["theta"] == 0.0
    assert goal["x"] == pytest.approx(2.5, abs=px) and goal["y"] == pytest.approx(1.0, abs=px)
    assert goal["theta"] == pytest.approx(-math.pi / 2)

    s = plan(page)
    assert page.errors == []
    body = s["body"]
    assert body == {
        "grid": {"rows": rows},
        "resolution": RES,
        "vehicle": {
            "length": 0.5,
            "width": 0.3,
            "turning_radius": 0.5,
            "reverse": False,
            "headings": 72,
        },
        "start": start,
        "goal": goal,
        "include_field": True,
    }
    direct = post(live_server, body)
    shown = s["plan"]
    assert direct["reached"] and shown["reached"]
    for key in ("poses", "reverse", "states", "cost", "length", "cusps", "start", "goal"):
        assert shown[key] == direct[key], key
    assert s["fieldShape"] == [H, W, 72]

    # what was drawn: the whole path with its gears, the footprint at its ends and every
    # car length between
    drawn = s["drawn"]
    assert drawn["path"] == [p[:2] for p in direct["poses"]]
    assert drawn["gears"] == direct["reverse"] and not any(drawn["gears"])
    stops = drawn["footprints"]
    assert stops[0] == direct["poses"][0] and stops[-1] == direct["poses"][-1]
    poses = np.array(direct["poses"])
    at = [direct["poses"].index(p) for p in stops]
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))])
    gaps = np.diff(arc[at])  # along the path: one car length (0.5 m) to the next pose past it
    assert np.all(gaps[:-1] >= 0.5 - 1e-9) and np.all(gaps < 0.5 + RES / 2)
    mid = direct["poses"][len(direct["poses"]) // 2]
    assert pixel(page, mid[0], mid[1]) == FORWARD

    f = figures(page)
    assert f["fig-reached"] == "yes"
    assert f["fig-length"] == f"{direct['length']:.3f} m"
    assert f["fig-cost"] == f"{direct['cost']:.3f}"
    assert f["fig-time"].endswith(" ms") and f["fig-engine"] == "astar"
    page.screenshot(path=str(artifacts_dir / "car-forward.png"))

    # the θ slider: starts at the start's heading bin; keys walk it; the heat map shows the
    # answer's own field for that bin
    field = field_of(direct)
    assert page.input_value("#theta") == str(direct["start"]["state"][2])
    page.focus("#theta")
    page.keyboard.press("Home")
    for _ in range(18):
        page.keyboard.press("ArrowRight")
    page.wait_for_function("window.neurofieldCar.state().drawn.bin === 18")
    assert page.text_content("#theta-readout") == "bin 18: 90.0°"
    for r, c in [(20, 29), (5, 5), (30, 50), (0, 0), (20, 28), (12, 40), (25, 45)]:
        got = page.evaluate("([r, c]) => window.neurofieldCar.shownField(r, c)", [r, c])
        want = field[r, c, 18]
        assert got == ("inf" if np.isinf(want) else float(want)), (r, c)

    def heat(r, c):
        return page.evaluate("([r, c]) => window.neurofieldCar.heatPixel(r, c)", [int(r), int(c)])

    assert heat(20, 29) == WALL  # blocked: no heat drawn over the wall
    layer = np.where(np.isfinite(field[:, :, 18]), field[:, :, 18], np.nan)
    near = np.unravel_index(np.nanargmin(layer), layer.shape)
    far = np.unravel_index(np.nanargmax(layer), layer.shape)
    assert heat(*near) not in (FREE, WALL) and heat(*far) not in (FREE, WALL)
    assert heat(*near) != heat(*far)
    unreachable = np.argwhere(np.isinf(field[:, :, 18]) & free)
    if len(unreachable):  # a free cell from which the goal cannot be reached facing north
        assert heat(*unreachable[0]) == FREE
    page.screenshot(path=str(artifacts_dir / "car-field.png"))
    assert page.errors == []


def test_a_reversing_car_draws_its_reverse_run_in_the_reverse_colour(browser, live_server):
    page = open_car_page(browser, live_server)
    page.check("#car-reverse")
    page.select_option("#car-headings", "16")
    drag_pose(page, "start", (1.5, 1.0), (1.9, 1.0))
    drag_pose(page, "goal", (1.0, 1.0), (1.4, 1.0))  # half a metre behind, same heading
    s = plan(page)
    assert s["body"]["vehicle"]["reverse"] is True and s["body"]["vehicle"]["headings"] == 16
    direct = post(live_server, s["body"])
    assert direct["reached"] and s["plan"]["poses"] == direct["poses"]
    assert any(direct["reverse"]) and s["drawn"]["gears"] == direct["reverse"]
    k = max(i for i, rev in enumerate(direct["reverse"]) if rev)
    back = [i for i, rev in enumerate(direct["reverse"]) if rev and 0 < i < k]
    mid = direct["poses"][back[len(back) // 2]]
    assert pixel(page, mid[0], mid[1]) == REVERSE
    assert s["fieldShape"] == [H, W, 16]
    assert page.errors == []


def test_refusals_are_shown_as_messages(browser, live_server):
    page = open_car_page(browser, live_server)
    page.click("#btn-plan")
    page.wait_for_function("document.getElementById('message').dataset.kind === 'error'")
    assert "drag a start pose and a goal pose first" in page.text_content("#message")
    # a start on a wall: the server's 422, in its own words
    page.click("#tool-walls")
    page.mouse.click(*xy(page, *centre(20, 10)))
    drag_pose(page, "start", centre(20, 10), (centre(20, 10)[0] + 0.4, centre(20, 10)[1]))
    drag_pose(page, "goal", (2.5, 1.0), (2.9, 1.0))
    s = plan(page)
    assert s["plan"] is None
    message = page.text_content("#message")
    assert message.startswith("start: the footprint at") and "is on an obstacle" in message
    assert page.get_attribute("#message", "data-kind") == "error"
    # a footprint bigger than the map fits nowhere
    page.fill("#car-length", "5")
    page.fill("#car-width", "5")
    page.dispatch_event("#car-width", "change")
    s = plan(page)
    assert s["plan"] is None
    assert page.text_content("#message").startswith("vehicle: a 5 x 5 m footprint fits nowhere")
    assert figures(page)["fig-reached"] == "–"
    assert page.errors == []
