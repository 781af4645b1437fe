"""The robot's walk (server/scene/_robot.py) and its trail colours (_walk_display.py)."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.server.scene._robot import Walk, stop_indices, stop_pause
from neurofield.server.scene._walk_display import trail_colours


def test_walk_enters_one_cell_per_step_time():
    walk = Walk([[0, 0], [0, 1], [0, 2], [1, 3]])
    assert walk.advance(0.25, speed=2.0) == [] and walk.position() == (0.0, 0.5)
    assert walk.advance(0.25, speed=2.0) == [1] and walk.cell == (0, 1)
    assert walk.advance(10.0, speed=2.0) == [2, 3] and walk.done and walk.cell == (1, 3)
    assert walk.advance(1.0, speed=2.0) == []
    with pytest.raises(ValueError, match="speed"):
        walk.advance(1.0, speed=0.0)
    with pytest.raises(ValueError, match="path"):
        Walk(np.zeros((0, 2)))


def test_walk_holds_at_early_stops_then_goes_on():
    path = [[0, 0], [1, 1], [2, 2], [2, 3]]
    assert stop_indices(path, [(1, 1), (9, 9)]) == [1]
    walk = Walk(path, [(1, 1)], pause=0.5)
    assert walk.advance(1.0, speed=1.0) == [1] and walk.holding
    assert walk.advance(0.4, speed=1.0) == [] and walk.cell == (1, 1)
    assert walk.advance(0.1 + 1.0, speed=1.0) == [2]
    assert not walk.holding
    assert stop_pause(4.0) == 1.0 and stop_pause(16.0) == 0.5 and stop_pause(1000.0) == 0.15


def test_stop_indices_follow_the_stops_in_order():
    path = [[0, 0], [1, 1], [0, 0], [1, 1], [2, 2]]
    assert stop_indices(path, [(1, 1), (1, 1), (2, 2)]) == [1, 1, 4]
    assert stop_indices(path, [(0, 0), (1, 1)]) == [0, 1]


def test_trail_legs_change_colour_after_each_early_stop():
    colours = trail_colours(6, [2, 4])
    assert colours.shape == (6, 2, 3) and colours.dtype == np.uint8
    legs = [tuple(colours[i, 0]) for i in range(6)]
    assert legs[0] == legs[1] != legs[2] == legs[3] != legs[4] == legs[5]
    np.testing.assert_array_equal(colours[:, 0], colours[:, 1])
    assert (trail_colours(3, []) == trail_colours(3, [])[0]).all()
