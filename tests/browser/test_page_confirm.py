"""Whatever replaces the user's work asks first, in the page, and says what it did: Paper
demo over painted walls, Inflate over painted costs."""

from __future__ import annotations

import httpx
import numpy as np
import pytest

from tests.pagesupport import (
    LAPTOP,
    blank_rows,
    drag,
    get_session,
    make_session,
    obstacles,
    open_page,
    settle,
    state,
)

pytestmark = pytest.mark.browser


def wait_message(page, word: str) -> None:
    """Wait until a message in the page says `word` (the page answers the dialog async)."""
    page.wait_for_function(
        "w => document.getElementById('messages').innerText.toLowerCase().includes(w)", arg=word
    )


def test_paper_demo_asks_before_it_replaces_painted_walls(browser, live_server):
    sid = make_session(live_server, blank_rows(20, 30), start=[1, 1], goal=[18, 28])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Wall brush").click()
    drag(page, (2, 10), (15, 10))
    settle(page)
    wall = {(r, 10) for r in range(2, 16)}
    assert obstacles(get_session(live_server, sid)["grid"]["rows"]) == wall
    page.get_by_role("button", name="Paper demo").click()
    dialog = page.locator("#confirm")
    dialog.wait_for(state="visible")
    assert "14 walls" in page.locator("#confirm-text").inner_text()
    page.locator("#confirm-cancel").click()
    assert not dialog.is_visible()
    assert obstacles(get_session(live_server, sid)["grid"]["rows"]) == wall  # kept
    wait_message(page, "kept")
    page.get_by_role("button", name="Paper demo").click()
    dialog.wait_for(state="visible")
    page.locator("#confirm-ok").click()
    page.wait_for_function("window.neurofield.state().rows?.length === 100")
    demo = httpx.get(f"{live_server.url}/api/maps/paper-demo", timeout=30).json()
    assert get_session(live_server, sid)["grid"]["rows"] == demo["grid"]["rows"]
    wait_message(page, "replaced")
    # the demo itself, unchanged: nothing of the user's to lose, no question
    page.get_by_role("button", name="Paper demo").click()
    page.wait_for_timeout(300)
    assert not dialog.is_visible()
    assert page.errors == []
    page.context.close()


def test_inflate_asks_before_it_replaces_painted_costs(browser, live_server):
    rows = blank_rows(16, 24)
    rows[8] = "." * 6 + "#" * 12 + "." * 6
    sid = make_session(live_server, rows, start=[2, 2], goal=[14, 21])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Cost brush").click()
    page.get_by_label("Brush cost").fill("9")
    drag(page, (3, 5), (3, 9), steps=6)
    settle(page)
    page.wait_for_function("window.neurofield.state().cost !== null")
    painted = np.array(state(page)["cost"]).reshape(16, 24)
    assert (painted[3, 5:10] == 9).all()
    page.get_by_role("button", name="Inflate").click()
    page.locator("#confirm").wait_for(state="visible")
    assert "5 cells" in page.locator("#confirm-text").inner_text()
    page.locator("#confirm-cancel").click()
    assert state(page)["cost"] == painted.ravel().tolist()
    wait_message(page, "kept")
    page.get_by_role("button", name="Inflate").click()
    page.locator("#confirm").wait_for(state="visible")
    page.locator("#confirm-ok").click()
    page.wait_for_function("window.neurofield.state().cost?.[3 * 24 + 5] !== 9")
    wait_message(page, "replaced")
    assert page.errors == []
    page.context.close()


def test_inflate_over_plain_ground_asks_nothing(browser, live_server):
    rows = blank_rows(16, 24)
    rows[8] = "." * 6 + "#" * 12 + "." * 6
    sid = make_session(live_server, rows, start=[2, 2], goal=[14, 21])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Inflate").click()
    page.wait_for_function("window.neurofield.state().cost !== null")
    assert not page.locator("#confirm").is_visible()
    assert get_session(live_server, sid)["has_cost"]
    page.context.close()
