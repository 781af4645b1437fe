"""The no-install demo (`neurofield export-demo`) in a real Chromium, opened from the file
system (file://, no server of any kind) and from a plain static HTTP server: the field it
computes in the browser equals neurofield.core's, tick for tick, and its robot walks
core's path."""

from __future__ import annotations

import subprocess
import sys
import time
import urllib.request

import numpy as np
import pytest
from neurofield.core import NeuralField, plan, random_map

from neurofield.cli import main
from tests.conftest import ROOT, free_port

pytestmark = pytest.mark.browser
VIEW = {"width": 1300, "height": 820}


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The folder `neurofield export-demo` writes."""
    out = tmp_path_factory.mktemp("demo")
    assert main(["export-demo", str(out), "--force"]) == 0
    return out


def open_demo(browser, url: str):
    context = browser.new_context(viewport=VIEW)
    page = context.new_page()
    page.errors = []
    page.on("pageerror", lambda exc: page.errors.append(str(exc)))
    page.on("console", lambda m: page.errors.append(m.text) if m.type == "error" else None)
    page.goto(url)
    page.wait_for_function("document.body.dataset.ready === 'true'", timeout=20_000)
    return page


def state(page) -> dict:
    return page.evaluate("window.neurofieldDemo.state()")


def frame(page) -> dict:
    return page.evaluate("window.neurofieldDemo.frame()")


def free_of(rows: list[str]) -> np.ndarray:
    return np.array([[ch != "#" for ch in line] for line in rows], dtype=bool)


def as_rows(free: np.ndarray) -> list[str]:
    return ["".join("." if v else "#" for v in line) for line in free]


def xy(page, r: int, c: int) -> tuple[float, float]:
    return tuple(page.evaluate("([r, c]) => window.neurofieldDemo.cellXY(r, c)", [r, c]))


def drag(page, a, b, steps: int = 12) -> None:
    page.mouse.move(*xy(page, *a))
    page.mouse.down()
    page.mouse.move(*xy(page, *b), steps=steps)
    page.mouse.up()


def step_frames(page, ticks: int) -> list[dict]:
    """Click Step `ticks` times, reading the field after each click."""
    return page.evaluate(
        """(ticks) => {
            const out = [];
            for (let t = 0; t < ticks; t++) {
                document.getElementById("btn-step").click();
                out.push(window.neurofieldDemo.frame());
            }
            return out;
        }""",
        ticks,
    )


def assert_frames_equal_core(frames, field: NeuralField, shape) -> None:
    for got in frames:
        field.step()
        assert got["tick"] == field.tick
        sta = np.array(got["sta"]).reshape(shape)
        lta = np.array(got["lta"]).reshape(shape)
        assert np.array_equal(sta, field.sta), f"STA differs at tick {field.tick}"
        assert np.array_equal(lta, field.lta), f"LTA differs at tick {field.tick}"


def test_painted_map_field_and_walk_equal_core_from_file_url(browser, exported, artifacts_dir):
    page = open_demo(browser, (exported / "index.html").as_uri())
    before = state(page)
    assert (before["rows"], before["cols"], before["tick"]) == (32, 48, 0)
    # real strokes: a wall down column 36 (rows 0-20), and the goal dragged to (28, 44)
    drag(page, (0, 36), (20, 36))
    goal = tuple(before["goal"])
    drag(page, goal, (28, 44))
    s = state(page)
    free = free_of(s["map"])
    assert not free[0:21, 36].any() and tuple(s["goal"]) == (28, 44)
    assert tuple(s["start"]) == tuple(before["start"]) and s["tick"] == 0
    assert (~free).sum() == (~free_of(before["map"])).sum() + 21

    start, goal = tuple(s["start"]), tuple(s["goal"])
    frames = step_frames(page, 30)
    assert_frames_equal_core(frames, NeuralField(free, goal), free.shape)

    page.get_by_role("button", name="Walk robot").click()
    page.wait_for_function("window.neurofieldDemo.state().walking === false")
    s = state(page)
    expected = plan(free, start, goal, engine="field")
    assert expected.reached and s["status"] == "reached the goal"
    assert [tuple(c) for c in s["path"]] == [tuple(c) for c in expected.path.tolist()]
    last = frame(page)
    assert last["tick"] == expected.ticks
    assert np.array_equal(np.array(last["lta"]).reshape(free.shape), expected.lta)
    assert page.locator("#stat-path").inner_text() == (
        f"{len(expected.path) - 1} steps, reached the goal"
    )
    page.screenshot(path=str(artifacts_dir / "demo.png"))
    assert page.errors == []


@pytest.mark.parametrize(
    ("seed", "inhibition", "corner_cutting"),
    [(3, 18, True), (4, 10, False), (5, 9, True)],
    ids=["default-A", "at-the-bound-no-corners", "below-the-bound"],
)
def test_random_maps_tick_for_tick_at_any_inhibition(
    browser, exported, seed, inhibition, corner_cutting
):
    """Below the period-2 bound (A = 9 < 10) the page runs the same literal Eq. 4-5 as core's
    reference implementation, wrong LTA and all."""
    free = random_map((14, 20), 0.25, seed=seed)
    free[1, 1] = True
    free[11:14, 17:20] = True  # the goal's whole Moore block: below the bound it stays on
    start, goal = (1, 1), (12, 18)
    page = open_demo(browser, (exported / "index.html").as_uri())
    page.evaluate(
        "(m) => window.neurofieldDemo.load(m)",
        {"rows": as_rows(free), "start": list(start), "goal": list(goal)},
    )
    page.locator("#inhibition").fill(str(inhibition))
    if not corner_cutting:
        page.get_by_label("Don't cut corners").check()
    s = state(page)
    assert (s["inhibition"], s["cornerCutting"], s["tick"]) == (
        inhibition,
        corner_cutting,
        0,
    )
    warned = page.locator("#bound").get_attribute("data-warn") == "true"
    field = NeuralField(free, goal, inhibition=inhibition, corner_cutting=corner_cutting)
    assert warned == bool(field.warnings)
    assert field.implementation == ("reference" if inhibition < 10 else "binary")
    assert_frames_equal_core(step_frames(page, 60), field, free.shape)
    ideal = NeuralField(free, goal, corner_cutting=corner_cutting)
    ideal.run(60)
    # below the bound the page shows the theorem failing, as core does; at and above, not
    assert np.array_equal(field.lta, ideal.lta) == (inhibition >= 10)
    assert page.errors == []


@pytest.fixture(scope="module")
def static_http():
    """`python -m http.server` on the package's own demo folder (its plain import map)."""
    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1"],
        cwd=ROOT / "static" / "demo",
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}"
    for _ in range(200):
        try:
            with urllib.request.urlopen(url + "/index.html", timeout=2):
                break
        except OSError:
            time.sleep(0.1)
    yield url
    process.terminate()
    process.wait(timeout=10)


def test_the_package_folder_runs_from_a_plain_static_server(browser, static_http):
    page = open_demo(browser, static_http + "/index.html")
    s = state(page)
    free = free_of(s["map"])
    start, goal = tuple(s["start"]), tuple(s["goal"])
    page.keyboard.press("w")
    page.wait_for_function("window.neurofieldDemo.state().walking === false")
    expected = plan(free, start, goal, engine="field")
    assert [tuple(c) for c in state(page)["path"]] == [tuple(c) for c in expected.path.tolist()]
    assert np.array_equal(np.array(frame(page)["lta"]).reshape(free.shape), expected.lta)
    assert page.errors == []
