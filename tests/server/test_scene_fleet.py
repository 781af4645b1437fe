"""The 3-D scene shows the session's fleet in space-time: each agent's plan a line going up
one `factor` a tick from where the plan was made, the agents as points walking up their
lines, and a painted wall replans the lines from where the agents stand."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.server.scene._live_display import FLEET_AGENTS, FLEET_TUBES, agent_rgb

from tests.scenesupport import running_scene

PAIRS = [((0, 1), (9, 10)), ((9, 10), (0, 1)), ((5, 0), (5, 11))]


@pytest.fixture
def scene():
    with running_scene() as rig:
        yield rig


def array(client, name, key, width):
    node = client.nodes.get(name)
    if node is None or key not in node["props"]:
        return None
    return np.asarray(node["props"][key], dtype=np.float64).reshape(-1, width)


def test_the_scene_draws_the_fleets_plan_in_space_time_and_walks_it(scene):
    manager, _, connect = scene
    free = np.ones((10, 12), dtype=bool)
    session = manager.create(free, start=(0, 0), goal=(9, 11))
    session.set_fleet(PAIRS, solver="lacam", time_limit=2.0)
    fleet = session.fleet.json()
    client, view = connect(session.id)
    layout = view.layout
    segments = sum(len(p) - 1 for p in fleet["paths"])
    client.wait_for(
        lambda c: (a := array(c, FLEET_TUBES, "points", 6)) is not None and len(a) == segments,
        what="the plan's lines",
    )
    tubes = array(client, FLEET_TUBES, "points", 6).reshape(-1, 2, 3)
    # agent 0's line, segment by segment: its cells, one factor higher a tick
    first = tubes[: len(fleet["paths"][0]) - 1]
    for k, (a, b) in enumerate(first):
        assert a[:2] == pytest.approx(layout.cell_xy(tuple(fleet["paths"][0][k])), abs=0.1)
        assert b[:2] == pytest.approx(layout.cell_xy(tuple(fleet["paths"][0][k + 1])), abs=0.1)
        assert b[2] - a[2] == pytest.approx(layout.factor, abs=0.1)
    # one height is one tick for every agent: their lines start at one height
    offsets = np.cumsum([0] + [len(p) - 1 for p in fleet["paths"]])[:-1]
    assert np.allclose(tubes[offsets, 0, 2], tubes[0, 0, 2], atol=0.1)
    colours = array(client, FLEET_TUBES, "colors", 6).reshape(-1, 2, 3)
    assert tuple(colours[0, 0]) == agent_rgb(0) and tuple(colours[-1, 1]) == agent_rgb(2)

    def agents_xy(c):
        points = array(c, FLEET_AGENTS, "points", 3)
        return None if points is None else points[:, :2]

    starts = [layout.cell_xy(a) for a, _ in PAIRS]
    client.wait_for(
        lambda c: agents_xy(c) is not None and np.allclose(agents_xy(c), starts, atol=0.1),
        what="the agents on their starts",
    )
    session.play(30)
    goals = [layout.cell_xy(g) for _, g in PAIRS]
    client.wait_for(
        lambda c: agents_xy(c) is not None and np.allclose(agents_xy(c), goals, atol=0.1),
        what="the agents home",
        timeout=30,
    )
    assert session.fleet.json()["state"] == "reached"
    # a wall: the session replans (from the goals, where they stand: a plan of no moves)
    used = {tuple(c) for p in fleet["paths"] for c in p} | {(0, 0), (9, 11)}  # start, goal
    wall = next((r, c) for r in range(10) for c in range(12) if (r, c) not in used)
    session.paint([list(wall)])
    client.wait_for(
        lambda c: (
            session.fleet.json()["replans"] == 1
            and array(c, FLEET_TUBES, "points", 6) is None
            and agents_xy(c) is not None
            and np.allclose(agents_xy(c), goals, atol=0.1)
        ),
        what="the replanned fleet: no lines (nobody moves), the agents home",
    )
    session.clear_fleet()
    client.wait_for(
        lambda c: FLEET_AGENTS not in c.nodes and FLEET_TUBES not in c.nodes,
        what="the fleet gone",
    )
