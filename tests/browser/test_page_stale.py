"""What the page shows stays true as the field runs on and restarts: the LTA heat map keeps
its contrast at every tick, and the Stats card forgets a wave that is gone."""

from __future__ import annotations

import math

import httpx
import numpy as np
import pytest

from tests.pagesupport import LAPTOP, blank_rows, make_session, open_page, state

pytestmark = pytest.mark.browser

# The page's heat ramp (render/palette.js), read from the module the page itself loaded.
HEAT = "() => import('/static/js/render/palette.js').then((p) => Array.from(p.HEAT))"
PIXELS = """() => {
  const r = window.neurofield.renderer;
  r.compose();
  return Array.from(r.pixels);
}"""


def js_round(x: float) -> int:
    return math.floor(x + 0.5)


def expected_heat(lta: np.ndarray, heat: list[int]) -> list[int]:
    """Each reached cell's colour when the ramp spans the reached cells' LTA, lowest to
    highest (the page's heatIndex: 24 + 231 t, t in [0, 1])."""
    values = lta.astype(np.float32).astype(float).ravel()
    reached = values[values > 0]
    lo, hi = reached.min(), reached.max()
    inv = 1 / (hi - lo)
    return [heat[max(0, min(255, js_round(24 + (v - lo) * inv * 231)))] for v in values]


def test_the_lta_heat_map_spans_the_whole_ramp_however_long_the_field_ran(browser, live_server):
    # The LTA grows by one every other tick on every reached cell: scaled from 0 to its
    # maximum, a field that ran 430 ticks on a 12 x 40 map showed every cell in the top
    # tenth of the ramp (near-uniform). Scaled to the reached cells' range, the farthest
    # cell is the ramp's dark end and the goal its light end at every tick.
    height, width, goal = 12, 40, [6, 2]
    sid = make_session(live_server, blank_rows(height, width), start=[6, 38], goal=goal)
    for ticks in (30, 400):
        r = httpx.post(
            f"{live_server.url}/api/sessions/{sid}/step", json={"ticks": ticks}, timeout=60
        )
        assert r.status_code == 200, r.text
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.select_option("#view-mode", "lta")
    page.wait_for_function("window.neurofield.state().ltaTick === 430", timeout=20_000)
    body = httpx.get(f"{live_server.url}/api/sessions/{sid}/lta", timeout=30).json()
    assert body["tick"] == 430
    lta = np.array(body["lta"], dtype=float)
    assert (lta > 0).all() and lta.max() - lta.min() >= 10  # every cell reached, far apart
    heat = page.evaluate(HEAT)
    pixels = page.evaluate(PIXELS)
    far = int(np.argmin(lta))
    assert pixels[far] == heat[24] and pixels[goal[0] * width + goal[1]] == heat[255]
    assert pixels == expected_heat(lta, heat)
    assert page.errors == []
    page.context.close()


def test_the_lta_heat_map_of_a_young_wave_spans_the_cells_it_reached(browser, live_server):
    # Cells the wave has not reached (LTA 0) are drawn apart; the ramp spans the others.
    height, width, goal = 12, 40, [6, 2]
    sid = make_session(live_server, blank_rows(height, width), start=[6, 38], goal=goal)
    r = httpx.post(f"{live_server.url}/api/sessions/{sid}/step", json={"ticks": 21}, timeout=60)
    assert r.status_code == 200, r.text
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.select_option("#view-mode", "lta")
    page.wait_for_function("window.neurofield.state().ltaTick === 21", timeout=20_000)
    lta = np.array(httpx.get(f"{live_server.url}/api/sessions/{sid}/lta", timeout=30).json()["lta"])
    assert (lta == 0).any() and (lta > 0).any()
    heat = page.evaluate(HEAT)
    pixels = page.evaluate(PIXELS)
    want = expected_heat(lta, heat)
    reached = (lta.ravel() > 0).nonzero()[0]
    assert [pixels[k] for k in reached] == [want[k] for k in reached]
    assert {pixels[k] for k in (lta.ravel() == 0).nonzero()[0]}.isdisjoint(heat)
    page.context.close()


def start_stat(page) -> str:
    return page.locator("#stat-start-active").inner_text()


@pytest.mark.parametrize("button", ["Inflate", "Flat ground"])
def test_the_stats_forget_the_wave_when_a_cost_change_restarts_the_field(
    browser, live_server, button
):
    # Inhibition below the period-2 bound runs the numpy reference, which cannot follow an
    # edit: a new cost layer restarts the field at tick 0 (a "reset" event). The Stats card
    # must then say the wave has not reached the start, as the server does.
    rows = blank_rows(12, 20)
    rows[6] = "....##########......"
    params = {"inhibition": 8}
    sid = make_session(live_server, rows, start=[2, 2], goal=[10, 17], params=params)
    if button == "Flat ground":  # a cost layer to clear
        r = httpx.post(
            f"{live_server.url}/api/sessions/{sid}/inflate",
            json={"inflation_radius": 2},
            timeout=30,
        )
        assert r.status_code == 200, r.text
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Run to start").click()
    page.wait_for_function("window.neurofield.state().reachedTick !== null", timeout=20_000)
    reached = state(page)["reachedTick"]
    assert start_stat(page) == f"yes, tick {reached}"
    page.get_by_role("button", name=button).click()
    if button == "Inflate":  # the layer is new: nothing of the user's to replace, no question
        page.wait_for_function("window.neurofield.state().cost !== null")
    page.wait_for_function("window.neurofield.state().tick === 0", timeout=20_000)
    session = httpx.get(f"{live_server.url}/api/sessions/{sid}", timeout=30).json()
    assert session["tick"] == 0 and session["reached_tick"] is None
    page.wait_for_function("document.getElementById('stat-start-active').textContent === 'not yet'")
    assert page.locator("#stat-tick").inner_text() == "0"
    assert page.errors == []
    page.context.close()


@pytest.mark.parametrize("button", ["Inflate", "Flat ground"])
def test_the_stats_forget_the_wave_when_the_field_follows_a_cost_change_in_place(
    browser, live_server, button
):
    # The compiled field follows a new cost layer in place: the tick goes on, the cells the
    # layer changed start again. The wave that reached the start was the old map's, so the
    # Stats card says "not yet" until the field is the new map's and its start fires; then
    # it shows the server's new tick (issue 24, defect 6).
    rows = blank_rows(12, 20)
    rows[6] = "....##########......"
    sid = make_session(live_server, rows, start=[2, 2], goal=[10, 17])
    url = f"{live_server.url}/api/sessions/{sid}"
    if button == "Flat ground":  # a cost layer to clear
        r = httpx.post(f"{url}/inflate", json={"inflation_radius": 2}, timeout=30)
        assert r.status_code == 200, r.text
    page = open_page(browser, live_server, session_id=sid, viewport=LAPTOP)
    page.get_by_role("button", name="Run to start").click()
    page.wait_for_function("window.neurofield.state().reachedTick !== null", timeout=20_000)
    first = state(page)["reachedTick"]
    assert start_stat(page) == f"yes, tick {first}"
    page.get_by_role("button", name=button).click()
    want_cost = "!== null" if button == "Inflate" else "=== null"
    page.wait_for_function(f"window.neurofield.state().cost {want_cost}", timeout=20_000)
    session = httpx.get(url, timeout=30).json()
    assert session["tick"] == first  # followed in place: the tick went on, no restart
    assert session["settled"] is False and session["reached_tick"] is None
    page.wait_for_function("document.getElementById('stat-start-active').textContent === 'not yet'")
    page.get_by_role("button", name="Run to start").click()
    page.wait_for_function("window.neurofield.state().reachedTick !== null", timeout=20_000)
    session = httpx.get(url, timeout=30).json()
    assert session["settled"] is True and session["reached_tick"] > first
    assert start_stat(page) == f"yes, tick {session['reached_tick']}"
    assert page.errors == []
    page.context.close()
