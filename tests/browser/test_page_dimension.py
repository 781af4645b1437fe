"""The Field card follows the session's dimension: a 3-D session's inhibition slider holds
its default A = 2 * 3^3 = 54 and the period-2 bound reads A >= 3^3 - 1 + 2y = 28 (N = 3)."""

from __future__ import annotations

import httpx
import pytest

from neurofield import core
from tests.pagesupport import LAPTOP, blank_rows, make_session, open_page

pytestmark = pytest.mark.browser


def field_card(page) -> dict:
    return page.evaluate(
        """() => ({
          value: Number(document.getElementById('inhibition').value),
          max: Number(document.getElementById('inhibition').max),
          out: document.getElementById('inhibition-out').textContent,
          bound: document.getElementById('inhibition-bound').textContent,
        })"""
    )


def test_a_3d_session_shows_its_own_inhibition_and_bound(browser, live_server):
    r = httpx.post(f"{live_server.url}/api/sessions", json={"map": "building-3d"}, timeout=60)
    assert r.status_code == 201, r.text
    session = r.json()
    assert len(session["shape"]) == 3
    a = session["params"]["inhibition"]
    y = session["params"]["disturbance"]
    assert a == core.default_inhibition(3) == 54
    bound = core.inhibition_bound(3, y)
    page = open_page(browser, live_server, session_id=session["id"], viewport=LAPTOP)
    page.wait_for_function("document.getElementById('inhibition-out').textContent === '54'")
    card = field_card(page)
    assert card["value"] == 54 and card["max"] >= 54
    assert f"A ≥ {bound:g}" in card["bound"] and "N = 3" in card["bound"]
    assert "below" not in card["bound"]
    # dragging the slider under the 3-D bound warns with the 3-D bound
    page.locator("#inhibition").fill("20")
    text = page.locator("#inhibition-bound").inner_text()
    assert f"A ≥ {bound:g}" in text and "below it" in text
    page.context.close()


def test_a_2d_session_keeps_the_2d_range_and_bound(browser, live_server):
    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    sid = make_session(live_server, blank_rows(10, 12), start=[1, 1], goal=[8, 9])
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    card = field_card(page)
    assert card["max"] == config["ranges"]["inhibition"]["max"]
    assert card["value"] == config["defaults"]["inhibition"] == 18
    assert f"A ≥ {core.inhibition_bound(2, 1.0):g}" in card["bound"] and "N = 2" in card["bound"]
    page.context.close()
