"""A 3-D session on the page: shown slice by slice (the z slider), its waves and LTA per
slice, painting and placing the goal on the slice shown, the plan through the volume."""

from __future__ import annotations

import base64

import httpx
import numpy as np
import pytest

from neurofield import core
from tests.pagesupport import LAPTOP, drag, open_page, settle, state

pytestmark = pytest.mark.browser

SHAPE = (4, 10, 12)


def packed(free):
    bits = np.packbits(free.ravel(), bitorder="little").tobytes()
    return {"shape": list(free.shape), "packed": base64.b64encode(bits).decode()}


def unpacked(grid):
    n = int(np.prod(grid["shape"]))
    bits = np.frombuffer(base64.b64decode(grid["packed"]), dtype=np.uint8)
    return np.unpackbits(bits, count=n, bitorder="little").astype(bool).reshape(grid["shape"])


def rows(plane):
    return ["".join("." if v else "#" for v in row) for row in plane]


def server_free(server, session_id):
    r = httpx.get(f"{server.url}/api/sessions/{session_id}", timeout=30)
    assert r.status_code == 200, r.text
    return unpacked(r.json()["grid"])


def test_a_3d_session_is_shown_painted_and_planned_slice_by_slice(browser, live_server):
    free = np.ones(SHAPE, dtype=bool)
    free[1, 2:8, 5] = False  # a wall on slice 1
    start, goal = [0, 0, 0], [3, 9, 11]
    r = httpx.post(
        f"{live_server.url}/api/sessions",
        json={"grid": packed(free), "start": start, "goal": goal},
        timeout=30,
    )
    assert r.status_code == 201, r.text
    session_id = r.json()["id"]
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    s = state(page)
    assert s["volume"] == list(SHAPE) and s["z"] == 0  # opens on the start's slice
    assert s["start"] == [0, 0] and s["goal"] is None  # the goal lies on slice 3
    assert s["start3"] == start and s["goal3"] == goal
    assert s["rows"] == rows(free[0])
    assert page.locator("#slice-box").is_visible()
    assert page.locator("#slice-z-value").inner_text() == "0 of 0–3"

    # slice 1 shows its wall; painting there blocks cells of slice 1 only
    page.locator("#slice-z").fill("1")
    page.wait_for_function("window.neurofield.state().z === 1")
    assert state(page)["rows"] == rows(free[1])
    drag(page, (6, 1), (6, 9))
    settle(page)
    painted = free.copy()
    painted[1, 6, 1:10] = False
    np.testing.assert_array_equal(server_free(live_server, session_id), painted)
    assert state(page)["rows"] == rows(painted[1])

    # the waves of slice 3 as the server computes them, tick by tick
    page.locator("#slice-z").fill("3")
    page.wait_for_function("window.neurofield.state().z === 3")
    assert state(page)["goal"] == [9, 11]
    field = core.NeuralField(painted, tuple(goal))
    for tick in (1, 2, 3):
        page.locator("#btn-step").click()
        field.step()
        page.wait_for_function(f"window.neurofield.state().tick === {tick}")
        want = sorted(map(list, np.argwhere(field.active[3]).tolist()))
        page.wait_for_function(
            "w => JSON.stringify(window.neurofield.activeCells().sort("
            "(a, b) => a[0] - b[0] || a[1] - b[1])) === JSON.stringify(w)",
            arg=want,
        )

    # plan & walk: the whole path is the session's, the slice shows its part on z = 3
    page.locator("#btn-plan").click()
    page.wait_for_function("window.neurofield.state().planCount >= 1", timeout=30_000)
    plan3 = page.evaluate("window.neurofield.model.plan3")
    assert plan3["reached"] and plan3["path"][0] == start and plan3["path"][-1] == goal
    best = core.plan(painted, tuple(start), tuple(goal), engine="exact")
    assert plan3["cost"] == best.cost
    on_slice = [[r_, c_] for z, r_, c_ in plan3["path"] if z == 3]
    assert state(page)["plan"]["path"] == on_slice and on_slice[-1] == [9, 11]
    assert page.locator("#stat-steps").inner_text() == str(len(plan3["path"]) - 1)
    # the slice's LTA: what the server holds for slice 3
    lta = httpx.get(f"{live_server.url}/api/sessions/{session_id}/lta", timeout=30).json()["lta"]
    page_lta = page.evaluate("Array.from(window.neurofield.model.lta)")
    np.testing.assert_allclose(np.reshape(page_lta, SHAPE[1:]), np.asarray(lta)[3])

    assert page.errors == []
    page.context.close()


def test_a_2d_session_hides_the_slice_control(browser, live_server):
    r = httpx.post(
        f"{live_server.url}/api/sessions",
        json={"grid": {"rows": ["....", "...."]}, "start": [0, 0], "goal": [1, 3]},
        timeout=30,
    )
    page = open_page(browser, live_server, session_id=r.json()["id"], viewport=LAPTOP)
    assert state(page)["volume"] is None
    assert page.locator("#slice-box").is_hidden()
    page.context.close()


def test_loading_the_3d_building_opens_a_3d_session_on_the_page(browser, live_server):
    r = httpx.post(
        f"{live_server.url}/api/sessions",
        json={"grid": {"rows": ["...", "..."]}, "start": [0, 0], "goal": [1, 2]},
        timeout=30,
    )
    page = open_page(browser, live_server, session_id=r.json()["id"], viewport=LAPTOP)
    page.wait_for_function("document.querySelector('#map-list').options.length > 0")
    page.get_by_label("Saved", exact=True).select_option("building-3d")
    page.get_by_role("button", name="Load map").click()
    page.wait_for_function("window.neurofield.state().volume !== null")
    s = state(page)
    stored = httpx.get(f"{live_server.url}/api/maps/building-3d", timeout=30).json()
    assert s["volume"] == stored["shape"] == [12, 32, 40]
    assert s["start3"] == stored["start"] and s["z"] == stored["start"][0]
    assert s["rows"] == rows(unpacked(stored["grid"])[s["z"]])
    assert f"session={s['id']}" in page.url and s["id"] != r.json()["id"]
    assert page.errors == []
    page.context.close()


def test_saving_a_3d_session_stores_the_whole_volume(browser, live_server):
    free = core.random_building((6, 8, 9), seed=4)
    start, goal = core.far_apart_pair(free)
    r = httpx.post(
        f"{live_server.url}/api/sessions",
        json={"grid": packed(free), "start": list(start), "goal": list(goal)},
        timeout=30,
    )
    page = open_page(browser, live_server, session_id=r.json()["id"], viewport=LAPTOP)
    page.get_by_label("Name").fill("tower-copy")
    page.get_by_role("button", name="Save map").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        " m.innerText.includes('Saved \"tower-copy\"'))"
    )
    stored = httpx.get(f"{live_server.url}/api/maps/tower-copy", timeout=30).json()
    assert stored["shape"] == [6, 8, 9]
    np.testing.assert_array_equal(unpacked(stored["grid"]), free)
    assert stored["start"] == list(start) and stored["goal"] == list(goal)
    assert page.errors == []
    page.context.close()
