"""Plan & walk in the page: the wave first, then the walk, and the engine explained."""

from __future__ import annotations

import json

import httpx
import pytest

from tests.pagesupport import LAPTOP, blank_rows, get_session, make_session, open_page, state

pytestmark = pytest.mark.browser


def test_plan_and_walk_after_a_parameter_change_runs_the_wave_first(browser, live_server):
    rows = blank_rows(16, 24)
    for r in range(2, 14):
        rows[r] = rows[r][:12] + "#" + rows[r][13:]
    session_id = make_session(live_server, rows, start=[8, 20], goal=[8, 3])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        page.get_by_label("Inhibition A").fill("20")
    assert json.loads(info.value.request.post_data)["params"] == {"inhibition": 20}
    page.wait_for_function("window.neurofield.state().params.inhibition === 20")
    assert state(page)["tick"] == 0 and state(page)["reachedTick"] is None

    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    # Around the wall's end at row 1 (or 14): hops from (8, 3) to (8, 20), plus one tick.
    hops = max(abs(8 - 1), abs(12 - 3)) + max(abs(8 - 1), abs(20 - 12))
    s = state(page)
    assert s["reachedTick"] == hops + 1 and s["tick"] == hops + 1
    assert get_session(live_server, session_id)["reached_tick"] == hops + 1
    page.wait_for_function("window.neurofield.state().ltaTick > 0")  # the LTA is on the map
    plan = state(page)["plan"]
    # the page's plan climbs the wave the user watched (issue 24), at the tick it reached
    assert plan["reached"] and plan["engine"] == "field"
    assert len(plan["path"]) - 1 == hops
    assert page.locator("#stat-engine-why").inner_text() == plan["engine_reason"]
    assert plan["engine_reason"].startswith(f"field, tick {hops + 1}: the session's own wave")
    assert page.errors == []
    page.context.close()


def test_the_engine_line_says_the_sessions_own_field_planned(browser, live_server):
    session_id = make_session(
        live_server,
        blank_rows(10, 12),
        start=[1, 1],
        goal=[8, 10],
        params={"noise": {"sta_bits": 6, "seed": 1}},
    )
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    assert state(page)["plan"]["engine"] == "field"
    reason = state(page)["plan"]["engine_reason"]
    assert reason.startswith("field, tick ") and "(auto;" in reason
    assert page.locator("#stat-engine-why").inner_text() == reason
    page.get_by_label("Engine").select_option("field")
    page.wait_for_function("window.neurofield.state().plan === null")
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    reason = page.locator("#stat-engine-why").inner_text()
    assert reason.startswith("field, tick ") and "(engine 'field' was asked for;" in reason
    page.context.close()


def test_a_deleted_session_gives_the_page_a_fresh_one_and_says_so(browser, live_server):
    session_id = make_session(live_server, blank_rows(8, 10), start=[0, 0], goal=[7, 9])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    assert (
        httpx.delete(f"{live_server.url}/api/sessions/{session_id}", timeout=30).status_code == 204
    )
    page.wait_for_function(f"window.neurofield.state().id !== {session_id!r}")
    fresh = state(page)["id"]
    assert page.url.endswith(f"?session={fresh}")
    assert get_session(live_server, fresh)["id"] == fresh
    assert state(page)["plan"] is None
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m => m.innerText.includes("
        "'Started a new session: the one this page showed was deleted'))"
    )
    page.get_by_role("button", name="Step").click()  # the new session works
    page.wait_for_function("window.neurofield.state().tick === 1")
    assert page.errors == []
    page.context.close()
