"""The page takes every list, default and range from GET /api/config, shows the
inhibition bound next to its slider and the server's warnings."""

from __future__ import annotations

import json

import httpx
import numpy as np
import pytest

from tests.pagesupport import LAPTOP, blank_rows, get_session, make_session, open_page

pytestmark = pytest.mark.browser


def options(page, select_id: str) -> list[str]:
    return page.evaluate(f"[...document.getElementById('{select_id}').options].map(o => o.value)")


def test_lists_and_ranges_come_from_the_servers_config(browser, live_server):
    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    page = open_page(browser, live_server, viewport=LAPTOP)
    assert options(page, "metric") == [*config["metrics"], "custom"]
    assert options(page, "engine") == config["engines"]
    assert options(page, "selection") == config["selections"]
    assert options(page, "lta-model") == config["lta_noise_models"]
    assert "state_positive" in options(page, "lta-model")
    for slider, key in (
        ("sel-bits", "selection_bits"),
        ("lta-bits", "lta_bits"),
        ("sta-bits", "sta_bits"),
        ("inhibition", "inhibition"),
        ("fps", "fps"),
    ):
        served = config["ranges"][key]
        shown = page.evaluate(
            f"(() => {{ const e = document.getElementById('{slider}');"
            " return {min: Number(e.min), max: Number(e.max), step: e.step}; })()"
        )
        assert (shown["min"], shown["max"]) == (served["min"], served["max"]), key
        if "step" in served:
            assert float(shown["step"]) == served["step"], key
        if "initial" in served:
            assert float(page.locator(f"#{slider}").input_value()) == served["initial"], key
    assert page.evaluate("window.neurofield.model.params.noise") == config["defaults"]["noise"]
    page.context.close()


def test_the_state_positive_lta_noise_model_is_offered_and_sent(browser, live_server):
    session_id = make_session(live_server, blank_rows(10, 12), start=[1, 1], goal=[8, 10])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    with page.expect_response(lambda r: r.request.method == "PATCH") as info:
        page.get_by_label("LTA noise model").select_option("state_positive")
    assert json.loads(info.value.request.post_data)["params"] == {
        "noise": {"lta_model": "state_positive"}
    }
    with page.expect_response(lambda r: r.request.method == "PATCH"):
        page.get_by_label("LTA noise", exact=True).check()
    params = get_session(live_server, session_id)["params"]
    assert params["noise"]["lta_model"] == "state_positive" and params["noise"]["lta_bits"] == 4
    page.get_by_role("button", name="Plan & walk").click()
    page.wait_for_function("window.neurofield.state().plan !== null")
    assert page.evaluate("window.neurofield.state().plan.engine") == "field"
    # the session's own noisy field planned (issue 24): its reason says so
    assert page.locator("#stat-engine-why").inner_text().startswith("field, tick ")
    assert page.errors == []
    page.context.close()


def test_the_inhibition_bound_shows_by_its_slider_and_warnings_show_below_it(browser, live_server):
    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    bound = config["inhibition_bound"]["value"]
    session_id = make_session(live_server, blank_rows(10, 12), start=[1, 1], goal=[8, 10])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    hint = page.locator("#inhibition-bound")
    assert hint.inner_text().startswith(f"period-2 bound: A ≥ {bound:g} (A >= 3^N - 1 + 2y")
    assert "warn" not in (hint.get_attribute("class") or "")
    assert page.locator("#stat-warnings").is_hidden()

    with page.expect_response(lambda r: r.request.method == "PATCH"):
        page.get_by_label("Inhibition A").fill(str(bound - 1))
    assert "warn" in hint.get_attribute("class")
    assert "below it" in hint.inner_text()
    warnings = get_session(live_server, session_id)["warnings"]
    assert warnings and "inhibition" in warnings[0]
    page.wait_for_function("!document.getElementById('stat-warnings').hidden")
    assert page.locator("#stat-warnings li").all_inner_texts() == warnings

    with page.expect_response(lambda r: r.request.method == "PATCH"):
        page.get_by_label("Inhibition A").fill(str(bound + 2))
    assert "warn" not in hint.get_attribute("class")
    page.wait_for_function("document.getElementById('stat-warnings').hidden")
    assert get_session(live_server, session_id)["warnings"] == []
    assert page.errors == []
    page.context.close()


def test_the_kernel_editors_preset_costs_are_cores_kernels(browser, live_server):
    import math

    from neurofield import core

    config = httpx.get(f"{live_server.url}/api/config", timeout=30).json()
    assert sorted(config["kernels"]) == sorted(config["metrics"])  # one for every preset
    page = open_page(browser, live_server, viewport=LAPTOP)
    fields = (
        "[...Array(9).keys()].map(i => document.getElementById("
        "`kernel-${Math.floor(i / 3)}-${i % 3}`).value)"
    )
    for name in config["metrics"]:
        expected = core.metric_kernel(name)
        want = [
            "" if (r, c) == (1, 1) or not math.isfinite(v) else str(round(float(v), 4)).rstrip("0")
            for (r, c), v in np.ndenumerate(expected)
        ]
        want = [w.rstrip(".") for w in want]
        page.select_option("#metric", name)
        # the answer to the previous choice's PATCH may show that one for a moment
        page.wait_for_function(
            f"JSON.stringify({fields}) === {json.dumps(json.dumps(want, separators=(',', ':')))}",
            timeout=10_000,
        )
        shown = page.evaluate(fields)
        for i, text in enumerate(shown):
            r, c = divmod(i, 3)
            value = expected[r, c]
            if (r, c) == (1, 1) or not math.isfinite(value):
                assert text == "", (name, r, c, text)
            else:
                assert float(text) == pytest.approx(value, abs=1e-4), (name, r, c, text)
    page.context.close()


def test_quick_metric_choices_reach_the_server_in_order_and_the_last_one_stays(
    browser, live_server
):
    session_id = make_session(live_server, blank_rows(512, 512), start=[0, 0], goal=[511, 511])
    page = open_page(browser, live_server, session_id=session_id, viewport=LAPTOP)
    # record every value the metric select shows, each animation frame
    page.evaluate(
        "window.__metrics = [];"
        "(function look() { window.__metrics.push(document.getElementById('metric').value);"
        " requestAnimationFrame(look); })();"
    )
    choices = ["octile", "manhattan", "euclidean", "octile", "manhattan"]
    page.evaluate(
        "(choices) => { const s = document.getElementById('metric');"
        " for (const c of choices) { s.value = c; s.dispatchEvent(new Event('change')); } }",
        choices,
    )
    page.wait_for_function(
        f"fetch('/api/sessions/{session_id}').then(r => r.json())"
        ".then(s => s.params.metric === 'manhattan')",
        timeout=20_000,
    )
    page.wait_for_function("window.neurofield.state().pendingPatches === 0", timeout=20_000)
    page.wait_for_timeout(300)  # and its events have come in
    seen = page.evaluate("window.__metrics")
    assert "manhattan" in seen, sorted(set(seen))
    after = seen[seen.index("manhattan") :]
    # once the last choice shows, no older choice's answer shows over it
    assert set(after) == {"manhattan"}, after
    assert get_session(live_server, session_id)["params"]["metric"] == "manhattan"
    page.context.close()
