"""Moving obstacles on a session: rectangles bouncing off the edges and the goal; the
field follows every move, the robot gets out of their way and never shares a cell with a
mover; a mover stops at the robot (a counted collision) only when it is cornered."""

from __future__ import annotations

import contextlib
import threading
import time

import numpy as np
import pytest
from neurofield.server.sessions import SessionManager

from neurofield import core


def scenario(seed, movers=4, side=24, density=0.1):
    rng = np.random.default_rng(seed)
    start, goal = (1, 1), (side - 2, side - 2)
    free = core.random_map((side, side), density, seed=seed, keep_free=[start, goal])
    out = []
    while len(out) < movers:
        h, w = (int(v) for v in rng.integers(1, 4, size=2))
        r, c = int(rng.integers(0, side - h)), int(rng.integers(0, side - w))
        if r <= start[0] < r + h and c <= start[1] < c + w:
            continue
        if r <= goal[0] < r + h and c <= goal[1] < c + w:
            continue
        v = [int(x) for x in rng.integers(-1, 2, size=2)]
        out.append({"cells": [[r, c], [r + h - 1, c + w - 1]], "velocity": v})
    return free, start, goal, out


def walk(session, start, max_ticks):
    """Walk the robot tick by tick on this thread (no ticker): the robot's cells and the
    movers' rectangles after every tick."""
    with session.lock:
        session.robot.walk(start=start, speed=session.fps)
    trace = []
    for _ in range(max_ticks):
        session.tick_once()
        robot = session.robot_json()
        trace.append((tuple(robot["cell"]), session.movers_json()))
        if robot["state"] == "reached":
            break
    return trace


def covered(cell, movers):
    return any(
        m["cells"][0][0] <= cell[0] <= m["cells"][1][0]
        and m["cells"][0][1] <= cell[1] <= m["cells"][1][1]
        for m in movers
    )


@pytest.mark.parametrize("seed", range(12))
def test_the_robot_never_collides_with_a_mover_and_reaches_the_goal(seed):
    free, start, goal, movers = scenario(seed)
    manager = SessionManager()
    s = manager.create(free, start=start, goal=goal)
    s.set_movers(movers, period=2)
    trace = walk(s, start, 3000)
    assert trace[-1][0] == goal, f"seed {seed}: stuck at {trace[-1][0]}"
    for cell, now in trace:
        assert free[cell] and not covered(cell, now)
    moved = {tuple(map(tuple, m["cells"])) for _, now in trace for m in now}
    assert len(moved) > len(movers), "the movers never moved"
    shortest = core.exact_distance(free, goal)[start]
    assert s.robot_json()["cost"] >= shortest
    assert s.robot_json()["collisions"] == 0


def test_the_robot_steps_aside_from_a_mover_coming_at_it():
    # an open 7x9 room; the robot walks down the middle column to the goal, a mover comes
    # up that column at it: the mover does not know the robot, the robot dodges
    free = np.ones((9, 7), dtype=bool)
    s = SessionManager().create(free, start=(0, 3), goal=(8, 3))
    s.set_movers([{"cells": [[5, 3], [5, 3]], "velocity": [-1, 0]}], period=1)
    trace = walk(s, (0, 3), 100)
    assert trace[-1][0] == (8, 3)
    for cell, now in trace:
        assert not covered(cell, now)
    robot = s.robot_json()
    assert robot["collisions"] == 0 and robot["dodges"] >= 1


def test_a_cornered_robot_is_a_counted_collision_and_the_mover_stops_at_it():
    # a corridor: the mover comes from the goal's side, the robot backs off to the dead end
    free = np.ones((1, 8), dtype=bool)
    s = SessionManager().create(free, start=(0, 2), goal=(0, 7))
    s.set_movers([{"cells": [[0, 5], [0, 5]], "velocity": [0, -1]}], period=1)
    trace = walk(s, (0, 2), 12)
    for cell, now in trace:
        assert not covered(cell, now)
    assert min(c for (_, c), _ in trace) == 0  # it backed off to the end
    assert s.robot_json()["collisions"] >= 1


def test_movers_bounce_off_the_edges_and_the_field_follows_them():
    free = np.ones((6, 8), dtype=bool)
    s = SessionManager().create(free, start=(0, 0), goal=(5, 0))
    events = []
    s.add_listener(lambda e: events.append(e) if isinstance(e, dict) else None)
    s.set_movers([{"cells": [[2, 5], [3, 6]], "velocity": [0, 1]}], period=1)
    assert events[-1] == {
        "type": "movers",
        "movers": [{"cells": [[2, 5], [3, 6]], "velocity": [0, 1]}],
        "tick": 0,
    }
    with s.lock:
        s.player.playing = True  # ticks driven from this thread, no ticker
    lefts = []
    for _ in range(6):
        s.tick_once()
        lefts.append(s.movers_json()[0]["cells"][0][1])
    with s.lock:
        s.player.playing = False
    # right edge at column 7: one move right, a bounce (it stays), then back left
    assert lefts[:4] == [6, 6, 5, 4]
    field = s.field
    assert not field.free[2:4, lefts[-1] : lefts[-1] + 2].any()
    assert field.free[:, : lefts[-1]].all()
    for _ in range(20):
        with s.lock:
            s.field.step()
    # once settled it is the field of the grid without the mover's cells
    assert s.settled


def test_movers_are_checked():
    s = SessionManager().create(np.ones((6, 6), dtype=bool), start=(0, 0), goal=(5, 5))
    with pytest.raises(ValueError, match=r"movers\[0\]: the rectangle covers the goal"):
        s.set_movers([{"cells": [[4, 4], [5, 5]], "velocity": [0, 0]}])
    with pytest.raises(ValueError, match=r"movers\[0\]: the rectangle leaves the 6x6 grid"):
        s.set_movers([{"cells": [[4, 4], [6, 5]], "velocity": [0, 0]}])
    with pytest.raises(ValueError, match="period"):
        s.set_movers([], period=0)
    s.set_movers([{"cells": [[1, 1], [1, 1]], "velocity": [1, 0]}])
    assert s.summary(rows=False)["movers"] == [{"cells": [[1, 1], [1, 1]], "velocity": [1, 0]}]
    assert not s.field.free[1, 1] and s.free[1, 1]  # the grid stays the painted map
    s.clear_movers()
    assert s.summary(rows=False)["movers"] == [] and s.field.free[1, 1]


def test_a_walking_robot_never_stands_on_an_obstacle_under_concurrent_paints():
    free = np.ones((20, 30), dtype=bool)
    s = SessionManager().create(free, start=(10, 1), goal=(10, 28))
    bad = []

    def watch(event):  # listeners run under the session's lock: the grid is this event's
        robot = isinstance(event, dict) and event.get("type") == "robot"
        if robot and not s.field.free[tuple(event["cell"])]:
            bad.append(event)

    s.add_listener(watch)
    s.robot_action("walk", speed=60)
    s.play(60)
    stop = threading.Event()

    def painter(seed):
        rng = np.random.default_rng(seed)
        while not stop.is_set():
            cells = [[int(rng.integers(20)), int(rng.integers(3, 27))] for _ in range(3)]
            # the robot's (or the goal's) cell is refused, as it should be
            with contextlib.suppress(ValueError):
                s.paint(cells, obstacle=bool(rng.integers(2)))
            time.sleep(0.01)  # a storm: the field never settles, the robot walks on anyway

    threads = [threading.Thread(target=painter, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    time.sleep(6.0)
    stop.set()
    for t in threads:
        t.join(timeout=10)
    s.pause()
    robot = s.robot_json()
    s.close()
    assert bad == [] and robot["steps"] > 0
