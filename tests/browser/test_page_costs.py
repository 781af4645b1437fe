"""The page's Cost brush, Inflate control and several goals, by real clicks in Chromium; the
paths checked against ``core.exact_distance`` (the exact cost Dijkstra) on the layer the
server holds."""

from __future__ import annotations

import base64
import itertools
import json

import httpx
import numpy as np
import pytest
from neurofield.core.maps import inflate, parse_rows, traversal_cost

from neurofield import core
from tests.pagesupport import (
    LAPTOP,
    blank_rows,
    cell_xy,
    click_cell,
    drag,
    get_session,
    make_session,
    open_page,
    settle,
    state,
)

pytestmark = pytest.mark.browser


def server_cost(session: dict) -> np.ndarray:
    packed = session["cost"]
    data = np.frombuffer(base64.b64decode(packed["data"]), dtype="<f4").astype(float)
    return data.reshape(packed["shape"])


def path_cost(path, cost) -> float:
    """Chebyshev: every move pays the entered cell's cost."""
    for a, b in itertools.pairwise(path):
        assert max(abs(a[0] - b[0]), abs(a[1] - b[1])) == 1
    return float(sum(cost[tuple(b)] for b in path[1:]))


def plan_and_walk(page) -> dict:
    count = state(page)["planCount"]
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function(f"window.neurofield.state().planCount > {count}")
    return state(page)["plan"]


def test_painting_costs_bends_the_path_as_the_exact_planner_says(browser, live_server):
    rows = blank_rows(16, 24)
    start, goal = (8, 2), (8, 21)
    sid = make_session(live_server, rows, start=list(start), goal=list(goal))
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    plain = plan_and_walk(page)
    assert plain["cost"] == 19 and [8, 12] in plain["path"]

    # an expensive ridge across the whole map, with one cheap pass at row 3
    page.get_by_role("button", name="Cost brush").click()
    page.locator("#cost-value").fill("9")
    assert page.locator("#cost-value-out").inner_text() == "9"
    drag(page, (0, 12), (15, 12), steps=30)
    page.locator("#cost-value").fill("2")
    click_cell(page, 3, 12)
    settle(page)

    session = get_session(live_server, sid)
    cost = server_cost(session)
    want = np.ones((16, 24))
    want[:, 12] = 9
    want[3, 12] = 2
    np.testing.assert_array_equal(cost, want)
    assert state(page)["cost"] == want.ravel().tolist()  # the page's layer is the server's
    assert parse_rows(session["grid"]["rows"]).all()  # walls untouched
    # the layer is drawn: a cost 9, a cost 2 and a plain cell get three different colours
    # (on the LTA landscape: the field follows the paints, so "auto" shows its waves again
    # until it is settled and the start has fired, and a firing cell hides its terrain)
    page.select_option("#view-mode", "lta")
    pixels = page.evaluate(
        """([a, b, c]) => {
          const r = window.neurofield.renderer;
          r.compose();
          return [r.pixels[a], r.pixels[b], r.pixels[c]];
        }""",
        [8 * 24 + 12, 3 * 24 + 12, 8 * 24 + 5],
    )
    assert len(set(pixels)) == 3, pixels

    plan = plan_and_walk(page)
    D = core.exact_distance(parse_rows(rows), goal, cost=cost)
    assert plan["reached"] and plan["cost"] == D[start] == 20
    assert [3, 12] in plan["path"]  # the robot takes the cheap pass
    assert path_cost(plan["path"], cost) == D[start]
    # the running field followed the cost paints (no restart: the tick went on) and, once
    # settled, holds the new costs: LTA = tick - D
    session = get_session(live_server, sid)
    assert session["settled"] and session["tick"] > plain["cost"] + 1
    r = httpx.get(f"{live_server.url}/api/sessions/{sid}/lta", timeout=30)
    assert r.status_code == 200, r.text
    lta = np.array(r.json()["lta"])
    assert lta[start] == r.json()["tick"] - D[start]
    assert page.errors == []
    page.context.close()


def test_shift_click_adds_goals_and_the_goal_settings_reach_the_server(browser, live_server):
    rows = blank_rows(12, 20)
    start = (6, 1)
    sid = make_session(live_server, rows, start=list(start), goal=[6, 18])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Place goal").click()
    x, y = cell_xy(page, 0, 5)
    page.keyboard.down("Shift")
    page.mouse.click(x, y)
    page.keyboard.up("Shift")
    page.wait_for_function("window.neurofield.state().goals.length === 2")
    assert get_session(live_server, sid)["goals"] == [[6, 18], [0, 5]]

    plan = plan_and_walk(page)
    free = parse_rows(rows)
    D = core.exact_distance(free, [(6, 18), (0, 5)])
    assert plan["reached"] and plan["path"][-1] == [0, 5] and plan["cost"] == D[start] == 6

    page.keyboard.down("Shift")
    page.mouse.click(x, y)  # on an existing goal: removes it
    page.keyboard.up("Shift")
    page.wait_for_function("window.neurofield.state().goals.length === 1")
    assert get_session(live_server, sid)["goals"] == [[6, 18]]

    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        page.locator("#goal-tolerance").fill("2.5")
    assert json.loads(info.value.request.post_data)["params"] == {"goal_tolerance": 2.5}
    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        page.get_by_label("Walk to the nearest reachable cell").check()
    assert json.loads(info.value.request.post_data)["params"] == {"nearest_reachable": True}
    params = get_session(live_server, sid)["params"]
    assert params["goal_tolerance"] == 2.5 and params["nearest_reachable"] is True
    plan = plan_and_walk(page)
    end = np.array(plan["path"][-1])
    assert plan["reached"] and np.hypot(*(end - (6, 18))) <= 2.5
    assert page.errors == []
    page.context.close()


def test_inflate_turns_the_obstacles_into_a_costmap(browser, live_server):
    rows = blank_rows(14, 22)
    for r in range(0, 10):
        rows[r] = rows[r][:10] + "#" + rows[r][11:]
    start, goal = (2, 3), (2, 18)
    sid = make_session(live_server, rows, start=list(start), goal=list(goal))
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.locator("#inflate-radius").fill("3")
    page.get_by_role("button", name="Inflate").click()
    page.wait_for_function("window.neurofield.state().cost !== null")
    free = parse_rows(rows)
    want = traversal_cost(inflate(free, 1.0, 0.0, 3.0, 1.0), start=start)
    want[~free] = 1.0
    cost = server_cost(get_session(live_server, sid))
    np.testing.assert_array_equal(cost, want)
    assert cost[2, 9] > 1 and cost[2, 5] == 1  # next to the wall dear, far from it plain
    plan = plan_and_walk(page)
    D = core.exact_distance(free, goal, cost=cost)
    assert plan["reached"] and plan["cost"] == D[start]
    assert path_cost(plan["path"], cost) == D[start]
    page.get_by_role("button", name="Flat ground").click()
    page.wait_for_function("window.neurofield.state().cost === null")
    assert get_session(live_server, sid)["has_cost"] is False
    assert page.errors == []
    page.context.close()
