"""The 3-D scene in Chromium (software WebGL): opening a session by URL, walking, painting.

The first test drives a real ``neurofield serve`` (``live_server``); the second runs the
scene in this process so it can read the browser's camera and click exactly on a cell.
"""

from __future__ import annotations

import time

import httpx
import numpy as np
import pytest
from neurofield.server.scene import start_scene
from neurofield.server.scene._field_nodes import camera_pose
from neurofield.server.sessions import SessionManager
from viser import transforms as vtf

from tests.scenesupport import wait_until

pytestmark = pytest.mark.browser

VIEWPORT = {"width": 960, "height": 600}  # software WebGL: every pixel costs CPU


def _wait(predicate, *, timeout: float = 20.0, what: str = "condition"):
    return wait_until(predicate, timeout=timeout, what=what, poll=0.1)


def _open(browser, url: str):
    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(url)
    page.get_by_text("Connected", exact=True).wait_for(timeout=30_000)
    return page


def test_the_page_3d_button_opens_the_scene_on_its_session_and_the_robot_walks(
    browser, live_server, artifacts_dir
):
    sessions = httpx.get(f"{live_server.url}/api/sessions", timeout=10).json()
    demo = next(s for s in sessions if s["height"] == 100 and s["start"] and s["goal"])
    config = httpx.get(f"{live_server.url}/api/config", timeout=10).json()
    assert config["viser_port"] == live_server.viser_port

    context = browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    page.goto(f"{live_server.url}/?session={demo['id']}")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    # A newer session: the scene must open the page's session, not the newest.
    other = httpx.post(
        f"{live_server.url}/api/sessions",
        timeout=10,
        json={"grid": {"rows": ["." * 12] * 8}, "start": [0, 0], "goal": [7, 11]},
    ).json()
    with context.expect_page(timeout=20_000) as opened:
        page.locator("#btn-3d").click()
    scene = opened.value
    scene.errors = []
    scene.on("pageerror", lambda exc: scene.errors.append(str(exc)))
    expected_url = f"http://127.0.0.1:{live_server.viser_port}/?session={demo['id']}"
    assert scene.url == expected_url
    scene.get_by_text("Connected", exact=True).wait_for(timeout=30_000)
    scene.get_by_text("100x100").first.wait_for(timeout=20_000)
    assert scene.locator("canvas").count() >= 1

    def viewers(session_id: str) -> int:
        return httpx.get(f"{live_server.url}/api/sessions/{session_id}", timeout=10).json()[
            "viewers"
        ]

    _wait(lambda: viewers(demo["id"]) == 2, what="the page and the scene on the demo session")
    assert viewers(other["id"]) == 0

    scene.get_by_role("button", name="plan & walk").click()
    scene.get_by_text("reached the goal in").wait_for(timeout=40_000)
    # The same plan through the stateless API (the session's own /path would broadcast a
    # new walk): the robot took exactly its steps.
    grid = httpx.get(f"{live_server.url}/api/sessions/{demo['id']}", timeout=10).json()
    path = httpx.post(
        f"{live_server.url}/api/plan",
        timeout=30,
        json={"grid": grid["grid"], "start": grid["start"], "goal": grid["goal"]},
    ).json()
    assert path["reached"]
    scene.get_by_text(f"reached the goal in {len(path['path']) - 1} steps").wait_for(timeout=5_000)
    time.sleep(1.0)  # let software WebGL draw the last robot position
    shot = artifacts_dir / "scene-after-walk.png"
    scene.screenshot(path=str(shot), timeout=120_000)  # software WebGL on a busy box
    assert shot.stat().st_size > 20_000
    assert scene.errors == []
    context.close()


def _project(camera, point) -> tuple[float, float]:
    """Canvas pixel of world ``point`` for viser's camera (T_world_camera, OpenCV axes)."""
    rotation = vtf.SO3(np.asarray(camera.wxyz)).as_matrix()
    p = rotation.T @ (np.asarray(point, dtype=float) - np.asarray(camera.position))
    focal = 0.5 * camera.image_height / np.tan(0.5 * camera.fov)
    return (
        0.5 * camera.image_width + focal * p[0] / p[2],
        0.5 * camera.image_height + focal * p[1] / p[2],
    )


def test_clicks_and_drags_on_the_ground_paint_the_session(browser, artifacts_dir):
    manager = SessionManager()
    handle = start_scene(manager, port=0)
    try:
        session = manager.create(np.ones((30, 40), dtype=bool), start=(2, 2), goal=(27, 37))
        page = _open(browser, f"http://127.0.0.1:{handle.port}/?session={session.id}")
        view = _wait(lambda: next(iter(handle.views.values()), None), what="the view")
        _wait(lambda: view.session is session and view.layout is not None, what="attach")
        page.get_by_text("30x40").first.wait_for(timeout=20_000)

        # The mode dropdown itself is covered over the protocol (tests/server/test_scene_live.py);
        # under load its open animation made clicking its option here flaky.
        view.controls.mode.value = "paint"
        page.get_by_role("combobox", name="mode", exact=True).and_(
            page.locator("[value=paint]")
        ).wait_for(timeout=60_000)
        _wait(lambda: view.controls.mode.value == "paint", what="paint mode")
        camera = view.client.camera

        position, look_at = camera_pose(30, 40)

        def settled():  # the browser reported the camera the scene set for this grid
            return np.allclose(camera.look_at, look_at, atol=0.05) and np.allclose(
                camera.position, position, atol=0.05
            )

        _wait(settled, what="the camera on the grid")
        canvas = page.locator("canvas").first.bounding_box()

        def screen(cell):
            x, y = view.layout.cell_xy(cell)
            u, v = _project(camera, (x, y, 0.15))
            scale_x = canvas["width"] / camera.image_width
            scale_y = canvas["height"] / camera.image_height
            return canvas["x"] + u * scale_x, canvas["y"] + v * scale_y

        page.mouse.click(*screen((15, 20)))
        _wait(lambda: not session.free[15, 20], what="the clicked cell painted")
        assert (~session.free).sum() == 1

        # A slow software-rendered page may take a while to see a press become a drag:
        # keep the button down until the stroke arrived.
        page.mouse.move(*screen((8, 10)))
        page.mouse.down()
        for k in range(1, 5):
            page.mouse.move(*screen((8, 10 + 5 * k)), steps=3)
            time.sleep(0.3)
        try:
            _wait(lambda: (~session.free[8, 10:31]).sum() >= 18, what="the dragged stroke")
        except AssertionError as exc:
            raise AssertionError(f"{exc}; painted: {np.argwhere(~session.free).tolist()}") from None
        finally:
            page.mouse.up()
        painted = np.argwhere(~session.free)
        assert set(map(tuple, painted)) >= {(15, 20)}
        assert all(abs(r - 8) <= 1 for r, c in painted if (r, c) != (15, 20))
        time.sleep(1.0)
        page.screenshot(path=str(artifacts_dir / "scene-after-paint.png"), timeout=120_000)
        assert page.errors == []
        page.context.close()
    finally:
        handle.stop()
        manager.close()


STATE_TIMEOUT_MS = 180_000  # for a state to come about on a busy machine (not a sleep)


@pytest.mark.parametrize(
    "viewport",
    [{"width": 1440, "height": 900}, {"width": 1280, "height": 720}],
    ids=["1440x900", "1280x720"],
)
def test_the_edit_mode_is_on_screen_without_scrolling(browser, artifacts_dir, viewport):
    manager = SessionManager()
    handle = start_scene(manager, port=0)
    try:
        session = manager.create(np.ones((20, 30), dtype=bool), start=(1, 1), goal=(18, 28))
        context = browser.new_context(viewport=viewport)
        page = context.new_page()
        page.goto(f"http://127.0.0.1:{handle.port}/?session={session.id}")
        # Waits for what the test needs, each as long as a machine at load 10 may take
        # (20 s for the panel's first text was not, there): the scene connected, the
        # session's panel filled in, the mode dropdown built.
        page.get_by_text("Connected", exact=True).wait_for(timeout=STATE_TIMEOUT_MS)
        page.get_by_text("20x30").first.wait_for(timeout=STATE_TIMEOUT_MS)
        mode = page.get_by_role("combobox", name="mode", exact=True)
        mode.wait_for(timeout=STATE_TIMEOUT_MS)
        # Fully inside the window and inside every scrolling box around it, unscrolled, once
        # the panel has settled: viser's folders open with an animated collapse (overflow
        # hidden while it runs), so a read during the animation sees the dropdown clipped.
        check = """el => {
                const box = el.getBoundingClientRect();
                const out = [];
                if (box.bottom > innerHeight || box.right > innerWidth) out.push('window');
                for (let p = el.parentElement; p; p = p.parentElement) {
                    const cs = getComputedStyle(p);
                    if (!/(auto|scroll|hidden)/.test(cs.overflowY)) continue;
                    const r = p.getBoundingClientRect();
                    if (box.top < r.top || box.bottom > r.bottom || p.scrollTop > 0) {
                        out.push(p.className || p.tagName);
                    }
                }
                return out;
            }"""
        deadline = time.monotonic() + STATE_TIMEOUT_MS / 1000
        hidden = mode.evaluate(check)
        while hidden and time.monotonic() < deadline:
            time.sleep(0.25)
            hidden = mode.evaluate(check)
        page.screenshot(
            path=str(artifacts_dir / f"scene-{viewport['width']}x{viewport['height']}.png"),
            timeout=120_000,
        )
        assert hidden == [], f"the mode dropdown is cut off by {hidden}"
        context.close()
    finally:
        handle.stop()
        manager.close()
