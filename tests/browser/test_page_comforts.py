"""What PathFinding.js users take for granted (issue 24), on the real page: plain "Allow
diagonal" and "Don't cut corners" controls over the metric and corner options, metric
names that say what they do, Clear walls and Clear path, start and goal markers grabbed
anywhere they are drawn (a near miss paints no wall), a help that covers every tool with
keys in the toolbar's order, and a glossary one click from each term."""

from __future__ import annotations

import json

import httpx
import numpy as np
import pytest
from neurofield.core.maps import parse_rows

from tests.pagesupport import (
    LAPTOP,
    blank_rows,
    get_session,
    make_session,
    open_page,
    settle,
    state,
)

pytestmark = pytest.mark.browser


def patch_body(page, action) -> dict:
    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        action()
    return json.loads(info.value.request.post_data)


def plan_and_walk(page) -> dict:
    count = state(page)["planCount"]
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function(f"window.neurofield.state().planCount > {count}", timeout=20_000)
    return state(page)["plan"]


def test_allow_diagonal_and_dont_cut_corners_set_the_metric_and_corner_options(
    browser, live_server
):
    sid = make_session(live_server, blank_rows(8, 8), start=[0, 0], goal=[7, 7])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    names = page.locator("#metric option").all_inner_texts()
    assert names[3].startswith("zig-zag: diagonal 1, straight 3")  # "diagonal", named honestly
    assert names[2] == "4 moves only, no diagonals (manhattan)"
    assert page.get_by_label("Allow diagonal").is_checked()
    assert not page.get_by_label("Don't cut corners").is_checked()
    body = patch_body(page, lambda: page.get_by_label("Allow diagonal").uncheck())
    assert body["params"]["metric"] == "manhattan"
    assert page.get_by_label("Metric").input_value() == "manhattan"
    assert page.get_by_label("Cost of moving up-left").input_value() == ""
    plan = plan_and_walk(page)
    steps = np.abs(np.diff(np.array(plan["path"]), axis=0))
    assert (steps.sum(axis=1) == 1).all() and len(steps) == 14  # 4 moves: no diagonal
    body = patch_body(page, lambda: page.get_by_label("Allow diagonal").check())
    assert body["params"]["metric"] == "chebyshev"
    body = patch_body(page, lambda: page.get_by_label("Don't cut corners").check())
    assert body["params"]["corner_cutting"] is False
    page.wait_for_function("window.neurofield.state().params.corner_cutting === false")
    # a preset without diagonals picked in the menu unticks Allow diagonal
    patch_body(page, lambda: page.get_by_label("Metric").select_option("manhattan"))
    page.wait_for_function("!document.getElementById('allow-diagonal').checked")
    assert get_session(live_server, sid)["params"]["corner_cutting"] is False
    assert page.errors == []
    page.context.close()


def test_clear_walls_asks_then_frees_every_cell_and_clear_path_takes_the_path_off(
    browser, live_server
):
    rows = blank_rows(10, 12)
    rows[4] = "..########.."
    sid = make_session(live_server, rows, start=[1, 5], goal=[8, 5])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    plan = plan_and_walk(page)
    assert plan["reached"]
    page.wait_for_function("window.neurofield.renderer.model.path !== null")
    page.get_by_role("button", name="Clear path").click()
    page.wait_for_function("window.neurofield.state().plan === null")
    assert page.evaluate("window.neurofield.renderer.model.path") is None
    assert page.evaluate("window.neurofield.renderer.walk") is None
    assert parse_rows(get_session(live_server, sid)["grid"]["rows"]).sum() == 120 - 8  # walls stay

    page.get_by_role("button", name="Clear walls").click()
    dialog = page.get_by_role("dialog")
    assert "Clear walls removes 8 walls" in dialog.inner_text()
    dialog.get_by_role("button", name="Cancel").click()
    assert parse_rows(get_session(live_server, sid)["grid"]["rows"]).sum() == 112
    page.get_by_role("button", name="Clear walls").click()
    page.get_by_role("dialog").get_by_role("button", name="Clear walls").click()
    page.wait_for_function("window.neurofield.state().rows.every((r) => !r.includes('#'))")
    session = get_session(live_server, sid)
    assert parse_rows(session["grid"]["rows"]).all()
    assert session["start"] == [1, 5] and session["goal"] == [8, 5]  # kept
    assert page.errors == []
    page.context.close()


def test_a_click_anywhere_on_the_start_marker_grabs_it_and_paints_no_wall(browser, live_server):
    # Zoomed out, the start's circle (14 px) covers its neighbours: a click on the circle
    # but over the next cell grabs the start (and leaves it where it is) instead of
    # painting a wall there.
    sid = make_session(live_server, blank_rows(120, 200), start=[60, 100], goal=[60, 10])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    scale = page.evaluate("window.neurofield.renderer.view.scale")
    assert scale < 12  # one cell is smaller than the marker
    box = page.locator("#map").bounding_box()
    x, y = page.evaluate("window.neurofield.cellCenter(60, 100)")
    off = scale * 1.0  # the centre of the next cell to the right, inside the 7 px radius
    assert off < 7
    near = (box["x"] + x + off, box["y"] + y)
    cell_at = "([x, y]) => window.neurofield.renderer.cellAt(x, y)"
    assert page.evaluate(cell_at, [x + off, y]) == [60, 101]
    page.mouse.click(*near)  # the Wall tool is on
    settle(page)
    assert parse_rows(get_session(live_server, sid)["grid"]["rows"]).all()  # no wall
    assert state(page)["start"] == [60, 100]
    # and a drag from there moves the start
    x2, y2 = page.evaluate("window.neurofield.cellCenter(30, 150)")
    with page.expect_response(lambda r: r.request.method == "PATCH"):
        page.mouse.move(*near)
        page.mouse.down()
        page.mouse.move(box["x"] + x2, box["y"] + y2, steps=6)
        page.mouse.up()
    page.wait_for_function("JSON.stringify(window.neurofield.state().start) === '[30,150]'")
    assert parse_rows(get_session(live_server, sid)["grid"]["rows"]).all()
    assert page.errors == []
    page.context.close()


def test_the_help_covers_every_tool_and_the_keys_follow_the_toolbar(browser, live_server):
    sid = make_session(live_server, blank_rows(8, 8), start=[0, 0], goal=[7, 7])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    tools = page.locator("button.tool").all_inner_texts()
    assert tools == ["Wall", "Erase", "Cost", "Start", "Goal", "Movers", "Pan"]
    page.keyboard.press("?")
    help_box = page.locator("#help")
    text = help_box.inner_text()
    for word in [*tools, "Robot walk", "Clear path", "Clear walls", "Plan & walk", "Run to start"]:
        assert word in text, word
    # the tools' keys, in the toolbar's order
    listed = help_box.locator("ul.help-tools li b").all_inner_texts()
    assert listed == tools
    keys = help_box.locator("ul.help-tools li kbd").all_inner_texts()
    assert keys == [str(i) for i in range(1, 8)]
    page.keyboard.press("Escape")
    for key, tool in zip("1234567", [t.lower() for t in tools], strict=True):
        page.keyboard.press(key)
        pressed = page.locator("button.tool[aria-pressed='true']").get_attribute("data-tool")
        assert pressed == tool, key
    # the toolbar's titles say the same keys
    for i, tool in enumerate(tools, start=1):
        title = page.locator(f"button.tool[data-tool='{tool.lower()}']").get_attribute("title")
        assert f"({i})" in title, tool
    page.keyboard.press("b")  # Robot walk
    page.wait_for_function(
        "document.body.dataset.robot?.endsWith(':walking') ||"
        " document.body.dataset.robot?.endsWith(':reached')"
    )
    assert page.errors == []
    page.context.close()


@pytest.mark.parametrize(
    ("where", "term"),
    [
        (".legend a.term[data-term='sta']", "sta"),
        (".legend a.term[data-term='lta']", "lta"),
        ("a.term[data-term='inhibition']", "inhibition"),
        ("a.term[data-term='bound']", "bound"),
        ("a.term[data-term='maxnet']", "maxnet"),
        (".stats a.term[data-term='tick']", "tick"),
        (".stats a.term[data-term='engines']", "engines"),
    ],
)
def test_each_term_is_one_click_from_its_glossary_entry(browser, live_server, where, term):
    sid = make_session(live_server, blank_rows(8, 8), start=[0, 0], goal=[7, 7])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    requests: list[str] = []
    page.on("request", lambda r: requests.append(r.url))
    page.locator(where).first.click()
    glossary = page.get_by_role("dialog", name="Glossary")
    assert glossary.is_visible()
    assert page.locator("#glossary").get_attribute("data-term") == term
    entry = page.locator(f"#gloss-{term}")
    assert "current" in entry.get_attribute("class")
    assert entry.is_visible() and entry.evaluate(
        "(el) => { const a = el.getBoundingClientRect(),"
        " b = el.closest('dl').getBoundingClientRect();"
        " return a.top >= b.top && a.bottom <= b.bottom; }"
    )
    assert requests == []  # offline: the glossary is in the page
    page.keyboard.press("Escape")
    assert not glossary.is_visible()
    assert page.errors == []
    page.context.close()


def test_the_glossary_names_every_term_and_engine(browser, live_server):
    page = open_page(browser, live_server, viewport=LAPTOP)
    page.get_by_role("button", name="Glossary").click()
    text = page.locator("#glossary").inner_text()
    for word in ["STA", "LTA", "Inhibition A", "Period-2 bound", "MAXNET", "Tick"]:
        assert word in text, word
    engines = httpx.get(f"{live_server.url}/api/config", timeout=30).json()["engines"]
    for name in engines:
        assert page.locator("#gloss-engines + dd b", has_text=name).count() == 1, name
    assert page.errors == []
    page.context.close()
