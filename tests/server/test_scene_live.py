"""The 3-D scene without a browser: a real viser server, driven over its websocket by
``tests.scenesupport.ViserProtocolClient``: what a client is shown and what its clicks do."""

from __future__ import annotations

import time

import numpy as np
import pytest
from neurofield.server.scene import _surface
from neurofield.server.scene._robot import stop_indices

from tests.scenesupport import (
    down_ray,
    paper_session,
    running_scene,
    wait_until,
)


@pytest.fixture
def scene():
    """An in-process session manager and scene on a free port (tests.scenesupport)."""
    with running_scene() as rig:
        yield rig


def test_the_url_session_opens_that_session_and_no_session_opens_the_newest(scene):
    manager, _, connect = scene
    older = paper_session(manager)
    newer = paper_session(manager)
    client, view = connect(older.id)
    assert view.session is older
    assert older.viewers == 1 and newer.viewers == 0
    assert any(f"p.set('session', \"{older.id}\")" in js for js in client.javascript)
    dropdown = client.gui_by_label("session")["props"]
    assert dropdown["value"] == older.id
    assert set(dropdown["options"]) == {older.id, newer.id}
    _, view2 = connect(None)
    assert view2.session is newer
    _, view3 = connect("no-such-session")
    assert view3.session is newer
    theme = client.received["ThemeConfigurationMessage"]
    assert theme["show_share_button"] is False


def test_create_run_plan_builds_surface_markers_robot_and_path(scene):
    manager, _, connect = scene
    session = paper_session(manager)
    client, view = connect(session.id)
    h, w = session.shape
    field = client.node("/neurofield/field")
    assert field["props"]["batched_positions"].size == h * w * 3
    assert {"/neurofield/ground", "/neurofield/start", "/neurofield/goal"} <= set(client.nodes)
    layout = view.layout
    sx, sy = layout.cell_xy(session.start)
    gx, gy = layout.cell_xy(session.goal)

    def xy(c, name):
        # a node's position arrives in its own message, possibly after the node itself
        return tuple(c.nodes[name].get("position", (None, None))[:2])

    client.wait_for(
        lambda c: (
            xy(c, "/neurofield/start") == pytest.approx((sx, sy))
            and xy(c, "/neurofield/goal") == pytest.approx((gx, gy))
        ),
        what="the markers",
    )

    assert session.run()
    # The surface rises to the LTA: z scale of each box = floor + Z * lta (factor 1 here).
    lta = session.lta
    expected = _surface.FLOOR_HEIGHT + _surface.Z_PER_TOGGLE * lta[session.goal]
    g = session.goal[0] * w + session.goal[1]

    def goal_height(c):
        return c.nodes["/neurofield/field"]["props"]["batched_scales"].reshape(-1, 3)[g, 2]

    client.wait_for(lambda c: goal_height(c) == pytest.approx(expected), what="the LTA surface")
    assert lta[session.goal] > 0

    client.set_gui("walk speed [cells/s]", 60.0)
    wait_until(lambda: view.controls.speed.value == 60.0, what="the speed")
    client.click_button("plan & walk")
    client.wait_for(
        lambda c: "/neurofield/robot" in c.nodes and "/neurofield/path" in c.nodes,
        what="robot and path",
    )
    result = session.last_plan
    assert result.reached
    path_node = client.nodes["/neurofield/path"]["props"]["points"].reshape(-1, 2, 3)
    assert len(path_node) == len(result.path) - 1
    np.testing.assert_allclose(path_node[0, 0, :2], layout.cell_xy(result.path[0]))
    np.testing.assert_allclose(path_node[-1, 1, :2], layout.cell_xy(result.path[-1]))

    def robot_at_goal(c):
        pos = c.nodes["/neurofield/robot"].get("position")
        return pos is not None and pos[:2] == pytest.approx((gx, gy))

    client.wait_for(robot_at_goal, timeout=15, what="the robot at the goal")

    def trail_segments(c):
        return len(c.nodes["/neurofield/trail"]["props"]["points"].reshape(-1, 2, 3))

    # the trail's last update is its own message and may come after the robot's position
    client.wait_for(lambda c: trail_segments(c) >= len(result.path) - 1, what="the trail")
    assert trail_segments(client) == len(result.path) - 1
    assert "reached the goal" in view.controls.info.content


def test_early_stops_are_marked_where_the_robot_replans(scene):
    manager, _, connect = scene
    session = paper_session(manager)
    # Found by search: this noisy read-out stops early 9 times and then reaches the goal.
    session.update(
        params={"noise": {"lta_bits": 0, "lta_model": "readout", "seed": 2}, "replan": True}
    )
    client, view = connect(session.id)
    client.set_gui("walk speed [cells/s]", 60.0)
    wait_until(lambda: view.controls.speed.value == 60.0, what="the speed")
    client.click_button("plan & walk")
    result = wait_until(lambda: session.last_plan, what="the plan")
    assert result.reached and len(result.early_stops) == 9
    stops = stop_indices(result.path, result.early_stops)
    client.wait_for(lambda c: "/neurofield/stops/9" in c.nodes, timeout=20, what="9 stop marks")

    def marks_placed(c):
        return all(
            c.nodes[f"/neurofield/stops/{k}"]["position"][:2]
            == pytest.approx(view.layout.cell_xy(result.path[index]))
            and c.nodes[f"/neurofield/stop_labels/{k}"]["props"]["text"] == f"stop {k}"
            for k, index in enumerate(stops, start=1)
        )

    client.wait_for(marks_placed, what="the stop marks at the stop cells")
    steps = len(result.path) - 1
    wait_until(
        lambda: f"reached the goal in {steps} steps" in view.controls.info.content,
        what="the end of the walk in the panel",
    )

    def trail(c):
        return c.nodes["/neurofield/trail"]["props"]["colors"].reshape(-1, 2, 3)

    client.wait_for(lambda c: len(trail(c)) == steps, what="the whole trail")
    colours = trail(client)
    for index in stops:  # each replanned leg starts in a new colour
        assert tuple(colours[index - 1, 0]) != tuple(colours[index, 0])


def test_painting_in_the_scene_changes_the_session_grid(scene):
    manager, _, connect = scene
    free = np.ones((20, 30), dtype=bool)
    session = manager.create(free, start=(0, 0), goal=(19, 29))
    client, view = connect(session.id)
    layout = view.layout
    events = []
    session.add_listener(lambda e: events.append(e) if isinstance(e, dict) else None)

    client.click_node("/neurofield/ground", *down_ray(layout, (5, 7)))  # view mode: nothing
    time.sleep(0.5)
    assert session.free.all()
    client.set_gui("mode", "paint")
    wait_until(lambda: view.controls.mode.value == "paint", what="paint mode")
    client.click_node("/neurofield/ground", *down_ray(layout, (5, 7)))
    wait_until(lambda: not session.free[5, 7], what="the painted cell")
    assert (~session.free).sum() == 1
    assert events[-1]["type"] == "edit" and events[-1]["cells"] == [[5, 7]]
    assert events[-1]["obstacle"] is True

    # The grid came back to the scene: that box is now an obstacle block.
    idx = 5 * 30 + 7

    def box(c):
        props = c.nodes["/neurofield/field"]["props"]
        rgb = props["batched_colors"].reshape(-1, 3)
        return rgb[idx], props["batched_scales"].reshape(-1, 3)[idx]

    client.wait_for(lambda c: list(box(c)[0]) == list(_surface.OBSTACLE_RGB), what="dark block")
    assert box(client)[1][2] == pytest.approx(_surface.OBSTACLE_HEIGHT)

    # A drag paints the straight stroke between its samples; camera looks straight down.
    client.move_camera((15.0, 10.0, 400.0), (15.0, 10.0, 0.0))
    wait_until(lambda: view.client.camera.position[2] == 400.0, what="the camera")
    a, b = (10, 2), (10, 9)
    ax, ay = layout.cell_xy(a)
    bx, by = layout.cell_xy(b)
    top = _surface.FLOOR_HEIGHT
    client.drag_node("/neurofield/field", "start", (ax, ay, top), (ax, ay, top))
    client.drag_node("/neurofield/field", "update", (ax, ay, top), (bx, by, top))
    client.drag_node("/neurofield/field", "end", (ax, ay, top), (bx, by, top))
    wait_until(lambda: not session.free[10, 2:10].any(), what="the dragged stroke")
    assert (~session.free).sum() == 1 + 8

    client.set_gui("mode", "erase")
    wait_until(lambda: view.controls.mode.value == "erase", what="erase mode")
    client.click_node("/neurofield/field", *down_ray(layout, (5, 7)))
    wait_until(lambda: session.free[5, 7], what="the erased cell")


def test_painting_through_the_api_reaches_the_scene_and_start_goal_move_by_click(scene):
    manager, _, connect = scene
    session = manager.create(np.ones((12, 16), dtype=bool), start=(1, 1), goal=(10, 14))
    client, view = connect(session.id)
    session.paint([[3, 4], [3, 5]], obstacle=True)
    idx = [3 * 16 + 4, 3 * 16 + 5]

    def dark(c):
        rgb = c.nodes["/neurofield/field"]["props"]["batched_colors"].reshape(-1, 3)
        return all(list(rgb[i]) == list(_surface.OBSTACLE_RGB) for i in idx)

    client.wait_for(dark, what="the API paint in the scene")
    client.set_gui("mode", "set goal")
    wait_until(lambda: view.controls.mode.value == "set goal", what="goal mode")
    client.click_node("/neurofield/ground", *down_ray(view.layout, (6, 8)))
    wait_until(lambda: session.goal == (6, 8), what="the new goal")
    client.wait_for(
        lambda c: (
            c.nodes["/neurofield/goal"]["position"][:2]
            == pytest.approx(view.layout.cell_xy((6, 8)))
        ),
        what="the goal marker",
    )
    client.set_gui("mode", "set start")
    wait_until(lambda: view.controls.mode.value == "set start", what="start mode")
    client.click_node("/neurofield/ground", *down_ray(view.layout, (3, 4)))  # an obstacle
    wait_until(lambda: "start" in view.controls.info.content, what="the error in the panel")
    assert session.start == (1, 1)
    client.click_node("/neurofield/ground", *down_ray(view.layout, (0, 15)))
    wait_until(lambda: session.start == (0, 15), what="the new start")


def test_gui_controls_change_the_session_params_and_follow_changes_made_elsewhere(scene):
    manager, _, connect = scene
    session = paper_session(manager)
    client, _ = connect(session.id)
    client.set_gui("inhibition A", 12.5)
    wait_until(lambda: session.params["inhibition"] == 12.5, what="inhibition")
    client.set_gui("selection noise", True)
    wait_until(lambda: session.params["noise"]["selection_bits"] == 2, what="selection bits")
    client.set_gui("selection bits", -3)
    wait_until(lambda: session.params["noise"]["selection_bits"] == -3, what="selection bits")
    client.set_gui("LTA noise model", "readout")
    wait_until(lambda: session.params["noise"]["lta_model"] == "readout", what="lta model")
    client.set_gui("metric", "octile")
    wait_until(lambda: session.params["metric"] == "octile", what="metric")
    assert session.params["inhibition"] == 12.5  # one change does not undo another

    # The other way: a change through the API shows in the panel.
    session.update(params={"noise": {"sta_bits": 5}, "metric": "manhattan"})
    client.wait_for(
        lambda c: (
            c.gui_by_label("STA noise")["props"]["value"] is True
            and c.gui_by_label("STA bits")["props"]["value"] == 5
            and c.gui_by_label("metric")["props"]["value"] == "manhattan"
        ),
        what="the panel to follow the API",
    )


def test_the_session_dropdown_follows_the_manager_and_switches_sessions(scene):
    manager, _, connect = scene
    first = paper_session(manager)
    client, view = connect(first.id)
    second = manager.create(np.ones((8, 9), dtype=bool), start=(0, 0), goal=(7, 8))
    client.wait_for(
        lambda c: second.id in c.gui_by_label("session")["props"]["options"],
        what="the new session in the dropdown",
    )
    client.set_gui("session", second.id)
    wait_until(lambda: view.session is second, what="the switch")
    client.wait_for(
        lambda c: c.nodes["/neurofield/field"]["props"]["batched_positions"].size == 8 * 9 * 3,
        what="the new grid",
    )
    assert second.viewers == 1 and first.viewers == 0
    manager.delete(second.id)
    wait_until(lambda: view.session is first, what="falling back to the remaining session")
    client.wait_for(
        lambda c: c.gui_by_label("session")["props"]["options"] == [first.id],
        what="the deleted session gone from the dropdown",
    )
    manager.delete(first.id)
    wait_until(lambda: view.session is None, what="no session left")
    client.wait_for(lambda c: "/neurofield/field" not in c.nodes, what="an empty scene")
    client.click_button("new paper demo session")
    wait_until(lambda: len(manager) == 1 and view.session is manager.list()[0], what="the demo")


def test_large_grids_are_shown_in_blocks(scene):
    manager, _, connect = scene
    session = manager.create(np.ones((300, 260), dtype=bool), start=(0, 0), goal=(299, 259))
    client, view = connect(session.id)
    assert view.layout.factor == 3
    n = 100 * 87
    props = client.nodes["/neurofield/field"]["props"]
    assert props["batched_positions"].size == n * 3 and props["batched_colors"].size == n * 3
    session.step(40)
    client.wait_for(
        lambda c: (
            c.nodes["/neurofield/field"]["props"]["batched_scales"].reshape(-1, 3)[-1, 2]
            > _surface.FLOOR_HEIGHT
        ),
        what="the rising goal block",
    )


def test_a_session_without_start_or_goal_shows_the_grid_and_explains_refused_actions(scene):
    manager, _, connect = scene
    session = manager.create(np.ones((5, 6), dtype=bool))
    client, view = connect(session.id)
    assert client.nodes["/neurofield/field"]["props"]["batched_positions"].size == 5 * 6 * 3
    assert "/neurofield/start" not in client.nodes and "/neurofield/goal" not in client.nodes
    client.click_button("run")
    wait_until(
        lambda: "goal: the session has no goal" in view.controls.info.content,
        what="the refusal in the panel",
    )
    client.click_button("plan & walk")
    wait_until(
        lambda: "start: the session has no start" in view.controls.info.content,
        what="the plan refusal in the panel",
    )
    client.set_gui("mode", "set goal")
    wait_until(lambda: view.controls.mode.value == "set goal", what="goal mode")
    client.click_node("/neurofield/ground", *down_ray(view.layout, (4, 5)))
    wait_until(lambda: session.goal == (4, 5), what="the goal")
    client.wait_for(lambda c: "/neurofield/goal" in c.nodes, what="the goal marker")
