"""The arm page (/arm) in a real Chromium: the workspace beside the C-space torus; drag an
obstacle and the C-space changes, plan and the arm walks the short way through the seam,
never overlapping an obstacle in any frame it drew."""

from __future__ import annotations

import itertools
import math

import httpx
import numpy as np
import pytest
from neurofield.core import maps as core_maps
from neurofield.core.cspace import PlanarArm

pytestmark = pytest.mark.browser
VIEW = {"width": 1400, "height": 900}


def open_arm_page(browser, server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(server.url + "/arm")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    page.wait_for_function("window.neurofieldArm.state().rows !== undefined")
    return page


def state(page) -> dict:
    return page.evaluate("window.neurofieldArm.state()")


def settle(page, patches_before: int) -> None:
    page.wait_for_function(
        f"(() => {{ const s = window.neurofieldArm.state(); "
        f"return s.patches > {patches_before} && !s.pending; }})()"
    )


def session(server, session_id) -> dict:
    r = httpx.get(f"{server.url}/api/sessions/{session_id}", timeout=30)
    assert r.status_code == 200
    return r.json()


def pose_hits_a_circle(links, q, circles) -> bool:
    """Independent check: sample each link densely against every circle."""
    x = y = theta = 0.0
    pts = [(0.0, 0.0)]
    for length, angle in zip(links, q, strict=True):
        theta += angle
        x, y = x + length * math.cos(theta), y + length * math.sin(theta)
        pts.append((x, y))
    t = np.linspace(0, 1, 400)[:, None]
    for a, b in itertools.pairwise(pts):
        along = np.asarray(a) + t * (np.asarray(b) - np.asarray(a))
        for cx, cy, r in circles:
            if np.hypot(along[:, 0] - cx, along[:, 1] - cy).min() < r:
                return True
    return False


def test_dragging_an_obstacle_updates_the_c_space(browser, live_server, artifacts_dir):
    page = open_arm_page(browser, live_server)
    before = state(page)
    circle = before["circles"][0]
    page.mouse.move(
        *page.evaluate("([x, y]) => window.neurofieldArm.workspaceXY(x, y)", circle[:2])
    )
    page.mouse.down()
    target = [circle[0] + 0.6, circle[1] - 0.3]
    page.mouse.move(
        *page.evaluate("([x, y]) => window.neurofieldArm.workspaceXY(x, y)", target), steps=10
    )
    page.mouse.up()
    settle(page, before["patches"])
    page.wait_for_function("window.neurofieldArm.state().circles[0][0] !== null")
    after = state(page)
    moved = after["circles"][0]
    assert math.hypot(moved[0] - target[0], moved[1] - target[1]) < 0.02
    served = session(live_server, after["sessionId"])
    assert served["arm"]["circles"] == after["circles"]
    cs = PlanarArm(served["arm"]["links"]).cspace(
        circles=served["arm"]["circles"], resolution=served["arm"]["resolution"]
    )
    assert after["rows"] == core_maps.format_rows(cs.free) == served["grid"]["rows"]
    assert after["rows"] != before["rows"]
    page.screenshot(path=str(artifacts_dir / "arm-obstacle-dragged.png"))
    assert page.errors == []
    page.context.close()


def test_plan_and_walk_goes_through_the_seam_without_touching_an_obstacle(
    browser, live_server, artifacts_dir
):
    page = open_arm_page(browser, live_server)
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofieldArm.state().path !== null", timeout=20_000)
    page.wait_for_timeout(300)
    page.screenshot(path=str(artifacts_dir / "arm-walking.png"))
    page.wait_for_function("!window.neurofieldArm.state().walking", timeout=30_000)
    s = state(page)
    path, arm = s["path"], s["arm"]
    assert path["reached"] is True
    cells = np.array(path["cells"])
    assert (np.abs(np.diff(cells[:, 0])) == arm["resolution"] - 1).any()  # across the seam
    drawn = np.array(s["drawn"])
    assert len(drawn) >= 2
    for q in drawn:
        assert not pose_hits_a_circle(arm["links"], q, arm["circles"]), q
    # the walk ends at the goal (a whole turn away: the short way round)
    np.testing.assert_allclose(drawn[-1], path["path"][-1])
    np.testing.assert_allclose(np.mod(drawn[-1], 2 * math.pi), np.mod(arm["goal"], 2 * math.pi))
    assert abs(drawn[-1][0] - arm["goal"][0]) == pytest.approx(2 * math.pi)
    assert session(live_server, s["sessionId"])["reached_tick"] is not None  # the wave ran
    page.screenshot(path=str(artifacts_dir / "arm-walked.png"))
    assert page.errors == []
    page.context.close()


def test_hovering_a_c_space_cell_shows_that_pose_as_a_ghost(browser, live_server):
    page = open_arm_page(browser, live_server)
    page.mouse.move(*page.evaluate("window.neurofieldArm.cspaceXY(20, 70)"))
    page.wait_for_function("window.neurofieldArm.state().ghost !== null")
    n = state(page)["arm"]["resolution"]
    np.testing.assert_allclose(
        state(page)["ghost"], [2 * math.pi * 20.5 / n, 2 * math.pi * 70.5 / n]
    )
    assert "cell [20, 70]" in page.locator("#readout").inner_text()
    page.mouse.move(5, 5)
    page.wait_for_function("window.neurofieldArm.state().ghost === null")
    page.context.close()


def test_dragging_the_tip_sets_the_start_pose_by_inverse_kinematics(browser, live_server):
    page = open_arm_page(browser, live_server)
    s = state(page)
    arm = PlanarArm(s["arm"]["links"])
    tip = arm.tip(s["arm"]["start"])
    target = [0.3, -1.2]
    page.mouse.move(*page.evaluate("([x, y]) => window.neurofieldArm.workspaceXY(x, y)", list(tip)))
    page.mouse.down()
    page.mouse.move(
        *page.evaluate("([x, y]) => window.neurofieldArm.workspaceXY(x, y)", target), steps=8
    )
    page.mouse.up()
    settle(page, s["patches"])
    served = session(live_server, s["sessionId"])["arm"]["start"]
    assert np.hypot(*(arm.tip(served) - target)) < 0.02  # a pixel is ~0.008 m
    # of the two elbow solutions, the one nearer the old pose (summed wrapped distance)
    old = np.array(s["arm"]["start"])
    d = lambda q: np.abs((np.asarray(q) - old + np.pi) % (2 * np.pi) - np.pi).sum()  # noqa: E731
    # the mirror elbow: reflected about the line from the base to the tip
    bearing = math.atan2(*arm.tip(served)[::-1])
    other = [2 * bearing - served[0], -served[1]]
    np.testing.assert_allclose(arm.tip(other), target, atol=0.02)
    assert d(served) <= d(other)
    page.context.close()


def test_add_an_obstacle_enter_angles_and_play_the_wave(browser, live_server):
    page = open_arm_page(browser, live_server)
    s = state(page)
    page.get_by_role("button", name="Add obstacle").click()
    page.mouse.click(*page.evaluate("window.neurofieldArm.workspaceXY(-1.0, -1.2)"))
    settle(page, s["patches"])
    served = session(live_server, s["sessionId"])
    assert len(served["arm"]["circles"]) == len(s["circles"]) + 1
    assert served["arm"]["circles"][-1] == [-1.0, -1.2, 0.2]
    s = state(page)
    page.get_by_label("goal joint 1 angle").fill("0.9")
    page.get_by_label("goal joint 1 angle").press("Enter")
    settle(page, s["patches"])
    assert session(live_server, s["sessionId"])["arm"]["goal"][1] == 0.9
    page.get_by_role("button", name="Play").click()
    page.wait_for_function(
        "window.neurofieldArm.state().tick > 3 && window.neurofieldArm.state().activeCount > 0"
    )
    page.get_by_role("button", name="Pause").click()
    assert page.errors == []
    page.context.close()


def test_the_main_page_links_to_the_arm_page(browser, live_server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.goto(live_server.url + "/")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    page.get_by_role("link", name="Arm").click()
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    assert page.url.startswith(live_server.url + "/arm?session=")
    assert state(page)["arm"]["links"] == [1.0, 0.8]
    context.close()


def test_dragging_an_obstacle_rim_resizes_it_and_remove_drops_it(browser, live_server):
    page = open_arm_page(browser, live_server)
    s = state(page)
    x, y, r = s["circles"][1]
    xy = "([x, y]) => window.neurofieldArm.workspaceXY(x, y)"
    page.mouse.move(*page.evaluate(xy, [x + r, y]))  # on the rim
    page.mouse.down()
    page.mouse.move(*page.evaluate(xy, [x + r + 0.15, y]), steps=6)
    page.mouse.up()
    settle(page, s["patches"])
    served = session(live_server, s["sessionId"])["arm"]["circles"]
    assert served[1][:2] == [x, y]  # resized in place, not moved
    assert abs(served[1][2] - (r + 0.15)) < 0.02
    s = state(page)
    page.get_by_role("button", name="Remove").click()  # the resized one is selected
    settle(page, s["patches"])
    served = session(live_server, s["sessionId"])["arm"]["circles"]
    assert len(served) == len(s["circles"]) - 1 and [x, y] not in [c[:2] for c in served]
    assert page.errors == []
    page.context.close()


def test_an_api_arm_session_opens_with_its_polygons_and_a_3d_link(browser, live_server):
    body = {
        "links": [1.0, 0.8],
        "polygons": [[[0.9, 0.9], [1.4, 0.9], [1.4, 1.4], [0.9, 1.4]]],
        "resolution": 60,
        "start": [-1.0, 0.3],
        "goal": [3.0, 0.3],
    }
    r = httpx.post(f"{live_server.url}/api/arm/sessions", json=body, timeout=30)
    assert r.status_code == 201, r.text
    session_id = r.json()["id"]
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.goto(f"{live_server.url}/arm?session={session_id}")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    s = state(page)
    assert s["sessionId"] == session_id and s["polygons"] == body["polygons"]
    assert s["rows"] == r.json()["grid"]["rows"]
    link = page.get_by_role("link", name="3-D view")
    link.wait_for()
    href = link.get_attribute("href")
    assert href == f"http://127.0.0.1:{live_server.viser_port}/?session={session_id}"
    context.close()
