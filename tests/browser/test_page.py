"""The browser page at `/`: real clicks in Chromium against a real `neurofield serve`."""

from __future__ import annotations

import json

import httpx
import pytest

from tests.pagesupport import (
    BIG,
    LAPTOP,
    blank_rows,
    cell_xy,
    click_cell,
    drag,
    get_session,
    make_session,
    messages,
    obstacles,
    open_page,
    settle,
    state,
)

pytestmark = pytest.mark.browser


# ---- tests ------------------------------------------------------------------------------
def test_painted_wall_is_avoided_and_shown_cost_equals_api_plan(
    browser, live_server, artifacts_dir
):
    session_id = make_session(live_server, blank_rows(20, 30))
    page = open_page(browser, live_server, session_id=session_id)
    assert state(page)["id"] == session_id
    assert page.url.endswith(f"?session={session_id}")

    # Paint a wall down column 15 by dragging the mouse, brush size 1.
    page.get_by_role("button", name="Wall brush").click()
    drag(page, (2, 15), (17, 15))
    settle(page)
    wall = {(r, 15) for r in range(2, 18)}
    session = get_session(live_server, session_id)
    assert obstacles(session["grid"]["rows"]) == wall
    assert obstacles(state(page)["rows"]) == wall

    # Place start and goal with their tools.
    page.get_by_role("button", name="Place start").click()
    click_cell(page, 10, 25)
    page.get_by_role("button", name="Place goal").click()
    click_cell(page, 10, 5)
    page.wait_for_function(
        "(() => { const s = window.neurofield.state();"
        " return JSON.stringify([s.start, s.goal]) === '[[10,25],[10,5]]'; })()"
    )
    session = get_session(live_server, session_id)
    assert (session["start"], session["goal"]) == ([10, 25], [10, 5])

    # Play until the wave reaches the start (the page pauses by the paper's stop rule).
    page.get_by_label("Speed").fill("60")
    page.get_by_role("button", name="Play").click()
    page.wait_for_function("window.neurofield.state().reachedTick !== null", timeout=20_000)
    page.wait_for_function("!window.neurofield.state().playing")
    reached_tick = state(page)["reachedTick"]
    # Around the wall: the hop distance from (10, 5) to (10, 25) via row 1 or row 18.
    assert reached_tick == 1 + max(abs(10 - 1), abs(15 - 5)) + max(abs(10 - 1), abs(25 - 15))
    assert page.locator("#stat-start-active").inner_text() == f"yes, tick {reached_tick}"

    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    plan = state(page)["plan"]
    assert plan["reached"] is True
    path = [tuple(cell) for cell in plan["path"]]
    assert path[0] == (10, 25) and path[-1] == (10, 5)
    assert not set(path) & wall
    assert any(r < 2 or r > 17 for r, c in path if c == 15)

    expected = httpx.post(
        f"{live_server.url}/api/plan",
        json={"grid": {"rows": session["grid"]["rows"]}, "start": [10, 25], "goal": [10, 5]},
        timeout=30,
    ).json()
    assert float(page.locator("#stat-cost").get_attribute("data-cost")) == expected["cost"]
    assert float(page.locator("#stat-cost").inner_text()) == pytest.approx(expected["cost"])
    assert page.locator("#stat-steps").inner_text() == str(len(path) - 1)
    assert page.locator("#stat-outcome").inner_text() == "reached the goal"
    page.wait_for_timeout(1500)  # let the robot walk
    page.screenshot(path=artifacts_dir / "wall-plan-1400x900.png")

    # Dragging the goal with the wall brush moves it (and paints nothing); the running field
    # follows the new goal (issue 14: no restart, the tick goes on).
    page.get_by_role("button", name="Wall brush").click()
    drag(page, (10, 5), (13, 3))
    page.wait_for_function("window.neurofield.state().goal?.join() === '13,3'")
    session = get_session(live_server, session_id)
    assert session["goal"] == [13, 3] and session["tick"] > 0
    assert obstacles(session["grid"]["rows"]) == wall
    assert state(page)["plan"] is None
    assert page.errors == []
    page.context.close()


def test_noise_controls_change_what_the_page_sends_and_seeded_walks_repeat(browser, live_server):
    rows = blank_rows(16, 24)
    for r in range(3, 13):
        rows[r] = rows[r][:11] + "#" + rows[r][12:]
    session_id = make_session(live_server, rows, start=[8, 20], goal=[8, 2])
    page = open_page(browser, live_server, session_id=session_id)

    def patch_body(action):
        # Wait for the answer, not just the request, so the server has applied it.
        with page.expect_response(
            lambda r: r.request.method == "PATCH" and f"/api/sessions/{session_id}" in r.url
        ) as info:
            action()
        return json.loads(info.value.request.post_data)

    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    initial = config["ranges"]["selection_bits"]["initial"]  # the slider's starting value
    body = patch_body(lambda: page.get_by_label("Selection noise").check())
    assert body["params"] == {"noise": {"selection_bits": initial}}
    body = patch_body(lambda: page.get_by_label("Selection bits").fill("-1"))
    assert body["params"] == {"noise": {"selection_bits": -1}}
    body = patch_body(lambda: page.get_by_label("Seed", exact=True).fill("7"))
    assert body["params"] == {"noise": {"seed": 7}}  # only what changed travels
    page.wait_for_function("window.neurofield.state().params.noise.seed === 7")
    assert page.locator("#sel-bits-out").inner_text() == "-1 bit"
    params = get_session(live_server, session_id)["params"]
    assert params["noise"]["selection_bits"] == -1 and params["noise"]["seed"] == 7

    def walk() -> list:
        count = state(page)["planCount"]
        page.get_by_role("button", name="Plan & walk").click()
        page.wait_for_function(f"window.neurofield.state().planCount > {count}")
        return state(page)["plan"]["path"]

    first = walk()
    second = walk()
    assert first == second
    # A noisy walk (v_max = 2 LTA units) wanders: it is longer than the optimum here.
    expected = httpx.post(
        f"{live_server.url}/api/plan",
        json={
            "grid": {"rows": rows},
            "start": [8, 20],
            "goal": [8, 2],
            "noise": {"selection_bits": -1, "seed": 7},
        },
        timeout=30,
    ).json()
    assert first == expected["path"]

    # The same seed after a reload gives the same walk; another seed gives another one.
    page.reload()
    page.wait_for_function("document.body.dataset.ready === 'true'")
    assert page.get_by_label("Selection noise").is_checked()
    assert page.get_by_label("Seed", exact=True).input_value() == "7"
    assert walk() == first
    patch_body(lambda: page.get_by_label("Seed", exact=True).fill("8"))
    page.wait_for_function("window.neurofield.state().plan === null")
    assert walk() != first

    # Two quick edits (a seed still being typed, then a checkbox) both reach the server.
    page.get_by_label("Seed", exact=True).fill("9")
    page.get_by_label("Replan when stopped early").check()
    page.wait_for_function(
        "(() => { const p = window.neurofield.state().params;"
        " return p.replan && p.noise.seed === 9; })()"
    )
    page.wait_for_timeout(300)
    params = get_session(live_server, session_id)["params"]
    assert params["replan"] is True and params["noise"]["seed"] == 9
    assert page.get_by_label("Seed", exact=True).input_value() == "9"
    assert page.errors == []
    page.context.close()


def test_saved_map_loads_back_identical_after_reload(browser, live_server):
    session_id = make_session(live_server, blank_rows(24, 32), start=[2, 2], goal=[20, 28])
    page = open_page(browser, live_server, session_id=session_id)
    page.get_by_label("Brush size").fill("3")
    drag(page, (5, 5), (18, 12))
    drag(page, (3, 25), (12, 25))
    page.get_by_role("button", name="Erase brush").click()
    page.get_by_label("Brush size").fill("1")
    drag(page, (11, 8), (11, 9))
    settle(page)
    saved = state(page)["rows"]
    assert len(obstacles(saved)) > 40
    assert saved == get_session(live_server, session_id)["grid"]["rows"]

    page.get_by_label("Name").fill("walls-1")
    page.get_by_role("button", name="Save map").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#map-list option')].some(o => o.value === 'walls-1')"
    )
    stored = httpx.get(f"{live_server.url}/api/maps/walls-1", timeout=30).json()
    assert stored["grid"]["rows"] == saved
    assert (stored["start"], stored["goal"]) == ([2, 2], [20, 28])

    # Reload, wipe the map, then load the saved one back.
    page.reload()
    page.wait_for_function("document.body.dataset.ready === 'true'")
    assert state(page)["id"] == session_id
    page.get_by_role("button", name="Clear", exact=True).click()
    page.wait_for_function("window.neurofield.state().rows.every(r => !r.includes('#'))")
    page.get_by_label("Saved", exact=True).select_option("walls-1")
    page.get_by_role("button", name="Load map").click()
    page.wait_for_function(
        "rows => JSON.stringify(window.neurofield.state().rows) === JSON.stringify(rows)",
        arg=saved,
    )
    session = get_session(live_server, session_id)
    assert session["grid"]["rows"] == saved
    assert (session["start"], session["goal"]) == ([2, 2], [20, 28])
    assert page.errors == []
    page.context.close()


def test_bad_actions_show_a_message_and_break_nothing(browser, live_server):
    rows = blank_rows(12, 16)
    rows[5] = rows[5][:5] + "#" + rows[5][6:]
    session_id = make_session(live_server, rows)
    page = open_page(browser, live_server, session_id=session_id)

    # Plan with no start and no goal: a plain message, no request needed to fail loudly.
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("document.querySelector('#messages').innerText.includes('goal')")
    assert "goal" in messages(page).lower()

    # Start on an obstacle: the server refuses, the page says so and keeps no start.
    page.get_by_role("button", name="Place start").click()
    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        click_cell(page, 5, 5)
    assert info.value.status == 422
    page.wait_for_function(
        "document.querySelector('#messages').innerText.includes('is an obstacle')"
    )
    assert "Start: [5, 5] is an obstacle" in messages(page)
    assert state(page)["start"] is None
    assert get_session(live_server, session_id)["start"] is None

    # Plan with a start but no goal: the message names the goal.
    click_cell(page, 2, 2)
    page.wait_for_function("JSON.stringify(window.neurofield.state().start) === '[2,2]'")
    page.locator("#messages").evaluate("el => el.replaceChildren()")
    page.keyboard.press("p")
    page.wait_for_function("document.querySelector('#messages').innerText.length > 0")
    assert "goal" in messages(page).lower()
    assert state(page)["plan"] is None

    # Stepping without a goal: the server's reason, in the page's words.
    page.locator("#messages").evaluate("el => el.replaceChildren()")
    page.keyboard.press("s")
    page.wait_for_function("document.querySelector('#messages').innerText.includes('no goal')")
    assert "Goal: the session has no goal; set one first" in messages(page)
    assert "PATCH" not in messages(page)
    assert state(page)["tick"] == 0

    # Everything still works afterwards: place the goal, step with the keyboard, plan.
    page.get_by_role("button", name="Place goal").click()
    click_cell(page, 9, 13)
    page.wait_for_function("JSON.stringify(window.neurofield.state().goal) === '[9,13]'")
    page.locator("#map").focus()
    page.keyboard.press("s")
    page.wait_for_function("window.neurofield.state().tick === 1")
    page.keyboard.press(" ")
    page.wait_for_function("window.neurofield.state().playing")
    page.keyboard.press(" ")
    page.wait_for_function("!window.neurofield.state().playing")
    page.keyboard.press("p")
    page.wait_for_function("window.neurofield.state().plan !== null")
    plan = state(page)["plan"]
    assert plan["reached"] and plan["path"][0] == [2, 2] and plan["path"][-1] == [9, 13]
    assert plan["cost"] == 11  # chebyshev: max(|9 - 2|, |13 - 2|)

    # An unknown session id in the URL opens a fresh session instead of a broken page.
    page.goto(f"{live_server.url}/?session=no-such-session")
    page.wait_for_function("document.body.dataset.ready === 'true'")
    fresh = state(page)["id"]
    assert fresh != "no-such-session" and page.url.endswith(f"?session={fresh}")
    assert page.errors == []
    page.context.close()


def test_layout_at_two_sizes_keeps_state_on_resize(browser, live_server, artifacts_dir):
    page = open_page(browser, live_server, viewport=BIG)
    assert state(page)["rows"] is not None
    page.get_by_role("button", name="Paper demo").click()
    page.wait_for_function("window.neurofield.state().goal?.join() === '70,10'")
    page.get_by_role("button", name="Run to start").click()
    page.wait_for_function("window.neurofield.state().reachedTick !== null")
    page.wait_for_function("window.neurofield.state().ltaTick > 0")
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    page.wait_for_function("!window.neurofield.state().walking", timeout=20_000)  # arrived
    page.screenshot(path=artifacts_dir / "demo-1400x900.png")
    before = state(page)

    # A smaller window: same session, plan and tick; the fitted map is re-fitted.
    page.set_viewport_size(LAPTOP)
    canvas = page.locator("#map").bounding_box()
    fit = min((canvas["width"] - 32) / 100, (canvas["height"] - 32) / 100)
    page.wait_for_function(f"Math.abs(window.neurofield.state().view.scale - {fit}) < 1e-6")
    after = state(page)
    assert after["id"] == before["id"] and after["rows"] == before["rows"]
    assert after["plan"] == before["plan"] and after["tick"] == before["tick"]
    page.screenshot(path=artifacts_dir / "demo-1280x720.png")

    # Every toolbar control is on screen and the canvas keeps most of the window.
    for name in [
        "Wall brush",
        "Erase brush",
        "Play",
        "Step",
        "Reset",
        "Run to start",
        "Plan & walk",
        "Fit",
        "Help and shortcuts",
    ]:
        box = page.get_by_role("button", name=name, exact=True).bounding_box()
        assert box and box["x"] >= 0 and box["x"] + box["width"] <= LAPTOP["width"], name
        assert box["y"] + box["height"] <= LAPTOP["height"], name
    assert canvas["width"] >= 900 and canvas["height"] >= 580

    # Wheel zoom at the cursor; a zoomed view keeps its scale and centre cell on resize;
    # `f` fits again.
    cx, cy = canvas["x"] + canvas["width"] / 2, canvas["y"] + canvas["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -500)
    page.wait_for_function(f"window.neurofield.state().view.scale > {fit * 1.5}")
    zoomed = state(page)["view"]
    centre = page.evaluate(
        f"window.neurofield.renderer.cellAt({canvas['width'] / 2}, {canvas['height'] / 2})"
    )
    page.set_viewport_size({"width": 1300, "height": 760})
    canvas2 = page.locator("#map").bounding_box()
    # the renderer has taken the new size (its ResizeObserver ran): not a time, which a
    # busy machine outlasts
    page.wait_for_function(
        f"""(() => {{ const s = window.neurofield.renderer.size;
            return Math.abs(s.w - {canvas2["width"]}) < 0.01
                && Math.abs(s.h - {canvas2["height"]}) < 0.01; }})()"""
    )
    assert state(page)["view"]["scale"] == zoomed["scale"]
    assert centre == page.evaluate(
        f"window.neurofield.renderer.cellAt({canvas2['width'] / 2}, {canvas2['height'] / 2})"
    )
    page.set_viewport_size(LAPTOP)
    page.keyboard.press("f")
    page.wait_for_function(f"Math.abs(window.neurofield.state().view.scale - {fit}) < 1e-6")

    # Every control has an accessible name (a <label for>, aria-label or its own text).
    unnamed = page.evaluate(
        """() => [...document.querySelectorAll('input, select, textarea, button')]
            .filter(el => !(el.labels?.length || el.getAttribute('aria-label')
                            || (el.tagName === 'BUTTON' && el.textContent.trim())))
            .map(el => el.outerHTML)"""
    )
    assert unnamed == []

    # The 3-D view opens the viser scene on this session.
    with page.expect_popup() as popup:
        page.get_by_role("button", name="3-D view").click()
    assert popup.value.url == f"{live_server.viser_url}/?session={after['id']}"
    popup.value.close()

    # Help overlay by keyboard.
    page.keyboard.press("?")
    assert page.get_by_role("dialog").is_visible()
    page.screenshot(path=artifacts_dir / "help-1280x720.png")
    page.keyboard.press("Escape")
    assert not page.get_by_role("dialog").is_visible()
    assert page.errors == []
    page.context.close()


def test_import_png_then_export_png_round_trips_the_grid(browser, live_server, tmp_path):
    from PIL import Image

    blocked = {(1, 2), (2, 2), (3, 2), (4, 7), (5, 8), (6, 9), (0, 11)}
    image = Image.new("L", (12, 8), 255)  # width 12, height 8; black = obstacle
    for r, c in blocked:
        image.putpixel((c, r), 0)
    png = tmp_path / "little room.png"
    image.save(png)

    page = open_page(browser, live_server)
    page.get_by_label("Import").set_input_files(str(png))
    page.get_by_role("button", name="Import file").click()
    page.wait_for_function("document.body.dataset.size === '8x12'")
    assert page.get_by_label("Name").input_value() == "little-room"
    assert obstacles(state(page)["rows"]) == blocked
    assert obstacles(get_session(live_server, state(page)["id"])["grid"]["rows"]) == blocked

    # Paint one more obstacle, export: the PNG holds the painted grid.
    drag(page, (7, 0), (7, 1))
    settle(page)
    with page.expect_download() as info:
        page.get_by_role("button", name="Export PNG").click()
        # Export saves under the name first: the imported map is replaced only when asked.
        page.get_by_role("dialog").get_by_role("button", name="Replace").click()
    out = tmp_path / "export.png"
    info.value.save_as(out)
    exported = Image.open(out).convert("L")
    assert exported.size == (12, 8)
    dark = {(r, c) for r in range(8) for c in range(12) if exported.getpixel((c, r)) < 128}
    assert dark == blocked | {(7, 0), (7, 1)}
    assert page.errors == []
    page.context.close()


def test_metric_presets_and_kernel_editor_send_the_metric(browser, live_server):
    session_id = make_session(live_server, blank_rows(10, 10), start=[0, 0], goal=[9, 9])
    page = open_page(browser, live_server, session_id=session_id)

    def patch_body(action):
        # Wait for the answer, not just the request, so the server has applied it.
        with page.expect_response(lambda r: r.request.method == "PATCH") as info:
            action()
        return json.loads(info.value.request.post_data)

    body = patch_body(lambda: page.get_by_label("Metric").select_option("manhattan"))
    assert body["params"]["metric"] == "manhattan"
    assert page.get_by_label("Cost of moving up-left").input_value() == ""
    body = patch_body(lambda: page.get_by_label("Cost of moving up-left").fill("2.5"))
    assert body["params"]["metric"] == {"kernel": [[2.5, 1, None], [1, None, 1], [None, 1, None]]}
    assert page.get_by_label("Metric").input_value() == "custom"
    body = patch_body(lambda: page.get_by_label("Don't cut corners").check())
    assert body["params"]["corner_cutting"] is False
    body = patch_body(lambda: page.get_by_label("Inhibition A").fill("20"))
    assert body["params"]["inhibition"] == 20
    page.wait_for_function("window.neurofield.state().params.inhibition === 20")
    params = get_session(live_server, session_id)["params"]
    assert params["corner_cutting"] is False and params["inhibition"] == 20

    # Plan with the custom kernel: only down-right (cost 1 after this edit) moves diagonally.
    patch_body(lambda: page.get_by_label("Cost of moving down-right").fill("1"))
    page.wait_for_function("window.neurofield.state().params.metric?.kernel?.[2]?.[2] === 1")
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    plan = state(page)["plan"]
    expected = httpx.post(
        f"{live_server.url}/api/plan",
        json={
            "grid": {"rows": blank_rows(10, 10)},
            "start": [0, 0],
            "goal": [9, 9],
            "corner_cutting": False,
            "metric": {"kernel": [[2.5, 1, None], [1, None, 1], [None, 1, 1]]},
        },
        timeout=30,
    ).json()
    assert plan["cost"] == expected["cost"] == 9
    assert page.errors == []
    page.context.close()


def test_a_shared_link_shows_the_same_field_and_edits_to_every_viewer(browser, live_server):
    session_id = make_session(live_server, blank_rows(16, 20), start=[1, 1], goal=[14, 18])
    a = open_page(browser, live_server, session_id=session_id)
    b = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    same_rows = "rows => JSON.stringify(window.neurofield.state().rows) === JSON.stringify(rows)"

    drag(a, (4, 3), (4, 12))
    settle(a)
    b.wait_for_function(same_rows, arg=state(a)["rows"])
    assert obstacles(state(b)["rows"]) == {(4, c) for c in range(3, 13)}

    # Seeded random obstacles from one viewer: the same grid everywhere, start/goal kept free.
    a.get_by_label("Density").fill("0.3")
    a.get_by_label("Map seed").fill("5")
    wall_rows = state(a)["rows"]
    with a.expect_response(lambda r: r.url.endswith("/random")) as info:
        a.get_by_role("button", name="Random obstacles").click()
    assert info.value.status == 200
    rows = get_session(live_server, session_id)["grid"]["rows"]
    assert rows != wall_rows
    a.wait_for_function(same_rows, arg=rows)
    b.wait_for_function(same_rows, arg=rows)
    assert rows[1][1] == "." and rows[14][18] == "."
    assert 0.2 < len(obstacles(rows)) / (16 * 20) < 0.4

    # Stepping in one viewer moves the other's tick; the other's plan shows up too.
    a.locator("#map").focus()
    a.keyboard.press("s")
    b.wait_for_function("window.neurofield.state().tick === 1")
    b.get_by_role("button", name="Plan & walk").click()
    # Both pages get the plan asynchronously (b from its own response, a from the path event).
    a.wait_for_function("window.neurofield.state().plan !== null")
    b.wait_for_function("window.neurofield.state().plan !== null")
    assert state(a)["plan"]["path"] == state(b)["plan"]["path"]
    assert a.errors == [] and b.errors == []
    a.context.close()
    b.context.close()


@pytest.mark.parametrize("ticks", [1, 4, 7])
def test_sta_frames_decode_to_the_closed_form_wavefront(browser, live_server, ticks):
    # docs/design.md §1.3: after n ticks a cell is active iff rho < n and (n - 1 - rho) is even,
    # rho = hop (sup-norm) distance from the goal; 7 x 9 (63 cells) spans 8 frame bytes + 7 bits.
    height, width, goal = 7, 9, (3, 4)
    session_id = make_session(live_server, blank_rows(height, width), goal=list(goal))
    resp = httpx.post(f"{live_server.url}/api/sessions/{session_id}/step", json={"ticks": ticks})
    assert resp.status_code == 200
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function(f"window.neurofield.state().tick === {ticks}")
    expected = sorted(
        [r, c]
        for r in range(height)
        for c in range(width)
        if (rho := max(abs(r - goal[0]), abs(c - goal[1]))) < ticks and (ticks - 1 - rho) % 2 == 0
    )
    assert sorted(page.evaluate("window.neurofield.activeCells()")) == expected
    assert state(page)["activeCount"] == len(expected) == resp.json()["active_count"]
    page.context.close()


# Whether the cells composed so far equal a composition of everything again.
COMPOSED_AS_FULL = """() => {
  const r = window.neurofield.renderer;
  const shown = r.pixels.slice();
  r.compose();  // everything again
  return shown.every((v, k) => v === r.pixels[k]);
}"""


def test_the_page_rebuilds_delta_frames_into_the_closed_form_wavefront(browser, live_server):
    # The page opens its stream with ?frames=delta: after the first full frame, frames come
    # as STD1 deltas from the frame two ticks back; the cells must still be exact.
    height, width, goal = 120, 160, (60, 70)
    session_id = make_session(live_server, blank_rows(height, width), goal=list(goal))
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.state().frames >= 1")
    for ticks in range(1, 31):
        resp = httpx.post(f"{live_server.url}/api/sessions/{session_id}/step", json={})
        assert resp.status_code == 200
        page.wait_for_function(f"window.neurofield.state().tick === {ticks}")
        if ticks in (2, 9, 30):
            expected = sorted(
                [r, c]
                for r in range(height)
                for c in range(width)
                if (rho := max(abs(r - goal[0]), abs(c - goal[1]))) < ticks
                and (ticks - 1 - rho) % 2 == 0
            )
            page.wait_for_function(f"window.neurofield.activeCells().length === {len(expected)}")
            assert sorted(page.evaluate("window.neurofield.activeCells()")) == expected
            # the count of a delta frame comes from its changed words alone
            assert state(page)["activeCount"] == len(expected) == resp.json()["active_count"]
    seen = state(page)
    full = 12 + height * width // 8
    assert seen["frames"] >= 31 and seen["frameBytes"] < full + (seen["frames"] - 1) * full / 4
    assert page.errors == []
    page.context.close()


def test_a_paint_recomposes_only_the_painted_box_and_matches_a_full_composition(
    browser, live_server
):
    # Big maps: a stroke recomposes the painted cells' box (and the rows its frame changed),
    # never the whole map; the pixels must be those of a full composition all the same.
    # (Over 1 M cells the page shows no LTA heat map, whose every fetch recomposes it all.)
    height, width = 1030, 1030
    session_id = make_session(live_server, blank_rows(height, width), goal=[500, 500])
    resp = httpx.post(f"{live_server.url}/api/sessions/{session_id}/step", json={"ticks": 40})
    assert resp.status_code == 200
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.state().tick === 40")
    settle(page)
    page.wait_for_timeout(300)
    before = page.evaluate("({ ...window.neurofield.renderer.composed })")
    drag(page, (100, 100), (200, 300), steps=12)
    settle(page)
    page.wait_for_timeout(500)  # the server's edit event and frame are drawn too
    after = page.evaluate("({ ...window.neurofield.renderer.composed })")
    # 12 moves, each a box of a few cells (a full composition each used to be 12 maps; the
    # server's answer to the paint may recompose it once more)
    assert after["partial"] - before["partial"] >= 6
    assert after["full"] - before["full"] <= 1
    assert after["cells"] - before["cells"] < 1.5 * height * width
    assert page.evaluate(COMPOSED_AS_FULL), "the composed cells differ from a full composition"
    assert page.errors == []
    page.context.close()


# The canvas as drawn now against a full redraw: [pixels, pixels that differ, pixels that
# differ and are not the full redraw's pixel one to the left, right, above or below]. (Where a
# cell boundary falls within ~0.001 px of a pixel's centre, Skia's float32 sampling may put
# it one pixel over when the draw is clipped: that pixel then shows the neighbouring cell.)
CANVAS_VS_FULL_REDRAW = """async () => {
  const r = window.neurofield.renderer;
  const W = r.canvas.width;
  const H = r.canvas.height;
  const read = () => new Uint32Array(r.ctx.getImageData(0, 0, W, H).data.buffer);
  const shown = read();
  r.request();  // everything again
  await new Promise((done) => requestAnimationFrame(() => setTimeout(done, 0)));
  const full = read();
  let differ = 0;
  let unexplained = 0;
  for (let k = 0; k < full.length; k++) {
    if (shown[k] === full[k]) continue;
    differ++;
    const x = k % W;
    const y = (k - x) / W;
    const near = [[x - 1, y], [x + 1, y], [x, y - 1], [x, y + 1]].some(
      ([a, b]) => a >= 0 && a < W && b >= 0 && b < H && full[b * W + a] === shown[k]);
    if (!near) unexplained++;
  }
  return [full.length, differ, unexplained];
}"""


@pytest.mark.parametrize("wheel", [1, -4])
def test_a_stroke_redraws_only_its_part_of_the_canvas_and_matches_a_full_redraw(
    browser, live_server, wheel
):
    # Each paint move redraws the canvas over the painted cells only (a whole-canvas redraw
    # costs the browser's GPU a copy and composite of it per move); the server's echo of the
    # paint, its edit event and frame draw nothing again. What the canvas shows must be what
    # a full redraw shows, zoomed out (the map drawn from its half-size copies: the redrawn
    # part covers whole 2 x 2 blocks) and zoomed in.
    height, width = 1030, 1030
    rows = blank_rows(height, width)
    session_id = make_session(live_server, rows, start=[600, 600], goal=[500, 500])
    resp = httpx.post(f"{live_server.url}/api/sessions/{session_id}/step", json={"ticks": 30})
    assert resp.status_code == 200
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.state().tick === 30")
    scale = page.evaluate("window.neurofield.state().view.scale")  # ~0.57: all of it
    page.mouse.move(*cell_xy(page, 500, 500))  # zoom around the goal, with the wheel
    for _ in range(abs(wheel)):
        page.mouse.wheel(0, 400 if wheel > 0 else -400)
        page.wait_for_timeout(50)
    if wheel > 0:  # out: the map drawn from its half-size copies
        page.wait_for_function(f"window.neurofield.state().view.scale < {scale / 1.5}")
    else:  # in: some 4 pixels a cell
        page.wait_for_function(f"window.neurofield.state().view.scale > {scale * 5}")
    page.wait_for_timeout(300)
    assert page.evaluate("window.neurofield.renderer.surface.levels") == [1]
    before = page.evaluate("({ ...window.neurofield.renderer.draws })")
    # clear of the markers (a part of the canvas that touches one is redrawn whole)
    stroke = ((420, 440), (430, 560)) if wheel > 0 else ((480, 470), (490, 530))
    drag(page, *stroke, steps=10)
    settle(page)
    page.wait_for_timeout(600)  # the server's edit events and frames come in
    after = page.evaluate("({ ...window.neurofield.renderer.draws })")
    assert after["full"] - before["full"] <= 1  # the press (it may move a marker)
    assert after["partial"] - before["partial"] >= 5
    painted = obstacles(state(page)["rows"])
    assert len(painted) >= 30
    assert painted == obstacles(get_session(live_server, session_id)["grid"]["rows"])
    pixels, differ, unexplained = page.evaluate(CANVAS_VS_FULL_REDRAW)
    assert pixels > 500_000 and differ < pixels / 1000 and unexplained == 0
    # the echo of a click changes nothing: no draw at all
    idle = page.evaluate("({ ...window.neurofield.renderer.draws })")
    page.wait_for_timeout(400)
    assert page.evaluate("({ ...window.neurofield.renderer.draws })") == idle
    # a click focuses the map as a click does: no keyboard focus ring
    assert page.evaluate("document.activeElement.id") == "map"
    assert page.evaluate("document.getElementById('map').matches(':focus-visible')") is False
    assert page.errors == []
    page.context.close()


def test_a_playing_wave_recomposes_its_front_and_matches_a_full_composition(browser, live_server):
    # Every reached cell flips on every tick (period 2), but a frame differs from the one two
    # ticks back only at the wavefront: the page keeps one composed copy per tick parity.
    height, width = 1030, 1030
    session_id = make_session(live_server, blank_rows(height, width), goal=[515, 515])
    resp = httpx.post(f"{live_server.url}/api/sessions/{session_id}/step", json={"ticks": 200})
    assert resp.status_code == 200
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.state().tick === 200")
    page.wait_for_timeout(300)
    before = page.evaluate("({ ...window.neurofield.renderer.composed })")
    page.evaluate("() => window.neurofield.model.play(20)")
    page.wait_for_function("window.neurofield.state().tick >= 230", timeout=30_000)
    page.evaluate("() => window.neurofield.model.pause()")
    page.wait_for_timeout(500)
    after = page.evaluate("({ ...window.neurofield.renderer.composed })")
    tick = page.evaluate("window.neurofield.state().tick")
    # the other parity's first frame composes its copy once; after that each frame
    # recomposes the front's words (the reached square is 401 x 401 cells at tick 200)
    assert after["full"] - before["full"] <= 1
    assert after["cells"] - before["cells"] < height * width + (tick - 200) * 40 * 4 * 460
    assert page.evaluate(COMPOSED_AS_FULL), "the composed cells differ from a full composition"
    assert page.errors == []
    page.context.close()


def test_a_big_map_zoomed_out_draws_from_its_mips(browser, live_server):
    height, width = 1400, 2100
    session_id = make_session(live_server, blank_rows(height, width), goal=[700, 1000])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.renderer.surface?.levels.length === 2")
    # the map in tiles of 512 cells, each with its half and quarter copies (edge tiles short)
    sizes = page.evaluate(
        """() => window.neurofield.renderer.surface.tiles.map((t) =>
             [t.r0, t.c0, ...[t, ...t.mips].map((m) => [m.canvas.width, m.canvas.height])])"""
    )
    assert len(sizes) == 3 * 5
    assert sizes[0] == [0, 0, [512, 512], [256, 256], [128, 128]]
    assert sizes[-1] == [1024, 2048, [52, 376], [26, 188], [13, 94]]
    # a mip pixel is the cell at its top-left corner: a wall there shows in every level
    drag(page, (0, 0), (0, 3), steps=4)
    settle(page)
    page.wait_for_timeout(300)
    wall = page.evaluate(
        """() => window.neurofield.renderer.surface.tiles[0].mips.map((m) => Array.from(
             m.ctx.getImageData(0, 0, 1, 1).data.slice(0, 3)))"""
    )
    assert wall == [[91, 101, 120], [91, 101, 120]]  # COLORS.wall
    assert page.errors == []
    page.context.close()
