"""The page's map library: built-in maps are read-only, replacing a saved map asks first."""

from __future__ import annotations

import httpx
import pytest
from PIL import Image

from tests.pagesupport import LAPTOP, blank_rows, drag, make_session, open_page, settle, state

pytestmark = pytest.mark.browser


def put_map(server, name: str, rows: list[str]) -> None:
    r = httpx.put(f"{server.url}/api/maps/{name}", json={"grid": {"rows": rows}}, timeout=30)
    assert r.status_code == 200, r.text


def stored_rows(server, name: str) -> list[str]:
    r = httpx.get(f"{server.url}/api/maps/{name}", timeout=30)
    assert r.status_code == 200, r.text
    return r.json()["grid"]["rows"]


def test_save_over_a_saved_map_asks_first_and_cancel_keeps_it(browser, live_server):
    old = blank_rows(6, 8)
    old[2] = "########"
    put_map(live_server, "room-save", old)
    session_id = make_session(live_server, blank_rows(10, 12), start=[0, 0], goal=[9, 11])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    drag(page, (4, 2), (4, 8))
    settle(page)
    page.get_by_label("Name").fill("room-save")
    puts: list[str] = []
    page.on("request", lambda r: puts.append(r.url) if r.method == "PUT" else None)

    page.get_by_role("button", name="Save map").click()
    dialog = page.get_by_role("dialog")
    dialog.wait_for()
    assert 'A map named "room-save" is already in the library' in dialog.inner_text()
    dialog.get_by_role("button", name="Cancel").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        " m.innerText.includes('Kept the saved \"room-save\"'))"
    )
    assert stored_rows(live_server, "room-save") == old and puts == []

    page.get_by_role("button", name="Save map").click()
    dialog.get_by_role("button", name="Replace").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        " m.innerText.includes('Saved \"room-save\"'))"
    )
    assert stored_rows(live_server, "room-save") == state(page)["rows"]
    assert len(puts) == 1
    assert page.errors == []
    page.context.close()


def test_import_onto_a_saved_map_asks_first_then_sends_overwrite(browser, live_server, tmp_path):
    old = blank_rows(6, 8)
    put_map(live_server, "room-import", old)
    image = Image.new("L", (5, 4), 255)
    image.putpixel((2, 1), 0)
    png = tmp_path / "room.png"
    image.save(png)
    refused = httpx.post(
        f"{live_server.url}/api/maps/room-import/import",
        files={"files": ("room.png", png.read_bytes(), "image/png")},
        timeout=30,
    )
    assert refused.status_code == 409 and "overwrite=true" in refused.json()["detail"]
    page = open_page(browser, live_server, viewport=LAPTOP)
    page.get_by_label("Import").set_input_files(str(png))
    page.get_by_label("Name").fill("room-import")
    imports: list = []
    page.on("request", lambda r: imports.append(r) if r.url.endswith("/import") else None)

    page.get_by_role("button", name="Import file").click()
    dialog = page.get_by_role("dialog")
    dialog.get_by_role("button", name="Cancel").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        " m.innerText.includes('nothing was imported'))"
    )
    assert stored_rows(live_server, "room-import") == old and imports == []

    with page.expect_response(lambda r: r.url.endswith("/import")) as info:
        page.get_by_role("button", name="Import file").click()
        dialog.get_by_role("button", name="Replace").click()
    # The server refuses an import onto a saved map without overwrite=true (409, above):
    # this one went through, so the page sent it.
    assert info.value.status == 201
    assert stored_rows(live_server, "room-import") == [".....", "..#..", ".....", "....."]
    page.wait_for_function("document.body.dataset.size === '4x5'")
    assert page.errors == []
    page.context.close()


def test_builtin_maps_are_read_only_in_the_page(browser, live_server):
    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    builtin = "paper-demo"  # a 2-D built-in the page loads as rows
    assert builtin in config["builtin_maps"]
    before = stored_rows(live_server, builtin)
    page = open_page(browser, live_server, viewport=LAPTOP)
    page.wait_for_function("document.querySelector('#map-list').options.length > 0")
    label = page.locator(f"#map-list option[value='{builtin}']").inner_text()
    assert label == f"{builtin} (built-in)"

    page.get_by_label("Name").fill("")
    page.get_by_label("Saved", exact=True).select_option(builtin)
    assert page.get_by_label("Name").input_value() == ""  # its name is not offered for saving
    delete = page.get_by_role("button", name="Delete the selected map")
    assert delete.is_disabled()
    assert "read-only" in delete.get_attribute("title")

    writes: list[str] = []
    page.on("request", lambda r: writes.append(r.method) if r.method in ("PUT", "POST") else None)
    page.get_by_label("Name").fill(builtin)
    page.get_by_role("button", name="Save map").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        f" m.innerText.includes('\"{builtin}\" is a built-in map and read-only'))"
    )
    assert "PUT" not in writes
    assert stored_rows(live_server, builtin) == before

    page.get_by_role("button", name="Load map").click()  # loading it still works
    page.wait_for_function(
        "rows => JSON.stringify(window.neurofield.state().rows) === JSON.stringify(rows)",
        arg=before,
    )
    assert page.errors == []
    page.context.close()


def test_save_and_load_keep_the_cost_layer_and_every_goal(browser, live_server):
    rows = blank_rows(6, 8)
    cost = [[1] * 8 for _ in range(6)]
    cost[2][3] = cost[3][3] = 9
    body = {
        "grid": {"rows": rows},
        "start": [0, 0],
        "goal": [[5, 7], [0, 7]],
        "cost": cost,
    }
    r = httpx.post(f"{live_server.url}/api/sessions", json=body, timeout=30)
    assert r.status_code == 201, r.text
    session_id = r.json()["id"]
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    page.wait_for_function("window.neurofield.state().cost !== null")
    page.get_by_label("Name").fill("costed-room")
    page.get_by_role("button", name="Save map").click()
    page.wait_for_function(
        "[...document.querySelectorAll('#messages .message')].some(m =>"
        " m.innerText.includes('Saved \"costed-room\"'))"
    )
    stored = httpx.get(f"{live_server.url}/api/maps/costed-room", timeout=30).json()
    assert stored["goals"] == [[5, 7], [0, 7]] and stored["start"] == [0, 0]
    assert stored["cost"]["shape"] == [6, 8]

    # the session loses both (through the API); loading the map brings them back
    patch = {"cost": None, "goal": [3, 0]}
    r = httpx.patch(f"{live_server.url}/api/sessions/{session_id}", json=patch, timeout=30)
    assert r.status_code == 200, r.text
    page.wait_for_function("window.neurofield.state().cost === null")
    page.select_option("#map-list", "costed-room")
    page.get_by_role("button", name="Load map").click()
    page.wait_for_function("window.neurofield.state().cost !== null")
    got = state(page)
    assert got["goals"] == [[5, 7], [0, 7]]
    flat = [v for row in cost for v in row]
    assert got["cost"] == flat
    session = httpx.get(f"{live_server.url}/api/sessions/{session_id}", timeout=30).json()
    assert session["has_cost"] and session["goals"] == [[5, 7], [0, 7]]
    assert page.errors == []
    page.context.close()
