"""Goals as robots use them (docs/design.md §10.4): several goals, a tolerance, the nearest
reachable cell, and many starts from one wave (``plan_many``)."""

import math

import numpy as np
import pytest
from coresupport import cell_costs, cost_to_goal, nd_cases, path_cost, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import NeuralField, exact_distance, plan, plan_many

SETTINGS = settings(max_examples=25, deadline=None)


@SETTINGS
@given(
    case=nd_cases(ndims=(1, 2, 3), cells=4),
    engine=st.sampled_from(["exact", "relaxation", "field", "astar"]),
    data=st.data(),
)
def test_with_several_goals_the_robot_walks_to_the_cheapest(case, engine, data):
    free, periodic, start, *goals = case
    cost = data.draw(cell_costs(free.shape, whole=True, top=3, blocked=0.05))
    for c in (start, *goals):
        cost[c] = 1.0
    kernel = preset_kernel("chebyshev", free.ndim)
    want = cost_to_goal(free, None, kernel, periodic=periodic, cell_cost=cost, goals=goals)
    np.testing.assert_array_equal(exact_distance(free, goals, cost=cost, periodic=periodic), want)
    r = plan(free, start, goals, cost=cost, periodic=periodic, engine=engine)
    assert r.reached == math.isfinite(want[start])
    if r.reached:
        assert tuple(r.path[-1]) in goals and r.cost == want[start]
        assert r.cost == path_cost(r.path, kernel, cost)


def test_the_field_sends_one_disturbance_from_each_goal():
    field = NeuralField(np.ones(7, dtype=bool), [(0,), (6,)])
    field.run(4)
    assert field.lta.tolist() == [4.0, 3.0, 2.0, 1.0, 2.0, 3.0, 4.0]
    assert field.goals == ((0,), (6,)) and field.goal == (0,)
    r = plan(np.ones(7, dtype=bool), (2,), [(0,), (6,)], engine="field")
    assert r.path.tolist() == [[2], [1], [0]] and r.ticks == 3


def test_goal_tolerance_ends_the_walk_within_that_distance():
    free = np.ones((1, 10), dtype=bool)
    r = plan(free, (0, 0), (0, 9), goal_tolerance=3)
    assert r.reached and r.path.tolist() == [[0, c] for c in range(7)] and r.cost == 6.0
    assert plan(free, (0, 0), (0, 9), goal_tolerance=2.5).stop == (0, 7)
    # wrapped on a periodic axis: (0, 1) is 2 cells from (0, 9) across the seam
    ring = plan(free, (0, 3), (0, 9), goal_tolerance=2, periodic=(False, True))
    assert ring.reached and ring.stop == (0, 1) and ring.cost == 2.0
    assert plan(free, (0, 8), (0, 9), goal_tolerance=1).path.tolist() == [[0, 8]]
    routed = plan(free, (0, 0), (0, 9), goal_tolerance=3, engine="astar")
    assert routed.reached and routed.stop == (0, 6) and routed.cost == 6.0
    with pytest.raises(ValueError, match=r"^goal_tolerance must be >= 0"):
        plan(free, (0, 0), (0, 9), goal_tolerance=-1)
    with pytest.raises(ValueError, match=r"^goal_tolerance must be a real number"):
        plan(free, (0, 0), (0, 9), goal_tolerance="near")


def test_nearest_reachable_walks_to_the_cell_nearest_an_unreachable_goal():
    free = np.ones((5, 9), dtype=bool)
    free[:, 5] = False  # a wall: the goal's side cannot be reached
    r = plan(free, (2, 0), (1, 8), nearest_reachable=True)
    assert not r.reached and r.stop == (1, 4)
    assert r.reason == (
        "goal (1, 8) is not reachable from start; walked to the reachable cell (1, 4) "
        "nearest to it (4 cells away)"
    )
    assert r.cost == exact_distance(free, (1, 4))[2, 0]
    assert plan(free, (2, 0), (1, 8)).reason == "goal is not reachable from start"
    # a goal on an obstacle (nav2's "goal in a lethal cell") is accepted with it
    on_wall = plan(free, (2, 0), (3, 5), nearest_reachable=True)
    assert on_wall.stop == (3, 4) and not on_wall.reached
    with pytest.raises(ValueError, match=r"^goal \(3, 5\) is on an obstacle"):
        plan(free, (2, 0), (3, 5))
    # within the tolerance, the detour counts as arriving
    near = plan(free, (2, 0), (3, 5), nearest_reachable=True, goal_tolerance=1)
    assert near.reached and near.reason is None and near.stop == (3, 4)
    assert near.warnings and near.warnings[0].startswith("goal_tolerance: goal (3, 5) is not")


def test_nearest_reachable_follows_one_way_moves_and_several_goals():
    free = np.ones((1, 7), dtype=bool)
    right_only = [[None, None, None], [None, 0, 1], [None, None, None]]
    free[0, 5] = False
    r = plan(free, (0, 3), [(0, 0), (0, 6)], metric=right_only, nearest_reachable=True)
    # (0, 1) is nearer to a goal but only cells to the right can be reached
    assert r.stop == (0, 4) and not r.reached and r.reason.startswith("no goal is")


@SETTINGS
@given(
    case=nd_cases(ndims=(2, 3), cells=6, max_cells=700),
    engine=st.sampled_from(["exact", "field", "relaxation"]),
    metric=st.sampled_from(["chebyshev", "diagonal"]),
    data=st.data(),
)
def test_plan_many_gives_each_start_what_a_separate_plan_gives(case, engine, metric, data):
    free, periodic, goal, *starts = case
    cost = data.draw(cell_costs(free.shape, whole=True, top=3, blocked=0.0))
    options = dict(cost=cost, periodic=periodic, engine=engine, metric=metric)
    many = plan_many(free, starts, goal, **options)
    assert len(many) == len(starts)
    for s, r in zip(starts, many, strict=True):
        one = plan(free, s, goal, **options)
        assert (r.reached, r.cost, r.reason, r.stop) == (
            one.reached,
            one.cost,
            one.reason,
            one.stop,
        )
        np.testing.assert_array_equal(r.path, one.path)
        if r.reached and engine == "field":
            assert r.ticks >= one.ticks  # the shared wave ran to the farthest start


def test_plan_many_shares_one_read_only_lta_and_checks_every_start():
    free = np.ones((4, 4), dtype=bool)
    free[1, 1] = False
    rs = plan_many(free, [(0, 0), (3, 3), (0, 3)], (3, 0), engine="field")
    assert [r.cost for r in rs] == [3.0, 3.0, 3.0] and all(r.reached for r in rs)
    assert rs[0].lta is rs[1].lta or np.shares_memory(rs[0].lta, rs[1].lta)
    assert not rs[0].lta.flags.writeable
    assert {r.ticks for r in rs} == {4}
    with pytest.raises(ValueError, match=r"^starts\[1\] \(1, 1\) is on an obstacle"):
        plan_many(free, [(0, 0), (1, 1)], (3, 0))
    with pytest.raises(ValueError, match=r"^starts must be a non-empty list of cells"):
        plan_many(free, [], (3, 0))
    with pytest.raises(TypeError, match="unexpected keyword argument 'speed'"):
        plan_many(free, [(0, 0)], (3, 0), speed=3)
