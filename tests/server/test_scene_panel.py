"""The scene's panel over viser's websocket: lists, defaults and ranges from the app's
configuration (what GET /api/config serves), the inhibition bound and the server's
warnings, which engine planned and why, and a new tab showing the plan already made."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.server.config import public_config
from neurofield.server.settings import Settings

from neurofield import core
from tests.scenesupport import paper_session, running_scene, wait_until


@pytest.fixture
def scene():
    """An in-process session manager and scene on a free port (tests.scenesupport)."""
    with running_scene() as rig:
        yield rig


def test_the_panels_lists_and_ranges_are_the_apps_config(scene):
    manager, handle, connect = scene
    config = public_config(Settings(), viser_port=handle.port)
    session = paper_session(manager)
    client, _ = connect(session.id)
    assert tuple(client.gui_by_label("metric")["props"]["options"]) == tuple(config["metrics"])
    models = client.gui_by_label("LTA noise model")["props"]["options"]
    assert tuple(models) == tuple(config["lta_noise_models"]) and "state_positive" in models
    for label, key in (
        ("selection bits", "selection_bits"),
        ("LTA bits", "lta_bits"),
        ("STA bits", "sta_bits"),
        ("inhibition A", "inhibition"),
        ("wave ticks/s", "fps"),
    ):
        props = client.gui_by_label(label)["props"]
        served = config["ranges"][key]
        assert (props["min"], props["max"]) == (served["min"], served["max"]), label
        assert props["step"] == served.get("step", 1), label
        if "initial" in served:
            assert props["value"] == served["initial"], label
    assert client.gui_by_label("wave ticks/s")["props"]["value"] == session.fps

    client.set_gui("LTA noise model", "state_positive")
    wait_until(lambda: session.params["noise"]["lta_model"] == "state_positive", what="model")
    client.set_gui("LTA bits", 6.5)
    client.set_gui("LTA noise", True)
    wait_until(lambda: session.params["noise"]["lta_bits"] == 6.5, what="half-bit LTA noise")


def _markdowns(client) -> list[str]:
    return [
        g["props"].get("_markdown", "") for g in client.gui.values() if "_markdown" in g["props"]
    ]


def test_the_inhibition_bound_shows_by_its_slider_and_a_low_a_warns(scene):
    manager, _, connect = scene
    session = manager.create(np.ones((8, 10), dtype=bool), start=(0, 0), goal=(7, 9))
    client, view = connect(session.id)
    bound = core.inhibition_bound(2, 1.0)
    text = f"period-2 bound: A ≥ {bound:g} (A >= 3^N - 1 + 2y, N = 2, y = 1)"
    client.wait_for(lambda c: text in _markdowns(c), what="the bound by the slider")
    assert not any("below it" in m for m in _markdowns(client))

    client.set_gui("inhibition A", bound - 1.5)
    wait_until(lambda: session.params["inhibition"] == bound - 1.5, what="the low inhibition")
    client.wait_for(
        lambda c: any("**A is below it**" in m for m in _markdowns(c)), what="the warning"
    )
    warning = session.summary(rows=False)["warnings"][0]
    wait_until(
        lambda: f"**warning**: {warning}" in view.controls.info.content,
        what="the server's warning in the panel",
    )
    client.set_gui("inhibition A", bound + 4)
    wait_until(lambda: "**warning**" not in view.controls.info.content, what="the warning gone")
    client.wait_for(
        lambda c: not any("below it" in m for m in _markdowns(c)), what="no bound warning"
    )


def test_a_3d_session_shows_its_own_inhibition_bound_and_slider(scene):
    """Issue 24 defect 3: building-3d has A = 54; the slider sat at its 2-D top 40 and the
    bound read A >= 10 (the 3-D bound is 28)."""
    manager, _, connect = scene
    flat = manager.create(np.ones((8, 10), dtype=bool), start=(0, 0), goal=(7, 9))
    building = manager.create(
        core.random_building((6, 12, 14), seed=2), start=(0, 1, 1), goal=(0, 10, 12)
    )
    assert building.params["inhibition"] == 54.0
    client, _ = connect(building.id)

    def slider(c):
        return c.gui_by_label("inhibition A")["props"]

    text = "period-2 bound: A ≥ 28 (A >= 3^N - 1 + 2y, N = 3, y = 1)"
    client.wait_for(lambda c: text in _markdowns(c), what="the 3-D bound")
    client.wait_for(
        lambda c: (slider(c)["max"], slider(c)["value"]) == (120.0, 54.0), what="3-D slider"
    )
    assert not any("below it" in m for m in _markdowns(client))
    client.set_gui("session", flat.id)
    client.wait_for(lambda c: (slider(c)["max"], slider(c)["value"]) == (40.0, 18.0), what="2-D")
    client.wait_for(lambda c: "A ≥ 10 (A >= 3^N - 1 + 2y, N = 2" in "".join(_markdowns(c)))


def test_plan_and_walk_says_which_engine_planned_and_why(scene):
    manager, _, connect = scene
    session = manager.create(np.ones((6, 9), dtype=bool), start=(0, 0), goal=(5, 8))
    client, view = connect(session.id)
    client.click_button("plan & walk")
    result = wait_until(lambda: session.last_plan, what="the plan")
    assert session.reached_tick is not None  # the wave ran first
    assert result.engine == "field" and result.ticks == session.reached_tick == 9
    wait_until(
        lambda: "engine field, tick 9: the session's own wave" in view.controls.info.content,
        what="the engine and its reason in the panel",
    )


def test_a_new_tab_shows_the_path_and_the_robot_of_a_plan_made_before(scene):
    manager, _, connect = scene
    session = paper_session(manager)
    session.run()
    result = session.plan()
    assert result.reached
    client, view = connect(session.id)
    client.wait_for(
        lambda c: {"/neurofield/path", "/neurofield/robot", "/neurofield/trail"} <= set(c.nodes),
        what="the path, robot and trail of the earlier plan",
    )
    gx, gy = view.layout.cell_xy(session.goal)
    client.wait_for(
        lambda c: (
            c.nodes["/neurofield/robot"].get("position", (None, None))[:2]
            == pytest.approx((gx, gy))
        ),
        what="the robot at the goal",
    )
    path = client.nodes["/neurofield/path"]["props"]["points"].reshape(-1, 2, 3)
    assert len(path) == len(result.path) - 1
    steps = len(result.path) - 1
    wait_until(
        lambda: f"reached the goal in {steps} steps" in view.controls.info.content,
        what="the outcome in the panel",
    )

    # A plan the grid no longer fits (a wall painted across its path) is not shown.
    r, c = (int(v) for v in result.path[len(result.path) // 2])
    session.paint([[r, c]], obstacle=True)
    client2, _ = connect(session.id)
    assert "/neurofield/robot" not in client2.nodes and "/neurofield/path" not in client2.nodes


def test_after_an_inflation_the_panel_forgets_the_old_wave_and_plan_runs_the_new_one(scene):
    # Inflate follows in place (the tick goes on) and re-initialises the cells it changed:
    # the panel must not go on saying the start was reached at the old tick, and Plan &
    # walk runs the field until it is the new map's, so the surface is the new LTA
    # (not the goal's old column standing alone: issue 24, defect 6).
    manager, _, connect = scene
    free = np.ones((12, 20), dtype=bool)
    free[6, 4:14] = False
    session = manager.create(free, start=(2, 2), goal=(10, 17))
    session.run()
    first = session.reached_tick
    client, view = connect(session.id)
    wait_until(
        lambda: f"wave reached the start at tick {first}" in view.controls.info.content,
        what="the first wave in the panel",
    )
    session.inflate(inflation_radius=2)
    assert session.tick == first and not session.settled and session.reached_tick is None
    wait_until(
        lambda: (
            "wave reached the start" not in view.controls.info.content
            and "following an edit" in view.controls.info.content
        ),
        what="the panel forgetting the old wave and saying the field follows the edit",
    )
    client.click_button("plan & walk")
    result = wait_until(lambda: session.last_plan, what="the plan")
    assert session.settled and session.reached_tick > first and result.reached
    want = core.exact_distance(free, (10, 17), cost=session.cost)
    lta = session.lta
    assert np.array_equal(lta[free], np.maximum(0, session.tick - want[free]))
    wait_until(
        lambda: (
            f"wave reached the start at tick {session.reached_tick}" in view.controls.info.content
            and "following an edit" not in view.controls.info.content
        ),
        what="the new wave in the panel",
    )
    wait_until(
        lambda: np.array_equal(view.field._lta, session.lta), what="the surface of the new LTA"
    )
