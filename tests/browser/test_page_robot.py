"""The page shows the session's robot (drawn from its robot events) walking while the user
paints a wall across its way: it re-routes around the wall and reaches the goal."""

from __future__ import annotations

import itertools
import time

import pytest
from neurofield.core import exact_distance
from neurofield.core.maps import parse_rows

from tests.pagesupport import (
    blank_rows,
    cell_xy,
    drag,
    get_session,
    make_session,
    open_page,
    settle,
)

pytestmark = pytest.mark.browser


def robot_cell(page):
    text = page.evaluate("document.body.dataset.robot || ''")
    if not text:
        return None, None
    cell, state = text.split(":")
    return tuple(int(v) for v in cell.split(",")), state


def watch_robot(page) -> None:
    """Record every value the page gives its robot (a poll can miss a cell on a busy machine)."""
    page.evaluate(
        """() => {
            window.robotTrail = [];
            new MutationObserver((records) => {
                for (const r of records) window.robotTrail.push(r.oldValue || '');
            }).observe(document.body, { attributeFilter: ['data-robot'], attributeOldValue: true });
        }"""
    )


def robot_trail(page) -> list[tuple[int, int]]:
    """Every cell the page has shown the robot in, in order, since watch_robot."""
    values = page.evaluate("[...window.robotTrail, document.body.dataset.robot || '']")
    cells = []
    for text in values:
        if text:
            cell = tuple(int(v) for v in text.split(":")[0].split(","))
            if not cells or cells[-1] != cell:
                cells.append(cell)
    return cells


def pixel(page, r, c):
    """The map canvas's colour at the centre of cell (r, c)."""
    return page.evaluate(
        """([r, c]) => {
            const canvas = document.getElementById('map');
            const [x, y] = window.neurofield.cellCenter(r, c);
            const k = canvas.width / canvas.getBoundingClientRect().width;
            return Array.from(canvas.getContext('2d')
                .getImageData(Math.round(x * k), Math.round(y * k), 1, 1).data);
        }""",
        [r, c],
    )


def test_the_page_shows_the_robot_moving_while_you_paint(browser, live_server, artifacts_dir):
    # wide enough that the wall is painted well before the robot gets there, even on a
    # busy machine (painting under the robot is refused)
    height, width = 16, 60
    start, goal = (8, 1), (8, 58)
    session_id = make_session(
        live_server, blank_rows(height, width), start=list(start), goal=list(goal)
    )
    page = open_page(browser, live_server, session_id=session_id)
    watch_robot(page)
    page.get_by_role("button", name="Wall brush").click()
    page.get_by_role("button", name="Robot walk").click()
    page.wait_for_function("(document.body.dataset.robot || '').endsWith(':walking')")
    seen = []
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:  # it moves on the page by itself
        cell, _ = robot_cell(page)
        if cell and (not seen or seen[-1] != cell):
            seen.append(cell)
        if cell and cell[1] >= 3:
            break
        time.sleep(0.05)
    assert len(seen) >= 2 and seen[-1][1] >= 3, seen
    drag(page, (0, 50), (13, 50))  # a wall across its way, a gap at rows 14-15
    settle(page)
    while time.monotonic() < deadline + 40:
        cell, state = robot_cell(page)
        if cell and cell != seen[-1]:
            seen.append(cell)
        if state == "reached":
            break
        time.sleep(0.05)
    session = get_session(live_server, session_id)
    assert robot_cell(page) == (goal, "reached"), (
        f"page: {robot_cell(page)}, server: {session['robot']}, tick {session.get('tick')}, "
        f"seen: {seen}"
    )
    free = parse_rows(session["grid"]["rows"])
    assert not free[:14, 50].any() and free[14:, 50].all()
    seen = robot_trail(page)
    assert seen[0] == start and seen[-1] == goal, seen
    # one cell a step: the page showed every step of the walk
    steps = itertools.pairwise(seen)
    assert all(max(abs(a - c), abs(b - d)) == 1 for (a, b), (c, d) in steps), seen
    assert all(free[c] for c in seen), "the page showed it on a wall"
    assert any(c[1] == 50 and c[0] >= 14 for c in seen), f"not round by the gap: {seen}"
    assert session["robot"]["state"] == "reached" and session["robot"]["replans"] >= 1
    assert session["robot"]["cost"] <= len(seen) - 1 + exact_distance(free, goal)[start] + 20
    # the robot is drawn at the goal (its reached colour over the goal's red marker)
    deadline = time.monotonic() + 10
    while True:
        red, green, blue, _ = pixel(page, *goal)
        if (green > red and green > 150) or time.monotonic() > deadline:
            break
        page.wait_for_timeout(50)
    assert green > red and green > 150, (red, green, blue)
    page.screenshot(path=artifacts_dir / "page-robot.png")
    assert page.errors == []
    page.context.close()


def test_the_page_draws_the_movers_as_they_move(browser, live_server):
    import json
    import urllib.request

    session_id = make_session(live_server, blank_rows(12, 20), start=[0, 0], goal=[11, 19])
    body = {"movers": [{"cells": [[5, 2], [6, 3]], "velocity": [0, 1]}], "period": 2}
    req = urllib.request.Request(
        f"{live_server.url}/api/sessions/{session_id}/movers",
        data=json.dumps(body).encode(),
        method="POST",
        headers={"content-type": "application/json"},
    )
    with urllib.request.urlopen(req, timeout=30) as r:
        assert r.status == 200
    page = open_page(browser, live_server, session_id=session_id)
    page.wait_for_function("(document.body.dataset.movers || '').includes('[5,2]')")
    deadline = time.monotonic() + 10  # drawn on the next animation frame
    while True:
        red, green, blue, _ = pixel(page, 5, 2)
        if (blue > green and red > green) or time.monotonic() > deadline:
            break
        page.wait_for_timeout(50)
    assert blue > green and red > green, (red, green, blue)  # the movers' violet
    page.get_by_role("button", name="Play").click()  # the field ticks: they move
    page.wait_for_function("!(document.body.dataset.movers || '').includes('[5,2]')")
    assert page.errors == []
    page.context.close()


def test_the_movers_tool_drags_a_mover_and_its_velocity(browser, live_server):
    session_id = make_session(live_server, blank_rows(12, 20), start=[0, 0], goal=[11, 19])
    page = open_page(browser, live_server, session_id=session_id)
    page.get_by_role("button", name="Movers tool").click()
    drag(page, (5, 2), (6, 4))
    page.wait_for_function("(document.body.dataset.movers || '').includes('[[5,2],[6,4]]')")
    movers = get_session(live_server, session_id)["movers"]
    assert movers == [{"cells": [[5, 2], [6, 4]], "velocity": [0, 1]}]
    drag(page, (6, 3), (3, 3))  # from inside it, upwards: it moves up
    page.wait_for_function("(document.body.dataset.movers || '').includes('[-1,0]')")
    assert get_session(live_server, session_id)["movers"][0]["velocity"] == [-1, 0]
    page.keyboard.down("Shift")
    page.mouse.click(*cell_xy(page, 5, 3))  # shift-click removes it
    page.keyboard.up("Shift")
    page.wait_for_function("document.body.dataset.movers === '[]'")
    assert get_session(live_server, session_id)["movers"] == []
    assert page.errors == []
    page.context.close()
