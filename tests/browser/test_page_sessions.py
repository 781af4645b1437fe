"""The page's sessions: a visitor's own session is reopened on their next visit instead of a
new one each time, and the Sessions card lists every session to open or delete."""

from __future__ import annotations

import httpx
import pytest

from tests.pagesupport import BIG, blank_rows, make_session, messages, open_page, state

pytestmark = pytest.mark.browser


def session_ids(server) -> list[str]:
    r = httpx.get(f"{server.url}/api/sessions", timeout=30)
    assert r.status_code == 200, r.text
    return [s["id"] for s in r.json()]


def visit(context, server, query=""):
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.goto(f"{server.url}/{query}")
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    return page


def test_a_second_visit_reopens_the_visitors_own_session(browser, live_server):
    context = browser.new_context(viewport=BIG)
    first = visit(context, live_server)
    mine = state(first)["id"]
    before = session_ids(live_server)
    assert mine in before
    first.close()
    again = visit(context, live_server)  # `/` again, no ?session=
    assert state(again)["id"] == mine
    assert again.url.endswith(f"?session={mine}")
    assert session_ids(live_server) == before  # no new session
    # another visitor (another browser profile) gets a session of their own
    other_context = browser.new_context(viewport=BIG)
    other = visit(other_context, live_server)
    assert state(other)["id"] != mine
    other_context.close()
    # a remembered session that is gone: a new one, remembered in its place
    assert httpx.delete(f"{live_server.url}/api/sessions/{mine}", timeout=30).status_code in (
        200,
        204,
    )
    again.close()
    third = visit(context, live_server)
    fresh = state(third)["id"]
    assert fresh != mine and fresh in session_ids(live_server)
    third.close()
    assert state(visit(context, live_server))["id"] == fresh
    context.close()


def test_the_sessions_card_opens_and_deletes_sessions(browser, live_server):
    a = make_session(live_server, blank_rows(8, 9), start=[1, 1], goal=[6, 7])
    b = make_session(live_server, blank_rows(10, 12), start=[2, 2], goal=[8, 9])
    page = open_page(browser, live_server, session_id=a)
    page.locator("#sessions-card summary").click()  # the card opens (closed at first)
    listed = page.locator("#session-list option")
    page.wait_for_function(
        "ids => ids.every((id) => [...document.querySelectorAll('#session-list option')]"
        ".some((o) => o.value === id))",
        arg=[a, b],
    )
    assert page.locator("#session-list").input_value() == a  # the one shown
    text = listed.filter(has_text=b).inner_text()
    assert "10 × 12" in text
    # open b; a refresh in between (the card's, a session attached) keeps the visitor's choice
    page.select_option("#session-list", b)
    drawn = page.locator("#session-list").get_attribute("data-drawn")
    page.locator("#btn-session-refresh").click()
    page.wait_for_function(
        "n => document.getElementById('session-list').dataset.drawn !== n", arg=drawn
    )
    assert page.locator("#session-list").input_value() == b
    page.get_by_role("button", name="Open session").click()
    page.wait_for_function(f"window.neurofield.state().id === '{b}'")
    assert page.url.endswith(f"?session={b}")
    assert state(page)["rows"] == blank_rows(10, 12)
    # delete a (asks first; Cancel keeps it)
    page.select_option("#session-list", a)
    page.get_by_role("button", name="Delete session").click()
    page.locator("#confirm").wait_for(state="visible")
    assert a in page.locator("#confirm-text").inner_text()
    page.locator("#confirm-cancel").click()
    assert a in session_ids(live_server)
    page.get_by_role("button", name="Delete session").click()
    page.locator("#confirm").wait_for(state="visible")
    page.locator("#confirm-ok").click()
    page.wait_for_function(
        f"![...document.querySelectorAll('#session-list option')].some((o) => o.value === '{a}')"
    )
    assert a not in session_ids(live_server)
    assert f"deleted session {a}".lower() in messages(page).lower()
    assert state(page)["id"] == b  # still showing b
    assert page.errors == []
    page.context.close()
