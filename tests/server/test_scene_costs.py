"""The cost layer and several goals in the 3-D scene: terrain colour on the LTA surface
(server/scene/_surface.py) and one goal post per goal, shown to a real viser client."""

from __future__ import annotations

import math

import numpy as np
import pytest
from neurofield.server.scene import _surface

from tests.scenesupport import running_scene


def test_block_cost_is_the_dearest_free_cell_of_each_block():
    free = np.array([[1, 1, 0], [1, 1, 1]], dtype=bool)
    cost = np.array([[1, 7, 99], [3, np.inf, 2]], dtype=float)
    assert _surface.block_cost(None, free, 1) is None
    np.testing.assert_array_equal(_surface.block_cost(cost, free, 1), np.where(free, cost, 1))
    # 2x2 blocks: (0, 0) holds 1, 7, 3, inf; (0, 1) holds the obstacle (ignored) and 2
    np.testing.assert_array_equal(_surface.block_cost(cost, free, 2), [[np.inf, 2.0]])


def test_terrain_colours_run_the_log_ramp_and_mark_blocked_cells():
    ramp = _surface._COST_RAMP
    rgb = _surface.terrain_colours(np.array([1.0, 254.0, 1e9, np.inf]))
    np.testing.assert_array_equal(rgb[0], ramp[0])  # cost 1: the ramp's start
    np.testing.assert_array_equal(rgb[1], ramp[-1])  # 254 and above: its end
    np.testing.assert_array_equal(rgb[2], ramp[-1])
    np.testing.assert_array_equal(rgb[3], _surface.COST_BLOCKED_RGB)
    mid = _surface.terrain_colours(np.array([math.sqrt(254.0)]))[0]  # half-way on the log
    np.testing.assert_allclose(mid, ramp[2])


def test_box_colours_mix_the_terrain_into_the_height_colour_of_cost_blocks_only():
    lta = np.array([[0.0, 2.0, 4.0, 4.0]])
    obstacle = np.array([[False, False, False, True]])
    cost = np.array([[1.0, 9.0, 9.0, 9.0]])
    plain = _surface.box_colours(lta, obstacle)
    with_cost = _surface.box_colours(lta, obstacle, cost_blocks=cost)
    np.testing.assert_array_equal(with_cost[0], plain[0])  # cost 1: unchanged
    terrain = _surface.terrain_colours(np.array([9.0]))[0]
    m = _surface.TERRAIN_MIX
    for i in (1, 2):
        np.testing.assert_array_equal(
            with_cost[i], np.rint(plain[i] * (1 - m) + terrain * m).astype(np.uint8)
        )
    np.testing.assert_array_equal(with_cost[3], _surface.OBSTACLE_RGB)  # walls stay dark


@pytest.fixture
def scene():
    with running_scene() as rig:
        yield rig


def test_the_scene_shows_the_cost_layer_and_a_post_per_goal(scene):
    manager, _, connect = scene
    cost = np.ones((10, 12))
    cost[:, 6] = 9
    session = manager.create(
        np.ones((10, 12), dtype=bool), start=(5, 1), goal=[(5, 10), (0, 11), (9, 11)], cost=cost
    )
    client, view = connect(session.id)
    layout = view.layout

    def posts(c):
        return [
            tuple(c.nodes.get(name, {}).get("position", (None, None))[:2])
            for name in ("/neurofield/goal", "/neurofield/goal-1", "/neurofield/goal-2")
        ]

    want = [pytest.approx(layout.cell_xy(g)) for g in session.goals]
    client.wait_for(lambda c: posts(c) == want, what="three goal posts")
    plain = _surface.box_colours(np.zeros((10, 12)), np.zeros((10, 12), dtype=bool))
    terrain = _surface.terrain_colours(np.array([9.0]))[0]
    m = _surface.TERRAIN_MIX
    dear = np.rint(plain[6] * (1 - m) + terrain * m).astype(np.uint8)

    def coloured(c):
        rgb = c.nodes["/neurofield/field"]["props"]["batched_colors"].reshape(10, 12, 3)
        return (rgb[:, 6] == dear).all() and (rgb[:, 0] == plain[0]).all()

    client.wait_for(coloured, what="the cost column in terrain colour")

    # one goal left: the extra posts go
    session.update(goal=(5, 10))

    def hidden(c):
        return all(c.nodes.get(f"/neurofield/goal-{i}", {}).get("visible") is False for i in (1, 2))

    client.wait_for(hidden, what="the extra goal posts hidden")
    # the layer cleared: plain colours again
    session.update(cost=None)
    client.wait_for(
        lambda c: (
            c.nodes["/neurofield/field"]["props"]["batched_colors"].reshape(10, 12, 3)[:, 6]
            == plain[0]
        ).all(),
        what="plain colours",
    )


def test_a_3d_session_stands_a_sphere_in_every_goal(scene):
    manager, _, connect = scene
    free = np.ones((4, 6, 7), dtype=bool)
    goals = [(3, 5, 6), (0, 5, 0), (3, 0, 6)]
    session = manager.create(free, start=(0, 0, 0), goal=goals)
    client, view = connect(session.id)
    layout = view.voxels.layout
    names = ["/neurofield/voxels/goal", "/neurofield/voxels/goal-1", "/neurofield/voxels/goal-2"]

    def spheres(c):
        return [c.nodes.get(n, {}).get("position") for n in names]

    want = [pytest.approx(tuple(layout.xyz(g)[0])) for g in goals]
    client.wait_for(lambda c: spheres(c) == want, what="three goal spheres", timeout=30)
    session.update(goal=[goals[0]])
    client.wait_for(
        lambda c: all(c.nodes[n].get("visible") is False for n in names[1:]),
        what="the extra spheres hidden",
    )
