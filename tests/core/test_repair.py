"""neurofield.core.IncrementalDistance (the support/lower repair): after any sequence of edits the
repaired distances are the distances a search from scratch (core.exact_distance) finds."""

import math

import numpy as np
import pytest
from coresupport import cell_costs, grids, kernels, nd_cases
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import METRIC_PRESETS, IncrementalDistance, exact_distance

# the repair's tuning defaults, as the class publishes them
REPAIR_LIMIT = IncrementalDistance.REPAIR_LIMIT
REPAIR_STEP = IncrementalDistance.REPAIR_STEP
REPAIR_STEP_MIN = IncrementalDistance.REPAIR_STEP_MIN


@st.composite
def edits(draw, shape, keep, count=6):
    """A few edits: each flips a random rectangle (or scattered cells) to blocked or free,
    never blocking the cells in ``keep``."""
    out = []
    for _ in range(draw(st.integers(1, count))):
        seed = draw(st.integers(0, 2**32 - 1))
        rng = np.random.default_rng(seed)
        mask = np.zeros(shape, dtype=bool)
        if draw(st.booleans()):
            lo = [int(rng.integers(0, n)) for n in shape]
            hi = [int(rng.integers(a, n)) + 1 for a, n in zip(lo, shape, strict=True)]
            mask[tuple(slice(a, b) for a, b in zip(lo, hi, strict=True))] = True
        else:
            mask = rng.random(shape) < draw(st.floats(0.0, 0.3))
        out.append((mask, draw(st.booleans())))
    return out


def apply(free, mask, blocked, keep):
    free = free.copy()
    free[mask] = not blocked
    for cell in keep:
        free[cell] = True
    return free


def same(got, want, exact):
    assert np.array_equal(np.isinf(got), np.isinf(want))
    if exact:
        np.testing.assert_array_equal(got, want)
    else:
        np.testing.assert_allclose(got, want, rtol=1e-12)


@settings(max_examples=150, deadline=None)
@given(
    grid=grids(cells=1, max_side=24, max_density=0.45),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_repaired_distances_equal_a_search_from_scratch(grid, metric, corner_cutting, data):
    free, goal = grid
    field = IncrementalDistance(free, goal, metric=metric, corner_cutting=corner_cutting)
    # repairs that give up (limit 0: search at once; a small one: part way) or never do
    field.repair_limit = data.draw(st.sampled_from([*REPAIR_LIMIT.values(), 0.0, 0.05, math.inf]))
    # ... and ones projecting their first phase's total every few checks (early give-ups)
    field.repair_step_min = data.draw(st.sampled_from([REPAIR_STEP_MIN, 1, 5]))
    for mask, blocked in data.draw(edits(free.shape, [goal])):
        free = apply(free, mask, blocked, [goal])
        field.update(free=free)
        assert field.wasted == 0 or field.searched
        if field.repair_limit == math.inf:
            assert not field.searched
        want = exact_distance(free, goal, metric=metric, corner_cutting=corner_cutting)
        same(field.distance, want, exact=True)


@settings(max_examples=80, deadline=None)
@given(case=nd_cases(cells=1, ndims=(1, 2, 3, 4), max_cells=400), data=st.data())
def test_repairs_in_n_d_and_on_tori(case, data):
    free, periodic, goal = case
    metric = data.draw(st.sampled_from(METRIC_PRESETS))
    corner_cutting = data.draw(st.booleans())
    kw = {"metric": metric, "corner_cutting": corner_cutting, "periodic": periodic}
    field = IncrementalDistance(free, goal, **kw)
    for mask, blocked in data.draw(edits(free.shape, [goal], count=4)):
        free = apply(free, mask, blocked, [goal])
        field.update(free=free)
        same(field.distance, exact_distance(free, goal, **kw), exact=True)


@settings(max_examples=60, deadline=None)
@given(grid=grids(cells=1, max_side=16, max_density=0.35), kernel=kernels(), data=st.data())
def test_repairs_with_custom_kernels(grid, kernel, data):
    free, goal = grid
    field = IncrementalDistance(free, goal, metric=kernel)
    for mask, blocked in data.draw(edits(free.shape, [goal], count=3)):
        free = apply(free, mask, blocked, [goal])
        field.update(free=free)
        same(field.distance, exact_distance(free, goal, metric=kernel), exact=False)


@settings(max_examples=80, deadline=None)
@given(
    grid=grids(cells=1, max_side=20, max_density=0.3),
    metric=st.sampled_from(METRIC_PRESETS),
    data=st.data(),
)
def test_repairs_after_cost_changes(grid, metric, data):
    free, goal = grid
    cost = data.draw(cell_costs(free.shape))
    cost[goal] = 1.0
    field = IncrementalDistance(free, goal, metric=metric, cost=cost)
    for _ in range(data.draw(st.integers(1, 4))):
        new = data.draw(cell_costs(free.shape))
        region = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1))).random(free.shape)
        cost = np.where(region < data.draw(st.floats(0.0, 0.5)), new, cost)
        cost[goal] = 1.0
        field.update(cost=cost)
        same(field.distance, exact_distance(free, goal, metric=metric, cost=cost), exact=True)


@settings(max_examples=80, deadline=None)
@given(
    grid=grids(cells=3, max_side=20, max_density=0.4),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
)
def test_moving_the_goal_and_several_goals(grid, metric, corner_cutting):
    free, a, b, c = grid
    kw = {"metric": metric, "corner_cutting": corner_cutting}
    field = IncrementalDistance(free, a, **kw)
    for goal in (b, [a, c], [c], a):
        field.update(goal=goal)
        same(field.distance, exact_distance(free, goal, **kw), exact=True)


def test_a_door_closing_and_opening():
    free = np.ones((5, 9), dtype=bool)
    free[:, 4] = False
    free[2, 4] = True  # the door
    field = IncrementalDistance(free, (2, 0))
    assert field.distance_at((2, 8)) == 8.0
    free[2, 4] = False
    field.update(free=free)
    assert math.isinf(field.distance_at((2, 8)))
    assert np.isinf(field.distance[:, 4:]).all() and np.isfinite(field.distance[:, :4]).all()
    free[0, 4] = True
    field.update(free=free)
    assert field.distance_at((2, 8)) == 8.0 and field.distance_at((0, 4)) == 4.0


def test_an_edit_changing_nothing_pops_nothing():
    free = np.ones((6, 6), dtype=bool)
    field = IncrementalDistance(free, (0, 0))
    assert field.update(free=free) == 0 and field.popped == 0 and not field.searched
    # a blocked cell nobody's shortest way needs (the farthest corner): nothing to redo
    free[5, 5] = False
    assert field.update(free=free) == 0 and not field.searched
    np.testing.assert_array_equal(field.distance, exact_distance(free, (0, 0)))


def test_bad_edits_name_the_argument_and_change_nothing():
    free = np.ones((4, 4), dtype=bool)
    field = IncrementalDistance(free, (0, 0))
    before = field.distance
    blocked = free.copy()
    blocked[0, 0] = False
    with pytest.raises(ValueError, match="goal"):
        field.update(free=blocked)
    with pytest.raises(ValueError, match="free must have shape"):
        field.update(free=np.ones((3, 3), dtype=bool))
    with pytest.raises(ValueError, match="cost"):
        field.update(cost=np.ones((4, 4)))
    np.testing.assert_array_equal(field.distance, before)


def test_a_repair_past_its_limit_searches_from_scratch():
    free = np.ones((30, 30), dtype=bool)
    field = IncrementalDistance(free, (0, 0))
    free[1:, 1] = False  # every cell right of the wall gets dearer: ~29 x 28 cells change
    field.repair_limit = 0.1
    assert field.update(free=free) == 30 * 30 - 29 and field.searched
    np.testing.assert_array_equal(field.distance, exact_distance(free, (0, 0)))
    free[1:, 1] = True
    field.repair_limit = math.inf
    assert field.update(free=free) > 0.1 * 900 and not field.searched
    np.testing.assert_array_equal(field.distance, exact_distance(free, (0, 0)))


def test_a_repair_cutting_off_much_of_the_map_gives_up_at_a_projection():
    # a wall across the map next to the goal, one door at its end: every cell behind it
    # gets dearer.  At the first projections (every REPAIR_STEP of the free cells checked)
    # the queue is the wall's width, each cell of it carrying on to the far edge: far past
    # the limit, so the repair searches then, long before it has checked the limit's worth
    side = 240
    free = np.ones((side, side), dtype=bool)
    goal = (0, side // 2)
    field = IncrementalDistance(free, goal)
    free[3, 1:] = False
    assert field.update(free=free) == free.size - (side - 1) and field.searched
    n_free = np.count_nonzero(free)
    step = max(int(REPAIR_STEP * n_free), REPAIR_STEP_MIN)
    limit = REPAIR_LIMIT["bfs"] * n_free
    assert field.wasted in (step, 2 * step) and field.wasted < limit / 2
    np.testing.assert_array_equal(field.distance, exact_distance(free, goal))
    # the same edit undone lowers the cells (phase 1 checks nothing): a repair
    free[3, 1:] = True
    assert field.update(free=free) > 0 and not field.searched and field.wasted == 0
    np.testing.assert_array_equal(field.distance, exact_distance(free, goal))
    # a small edit is repaired (no projection passes the limit)
    free[100:104, 100:104] = False
    assert field.update(free=free) < 1000 and not field.searched and field.wasted == 0
    np.testing.assert_array_equal(field.distance, exact_distance(free, goal))


QUEUES = {
    # (metric, cost top, whole costs): the phase-2 queue the repair runs on
    "bfs": ("chebyshev", None, True),
    "buckets": ("octile", 5, False),
    "heap": ("manhattan", 500, True),
}


@settings(max_examples=60, deadline=None)
@given(
    grid=grids(cells=3, max_side=18, max_density=0.35),
    queue=st.sampled_from(sorted(QUEUES)),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_every_queue_repairs_mixed_edits_exactly(grid, queue, corner_cutting, data):
    # cells blocked and freed, costs changed and goals moved in one update: the BFS queue,
    # the bucket queue and the heap each give what a search from scratch gives, float for float
    free, a, b, c = grid
    metric, top, whole = QUEUES[queue]
    cost = None if top is None else data.draw(cell_costs(free.shape, whole=whole, top=top))
    goal = [a]
    if cost is not None:
        cost[a] = cost[b] = cost[c] = 1.0
    kw = {"metric": metric, "corner_cutting": corner_cutting}
    field = IncrementalDistance(free, goal, cost=cost, **kw)
    field.repair_limit = math.inf
    for mask, blocked in data.draw(edits(free.shape, [a, b, c], count=4)):
        free = apply(free, mask, blocked, [a, b, c])
        goal = data.draw(st.sampled_from([[a], [b], [a, c], [c, b]]))
        if cost is not None:
            new = data.draw(cell_costs(free.shape, whole=whole, top=top))
            cost = np.where(mask, new, cost)
            cost[a] = cost[b] = cost[c] = 1.0
        field.update(free=free, goal=goal, cost=cost)
        assert not field.searched
        want = exact_distance(free, goal, cost=cost, **kw)
        same(field.distance, want, exact=True)
    highest = cost[free & np.isfinite(cost)].max(initial=1.0) if cost is not None else 1.0
    expect = "buckets" if queue == "heap" and highest <= 64 else queue
    assert field.queue == expect


def test_freeing_a_cell_next_to_the_goal_lowers_the_way_behind_it():
    free = np.zeros((3, 7), dtype=bool)
    free[1, :] = True
    free[0, :] = True
    free[1, 1] = False  # the short way along row 1 is shut next to the goal (1, 0)
    field = IncrementalDistance(free, (1, 0), metric="manhattan")
    assert field.distance[1].tolist() == [0.0, math.inf, 4.0, 5.0, 6.0, 7.0, 8.0]
    free[1, 1] = True
    assert field.set_cells([(1, 1)], blocked=False) > 0 and not field.searched
    assert field.distance[1].tolist() == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    np.testing.assert_array_equal(field.distance, exact_distance(free, (1, 0), metric="manhattan"))


@pytest.mark.parametrize("metric", METRIC_PRESETS)
def test_closing_the_only_door_and_moving_the_goal_through_it(metric):
    free = np.ones((5, 9), dtype=bool)
    free[:, 4] = False
    free[2, 4] = True  # the only door
    field = IncrementalDistance(free, (2, 0), metric=metric, corner_cutting=False)
    field.set_cells([(2, 4)], blocked=True)
    free[2, 4] = False
    assert np.isinf(field.distance[:, 4:]).all()
    np.testing.assert_array_equal(
        field.distance, exact_distance(free, (2, 0), metric=metric, corner_cutting=False)
    )
    # the goal moves behind the closed door: the other side becomes the reachable one
    field.update(goal=(2, 8))
    assert np.isinf(field.distance[:, :5]).all() and field.distance_at((2, 8)) == 0.0
    np.testing.assert_array_equal(
        field.distance, exact_distance(free, (2, 8), metric=metric, corner_cutting=False)
    )
    # the door opens and the goal comes back, in one update
    free[2, 4] = True
    field.update(free=free, goal=(2, 0))
    np.testing.assert_array_equal(
        field.distance, exact_distance(free, (2, 0), metric=metric, corner_cutting=False)
    )


def test_a_goal_freed_in_the_same_update_and_a_goal_dropped():
    free = np.ones((4, 6), dtype=bool)
    free[:, 3] = False
    field = IncrementalDistance(free, [(0, 0), (3, 5)])
    free[0, 3] = True  # a door in the wall, and a goal put on it
    field.update(free=free, goal=[(0, 0), (0, 3)])
    np.testing.assert_array_equal(field.distance, exact_distance(free, [(0, 0), (0, 3)]))
    assert field.distance_at((0, 3)) == 0.0 and field.distance_at((3, 5)) == 3.0


@settings(max_examples=60, deadline=None)
@given(case=nd_cases(cells=1, ndims=(1, 2, 3), max_cells=300), data=st.data())
def test_set_cells_repairs_as_update_does(case, data):
    # set_cells writes only the cells it is given (ghosts of wrapped axes too)
    free, periodic, goal = case
    kw = {"metric": data.draw(st.sampled_from(METRIC_PRESETS)), "periodic": periodic}
    kw["corner_cutting"] = data.draw(st.booleans())
    field = IncrementalDistance(free, goal, **kw)
    for mask, blocked in data.draw(edits(free.shape, [goal], count=4)):
        cells = [c for c in np.argwhere(mask) if tuple(c) != goal]
        field.set_cells(cells, blocked=blocked)
        free = apply(free, mask, blocked, [goal])
        np.testing.assert_array_equal(field.free, free)
        same(field.distance, exact_distance(free, goal, **kw), exact=True)


def test_set_cells_rejects_cells_off_the_grid_and_blocking_a_goal():
    field = IncrementalDistance(np.ones((3, 3), dtype=bool), (1, 1))
    before = field.distance
    with pytest.raises(ValueError, match=r"cells: \(3, 0\) is outside the grid \(3, 3\)"):
        field.set_cells([(0, 0), (3, 0)], blocked=True)
    with pytest.raises(ValueError, match=r"goal \(1, 1\) is on a blocked cell"):
        field.set_cells([(1, 1)], blocked=True)
    np.testing.assert_array_equal(field.distance, before)
    assert field.free.all()


def test_a_repair_visits_only_around_what_changed():
    # a 4 x 4 box dropped far from the way of most cells: the work is the cells whose
    # distance changed and their neighbours, not the map
    free = np.ones((200, 200), dtype=bool)
    field = IncrementalDistance(free, (100, 100))
    free[150:154, 100:104] = False
    popped = field.update(free=free)
    want = exact_distance(free, (100, 100))
    changed = int(np.count_nonzero(want != exact_distance(np.ones_like(free), (100, 100))))
    np.testing.assert_array_equal(field.distance, want)
    assert 0 < popped <= 3 * changed + 9 * 16 and popped < free.size / 50
