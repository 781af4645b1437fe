"""Metres on maps that have them (issue 24): on a session whose map has a resolution (an
imported ROS map) the hover read-out gives the cell and its centre in metres, the Stats
give the path's length in metres, and the goal tolerance and inflation radii speak
metres; on a map in cells they speak cells."""

from __future__ import annotations

import base64

import httpx
import numpy as np
import pytest
from neurofield.core.maps import inflate, traversal_cost, write_ros_map

from tests.pagesupport import LAPTOP, blank_rows, cell_xy, make_session, open_page, state

pytestmark = pytest.mark.browser

RES, OX, OY = 0.05, 1.0, 2.0


def import_ros(server, tmp_path, name: str, free: np.ndarray) -> None:
    write_ros_map(tmp_path / f"{name}.yaml", free, resolution=RES, origin=(OX, OY, 0.0))
    files = [
        ("files", (f"{name}.yaml", (tmp_path / f"{name}.yaml").read_bytes(), "text/yaml")),
        ("files", (f"{name}.pgm", (tmp_path / f"{name}.pgm").read_bytes(), "image/x-pgm")),
    ]
    r = httpx.post(f"{server.url}/api/maps/{name}/import", files=files, timeout=30)
    assert r.status_code == 201, r.text


def hover(page, r: int, c: int) -> str:
    page.mouse.move(*cell_xy(page, r, c))
    return page.locator("#hover").inner_text()


def text(page, selector: str) -> str:
    return page.locator(selector).inner_text()


def plan_and_walk(page) -> dict:
    count = state(page)["planCount"]
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function(f"window.neurofield.state().planCount > {count}", timeout=20_000)
    return state(page)["plan"]


def test_a_ros_map_speaks_metres_in_the_read_out_the_stats_and_the_costs_card(
    browser, live_server, tmp_path
):
    free = np.ones((12, 16), dtype=bool)
    free[0:8, 8] = False
    import_ros(live_server, tmp_path, "page-metres", free)
    body = {"map": "page-metres", "start": [2, 2], "goal": [2, 13]}
    r = httpx.post(f"{live_server.url}/api/sessions", json=body, timeout=30)
    assert r.status_code == 201, r.text
    sid = r.json()["id"]
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    # cell (6, 1): x = 1 + 1.5 * 0.05 = 1.075, y = 2 + (12 - 6 - 0.5) * 0.05 = 2.275
    assert hover(page, 6, 1) == "(6, 1) x 1.075 m, y 2.275 m free"
    assert hover(page, 3, 8).startswith("(3, 8) x 1.425 m, y 2.425 m obstacle")
    for unit in ("#inflate-radius-unit", "#inflate-inscribed-unit", "#goal-tolerance-unit"):
        assert text(page, unit) == "m"
    # the default radius of 4 cells, in metres
    assert page.locator("#inflate-radius").input_value() == "0.2"
    page.locator("#inflate-radius").fill("0.15")
    page.get_by_role("button", name="Inflate").click()
    page.wait_for_function("window.neurofield.state().cost !== null")
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    packed = session["cost"]
    cost = np.frombuffer(base64.b64decode(packed["data"]), dtype="<f4").astype(float)
    want = traversal_cost(inflate(free, RES, 0.0, 0.15, 1.0), start=(2, 2))
    want[~free] = 1.0
    np.testing.assert_array_equal(cost.reshape(free.shape), want)  # 0.15 m = 3 cells
    tolerance = page.locator("#goal-tolerance")
    tolerance.fill("0.1")
    tolerance.press("Enter")
    page.wait_for_function("window.neurofield.state().params.goal_tolerance === 2")  # cells
    plan = plan_and_walk(page)
    steps = np.abs(np.diff(np.array(plan["path"]), axis=0))
    length = float(np.sqrt((steps**2).sum(axis=1)).sum())
    assert plan["length_m"] == pytest.approx(length * RES, abs=1e-12)
    assert text(page, "#stat-length") == f"{round(length * RES, 3):g} m"
    assert text(page, "#stat-work") == f"{plan['ticks']} ticks of the field"
    assert text(page, "#stat-time").endswith(("ms", " s"))
    assert page.errors == []
    page.context.close()


def test_a_map_in_cells_speaks_cells(browser, live_server):
    sid = make_session(live_server, blank_rows(6, 9), start=[0, 0], goal=[5, 8])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    assert hover(page, 2, 3) == "(2, 3) free"
    for unit in ("#inflate-radius-unit", "#inflate-inscribed-unit", "#goal-tolerance-unit"):
        assert text(page, unit) == "cells"
    assert page.locator("#inflate-radius").input_value() == "4"
    tolerance = page.locator("#goal-tolerance")
    tolerance.fill("1.5")
    tolerance.press("Enter")
    page.wait_for_function("window.neurofield.state().params.goal_tolerance === 1.5")
    plan = plan_and_walk(page)
    assert "length_m" not in plan
    steps = np.abs(np.diff(np.array(plan["path"]), axis=0))
    length = float(np.sqrt((steps**2).sum(axis=1)).sum())
    assert text(page, "#stat-length") == f"{round(length, 3):g} cells"
    assert page.errors == []
    page.context.close()


def test_an_imported_ros_map_opens_in_metres_with_its_unknown_cells_drawn_apart(
    browser, live_server, tmp_path
):
    # Import on the page (the .yaml with its .pgm): the session takes the map whole, in
    # metres, its start and goal on free cells; the cells the scan never saw (ROS -1,
    # map_server's grey) are drawn in their own colour with a legend entry, not as walls,
    # and are blocked to plan on (the import's default).
    free = np.ones((12, 16), dtype=bool)
    free[0:8, 8] = False
    unknown = np.zeros_like(free)
    unknown[9:12, 11:16] = True
    write_ros_map(
        tmp_path / "scan.yaml", free, resolution=RES, origin=(OX, OY, 0.0), unknown=unknown
    )
    page = open_page(browser, live_server, viewport=LAPTOP)
    assert page.locator("#legend-unknown").is_hidden()
    page.get_by_label("Import").set_input_files(
        [str(tmp_path / "scan.yaml"), str(tmp_path / "scan.pgm")]
    )
    page.get_by_label("Name").fill("page-scan")
    page.get_by_role("button", name="Import file").click()
    page.wait_for_function("document.body.dataset.size === '12x16'", timeout=20_000)
    page.wait_for_function("window.neurofield.model.resolution === 0.05")
    s = state(page)
    blocked = free & ~unknown
    assert s["rows"] == ["".join("." if v else "#" for v in row) for row in blocked]
    assert blocked[tuple(s["start"])] and blocked[tuple(s["goal"])]  # on free cells
    assert page.locator("#legend-unknown").is_visible()
    assert text(page, "#legend-unknown") == "unknown (not mapped)"
    assert hover(page, 10, 12).endswith("unknown, blocked")
    assert hover(page, 3, 8).endswith("obstacle")
    colours = page.evaluate(
        "() => import('/static/js/render/palette.js')"
        ".then((p) => [p.COLORS.unknown, p.COLORS.wall])"
    )
    pixels = page.evaluate(
        "() => { const r = window.neurofield.renderer; r.compose(); return Array.from(r.pixels); }"
    )
    px = np.array(pixels, dtype=np.int64).reshape(free.shape)
    assert colours[0] != colours[1]
    assert (px[unknown] == colours[0]).all() and (px[~free] == colours[1]).all()
    assert text(page, "#inflate-radius-unit") == "m"
    assert page.errors == []
    page.context.close()
