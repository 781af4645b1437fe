"""The compare page (/compare) in a real Chromium: a wall painted by a drag, start and goal
placed by clicks, Plan sends what POST /api/plan/trace answers for the same body, and the
one slider, moved with the keyboard, shows at each position the field's tick and the
search's expansion it names, with the counts the endpoint's own summaries give there."""

from __future__ import annotations

import httpx
import pytest

pytestmark = pytest.mark.browser
VIEW = {"width": 1400, "height": 1000}
TRACE_MS = 180_000  # the first trace may compile the kernels on a loaded machine

SIZE, WALL_COL, START, GOAL = 16, 8, (8, 2), (8, 13)


def open_compare_page(browser, server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(server.url + "/compare")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    return page


def state(page) -> dict:
    return page.evaluate("window.neurofieldCompare.state()")


def xy(page, cell, pane="field"):
    return page.evaluate("(a) => window.neurofieldCompare.clientXY(...a)", [pane, *cell])


def click_cell(page, cell, pane="field"):
    page.mouse.click(*xy(page, cell, pane))


def plan(page) -> dict:
    before = state(page)["traces"]
    page.click("#btn-plan")
    page.wait_for_function(f"window.neurofieldCompare.state().traces > {before}", timeout=TRACE_MS)
    return state(page)


def post_trace(server, body) -> dict:
    r = httpx.post(f"{server.url}/api/plan/trace", json=body, timeout=TRACE_MS / 1000)
    assert r.status_code == 200, r.text
    return r.json()


def figures(page) -> dict:
    return page.evaluate(
        """() => Object.fromEntries([...document.querySelectorAll('.figures dd')]
             .map((d) => [d.id, d.dataset.value]))"""
    )


def slide_to(page, position: int) -> None:
    """Move the slider with the keyboard: Home, then one ArrowRight a step."""
    page.focus("#timeline")
    page.keyboard.press("Home")
    for _ in range(position):
        page.keyboard.press("ArrowRight")
    page.wait_for_function(f"document.body.dataset.position === '{position}'")


def check_shown(page, answer, algorithm, position):
    """The figures at slider ``position``: tick and step as the page's rule names them,
    counts as the endpoint's summaries give them."""
    field = answer["field"]
    search = next(s for s in answer["searches"] if s["algorithm"] == algorithm)
    span = max(field["ticks"], *(s["expanded"] for s in answer["searches"]))
    tick = position * field["ticks"] // span
    step = position * search["expanded"] // span
    shown = figures(page)
    assert shown["fig-tick"] == str(tick)
    assert shown["fig-active"] == str(field["active_by_tick"][tick])
    assert shown["fig-fired"] == str(field["fired_by_tick"][tick])
    assert shown["fig-step"] == str(step)
    assert shown["fig-expanded"] == str(step)
    assert shown["fig-open"] == str(search["open_sizes"][step])
    assert float(shown["fig-search-cost"]) == search["cost"]
    assert float(shown["fig-field-cost"]) == field["cost"]
    return shown


def test_the_slider_shows_the_endpoints_counts_at_every_position(
    browser, live_server, artifacts_dir
):
    page = open_compare_page(browser, live_server)
    page.select_option("#map-select", f"blank:{SIZE}x{SIZE}")
    page.wait_for_function(f"window.neurofieldCompare.state().height === {SIZE}")
    # a wall down column 8 with gaps at rows 0 and 15, painted by one drag
    page.click("#tool-walls")
    page.mouse.move(*xy(page, (1, WALL_COL), "search"))
    page.mouse.down()
    page.mouse.move(*xy(page, (14, WALL_COL), "search"), steps=30)
    page.mouse.up()
    rows = [
        "".join("#" if c == WALL_COL and 1 <= r <= 14 else "." for c in range(SIZE))
        for r in range(SIZE)
    ]
    assert state(page)["rows"] == rows
    page.click("#tool-start")
    click_cell(page, START)
    page.click("#tool-goal")
    click_cell(page, GOAL, pane="search")
    s = state(page)
    assert (s["start"], s["goal"]) == (list(START), list(GOAL))

    s = plan(page)
    assert page.errors == []
    body = {
        "grid": {"rows": rows},
        "start": list(START),
        "goal": list(GOAL),
        "metric": "chebyshev",
        "corner_cutting": True,
    }
    assert s["body"] == body
    answer = post_trace(live_server, body)  # the same body, straight to the endpoint
    field = answer["field"]
    astar, dijkstra = answer["searches"]
    span = max(field["ticks"], astar["expanded"], dijkstra["expanded"])
    assert page.get_attribute("#timeline", "max") == str(span)
    # the end: the whole wave and every expansion, the figures the endpoint sums up
    shown = check_shown(page, answer, "astar", span)
    assert shown["fig-fired"] == str(field["fired"]) and shown["fig-tick"] == str(field["ticks"])
    assert shown["fig-expanded"] == str(astar["expanded"])
    # around the wall through the gap at (15, 8): max(7, 6) + max(7, 5) = 14 chebyshev moves
    # (the gap at (0, 8) costs 8 + 8); the field, A* and Dijkstra agree
    assert field["cost"] == astar["cost"] == dijkstra["cost"] == 14
    assert astar["expanded"] < dijkstra["expanded"]
    page.screenshot(path=str(artifacts_dir / "compare-end.png"))

    for position in (1, 5, span // 2):
        slide_to(page, position)
        check_shown(page, answer, "astar", position)
    page.select_option("#search-algo", "dijkstra")
    page.wait_for_function("document.getElementById('search-title').textContent === 'Dijkstra'")
    check_shown(page, answer, "dijkstra", span // 2)
    page.screenshot(path=str(artifacts_dir / "compare-middle.png"))
    assert page.errors == []


def test_a_library_map_plans_by_name_and_octile_explains_the_missing_field(browser, live_server):
    page = open_compare_page(browser, live_server)
    page.select_option("#map-select", "map:paper-demo")
    page.wait_for_function("window.neurofieldCompare.state().mapName === 'paper-demo'")
    s = plan(page)
    assert s["body"]["map"] == "paper-demo" and "grid" not in s["body"]
    answer = post_trace(live_server, s["body"])
    field, astar = answer["field"], answer["searches"][0]
    shown = figures(page)
    assert shown["fig-fired"] == str(field["fired"])
    assert shown["fig-expanded"] == str(astar["expanded"])
    assert shown["fig-open"] == str(astar["open_sizes"][-1])

    page.select_option("#metric", "octile")
    s = plan(page)
    assert s["body"]["metric"] == "octile"
    reason = page.locator("#field-reason")
    assert reason.is_visible()
    assert "whole ticks" in reason.inner_text()
    assert figures(page)["fig-tick"] == ""  # no wave to show
    assert page.errors == []


def test_the_main_page_links_here(browser, live_server):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.goto(live_server.url + "/")
    page.click("#link-compare")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    assert page.url == live_server.url + "/compare"
