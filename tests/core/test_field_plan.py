"""``plan_on_field`` climbs a running field as it stands, and ``NeuralField.climb`` walks the
path the controller climbs (the same tie rule), cell for cell."""

from __future__ import annotations

import numpy as np
import pytest
from coresupport import cell_costs, grids
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import NeuralField, plan, plan_on_field


def climbs(field, start, goal, limit):
    """The cells of repeated ``climb`` steps from ``start`` (each knowing where it came from)."""
    cell, before, out = start, None, [start]
    while cell != goal and len(out) <= limit:
        nxt = field.climb(cell, came_from=before)
        if nxt is None:
            break
        before, cell = cell, nxt
        out.append(cell)
    return out


@settings(max_examples=80, deadline=None)
@given(grid=grids(cells=2, max_side=16, max_density=0.3), data=st.data())
def test_climbing_the_field_walks_the_path_plan_climbs_on_it(grid, data):
    free, goal, start = grid
    metric = data.draw(st.sampled_from(["chebyshev", "diagonal"]))
    cost = data.draw(st.none() | cell_costs(free.shape, top=4, blocked=0.0))
    field = NeuralField(free, goal, metric=metric, cost=cost)
    r = plan_on_field(field, start)
    if not r.reached:
        assert r.reason == "goal is not reachable from start"
        return
    field.run(data.draw(st.integers(0, 12)))  # ticks after the start fired change no tie
    walked = climbs(field, start, goal, free.size)
    assert walked == [tuple(c) for c in r.path.tolist()]
    fresh = plan(free, start, goal, metric=metric, cost=cost, engine="field")
    np.testing.assert_array_equal(r.path, fresh.path)
    assert r.cost == fresh.cost and r.engine == "field"


def test_an_open_field_climb_takes_the_tied_move_nearest_the_goal():
    """Around a wall from (0, 9) to (9, 0) a left and a down-left step tie at the start;
    the tie rule takes the diagonal (nearer the goal), where ``climb`` took the first in
    move order and ran along the top edge (issue 24, defect 1)."""
    free = np.ones((10, 10), dtype=bool)
    free[5, 2:] = False  # a wall: the hop field ties rows 0-4 around it
    field = NeuralField(free, (9, 0))
    field.run(30)
    r = plan(free, (0, 9), (9, 0))
    assert climbs(field, (0, 9), (9, 0), 100) == [tuple(c) for c in r.path.tolist()]
    assert field.climb((0, 9)) == (1, 8)


def test_plan_on_field_reads_the_tick_it_has_reached_and_runs_on_when_it_must():
    free = np.ones((3, 6), dtype=bool)
    field = NeuralField(free, (1, 0))
    r = plan_on_field(field, (1, 5))
    assert field.tick == r.ticks == 6 and r.path.tolist()[-1] == [1, 0]
    field.run(9)
    r = plan_on_field(field, (1, 5))
    assert field.tick == r.ticks == 15 and r.cost == 5.0
    noisy = NeuralField(free, (1, 0), lta_noise_bits=4)  # state LTA noise in the field
    with pytest.raises(ValueError, match=r"^lta_noise_bits: the field carries state LTA noise"):
        plan_on_field(noisy, (1, 5), lta_noise_bits=4, lta_noise_model="readout")
    with pytest.raises(ValueError, match=r"^lta_noise_model: state LTA noise lives in the field"):
        plan_on_field(field, (1, 5), lta_noise_bits=4)  # a clean field has none to climb
    r = plan_on_field(noisy, (1, 5), seed=1)  # the field's own noise, climbed
    assert r.engine == "field" and r.reached
