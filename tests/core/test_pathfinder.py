"""PathFinder: one map, many queries; jump tables and landmarks against the Dijkstra reference."""

import math
import re
import threading
from pathlib import Path

import numpy as np
import pytest
from coresupport import cost_to_goal, grids, kernels, nd_cases, periodic_flags, preset_kernel
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import METRIC_PRESETS, PathFinder, metric_kernel, plan

# private kernels, each checked against its reference below
from neurofield.core._jps import jps_run, jump_tables, landmark_slack
from neurofield.core._lattice import Lattice
from neurofield.core._pathfinder import build_landmarks
from neurofield.core.maps import length_matches, read_movingai_map, read_movingai_scen
from test_astar import kernel_path_cost
from test_plan import assert_legal

DATA = Path(__file__).parents[1] / "data" / "movingai"
OCTILE = preset_kernel("octile", 2)


def same_result(a, b):
    """Two PlanResults say the same (paths compared cell for cell)."""
    assert (a.reached, a.reason, a.engine, a.ticks, a.stop, a.replans) == (
        b.reached,
        b.reason,
        b.engine,
        b.ticks,
        b.stop,
        b.replans,
    )
    assert a.cost == b.cost and a.path.tolist() == b.path.tolist()
    assert a.lta is None and b.lta is None and a.path.dtype == b.path.dtype == np.int64


def check_octile_path(free, start, goal, r):
    """``r`` is an optimal legal MovingAI-rule path (or says unreachable), by Dijkstra."""
    dist = cost_to_goal(free, goal, OCTILE, corner_cutting=False)
    if math.isinf(dist[start]):
        assert not r.reached and r.reason == "goal is not reachable from start"
        assert r.path.tolist() == [list(start)] and r.cost == 0.0
        return
    assert r.reached and tuple(r.path[0]) == start and r.stop == goal
    assert r.cost == pytest.approx(dist[start], rel=1e-12, abs=1e-12)
    assert r.cost == pytest.approx(kernel_path_cost(r.path, OCTILE, free.shape), rel=1e-12)
    assert_legal(r.path, free, OCTILE, False)


@settings(max_examples=250, deadline=None)
@given(
    grid=grids(cells=3, max_side=28, max_density=0.6),
    landmarks=st.integers(0, 4),
)
def test_jump_tables_and_landmarks_keep_jump_point_search_optimal(grid, landmarks):
    """MovingAI's rule on random maps (unreachable goals, start == goal, blocked corners):
    the finder's jump point search (tables, and 0-4 landmarks, one possibly sitting on
    the goal) finds Dijkstra's cost on a legal path; with no landmarks the very path of
    plan's table-less search."""
    free, goal, start, other = grid
    finder = PathFinder(free, metric="octile", corner_cutting=False, landmarks=landmarks)
    assert finder.landmarks == landmarks
    for a, b in ((start, goal), (goal, start), (start, start), (other, goal)):
        r = finder.plan(a, b)
        check_octile_path(free, a, b, r)
        if landmarks == 0:
            same_result(r, plan(free, a, b, metric="octile", corner_cutting=False, engine="astar"))


@settings(max_examples=120, deadline=None)
@given(grid=grids(cells=2, max_side=30, max_density=0.5))
def test_long_straight_scans_read_the_tables_like_the_grid(grid):
    """Open rooms and corridors longer than the cell-by-cell part of a scan (8 cells):
    the table read ends where the scan would, goal on the ray or not."""
    free, goal, start = grid
    free = free | (np.indices(free.shape).sum(axis=0) % 11 != 0)  # mostly open, some walls
    free[goal] = free[start] = True
    lat = Lattice(free, (False, False), False)
    tables = jump_tables(lat.pfree, *lat.shape)
    scan = jps_run(lat, start, goal)
    read = jps_run(lat, start, goal, tables)
    assert scan[2] == read[2]  # the same jump points expanded
    if scan[0] is None:
        assert read[0] is None
    else:
        assert scan[0].tolist() == read[0].tolist() and scan[1].tolist() == read[1].tolist()


def test_jump_tables_hold_the_scan_length_to_a_forced_neighbour_or_the_wall():
    free = np.array(
        [
            [True, True, True, True, True],
            [True, False, True, True, True],
            [True, True, True, False, True],
        ]
    )
    lat = Lattice(free, (False, False), False)
    tables = jump_tables(lat.pfree, 3, 5)
    right = lat.view(tables[:, 2]).tolist()
    # a cell has a forced neighbour when a side cell is free and the one behind it is
    # blocked (off the grid counts as blocked): (0, 2) has (1, 2) below and (1, 1) behind;
    # (0, 3) runs on to the wall in 2 cells; obstacles hold 0
    assert right == [[0, 1, 0, -2, -1], [0, 0, 2, 1, 0], [0, 1, 0, 0, -1]]


@settings(max_examples=60, deadline=None)
@given(
    grid=grids(cells=2, max_side=18, max_density=0.45),
    metric=st.sampled_from(METRIC_PRESETS),
    corner_cutting=st.booleans(),
    data=st.data(),
)
def test_a_finder_answers_what_plan_answers_for_every_metric(grid, metric, corner_cutting, data):
    free, goal, start = grid
    periodic = data.draw(periodic_flags(free.shape))
    cost = data.draw(st.sampled_from([None, "random"]))
    if cost == "random":
        rng = np.random.default_rng(data.draw(st.integers(0, 99)))
        cost = rng.integers(1, 4, free.shape).astype(float)
        cost[rng.random(free.shape) < 0.1] = np.inf
        cost[start] = cost[goal] = 1.0
    kw = {"metric": metric, "corner_cutting": corner_cutting, "periodic": periodic, "cost": cost}
    finder = PathFinder(free, **kw)
    for goals in (goal, [goal, start]):
        same_result(finder.plan(start, goals), plan(free, start, goals, engine="astar", **kw))


def test_maps_too_big_for_jump_tables_or_landmarks_scan_and_get_the_same_paths(monkeypatch):
    import neurofield.core._pathfinder as pathfinder

    free = read_movingai_map(DATA / "den312d.map")
    scenarios = read_movingai_scen(DATA / "den312d.map.scen")[::16]
    with_tables = PathFinder(free, metric="octile", corner_cutting=False, landmarks=0)
    monkeypatch.setattr(pathfinder, "TABLE_MAX_CELLS", 0)
    monkeypatch.setattr(pathfinder, "LANDMARK_MAX_CELLS", 0)
    scanning = PathFinder(free, metric="octile", corner_cutting=False)
    assert with_tables.jump_tables and not scanning.jump_tables
    for s in scenarios:
        a, b = scanning.plan(s.start, s.goal), with_tables.plan(s.start, s.goal)
        same_result(a, b)
        same_result(
            a, plan(free, s.start, s.goal, metric="octile", corner_cutting=False, engine="astar")
        )
    assert scanning.landmarks == 0  # too big for landmarks: none built on the way


@settings(max_examples=50, deadline=None)
@given(
    case=nd_cases(cells=2),
    metric=st.one_of(st.sampled_from(METRIC_PRESETS), kernels(1), kernels(3)),
    corner_cutting=st.booleans(),
)
def test_a_finder_in_n_d_and_on_tori_answers_what_plan_answers(case, metric, corner_cutting):
    free, periodic, goal, start = case
    if not isinstance(metric, str) and metric.ndim != free.ndim:
        metric = "octile"
    kw = {"metric": metric, "corner_cutting": corner_cutting, "periodic": periodic}
    finder = PathFinder(free, **kw)
    for a, b in ((start, goal), (goal, start)):
        r = finder.plan(a, b)
        same_result(r, plan(free, a, b, engine="astar", **kw))
        kernel = metric_kernel(metric, free.ndim)
        want = cost_to_goal(free, b, kernel, corner_cutting, periodic)[a]
        assert r.reached == math.isfinite(want)
        if r.reached:
            assert r.cost == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_the_finder_keeps_its_own_copy_of_the_map():
    free = np.ones((4, 6), dtype=bool)
    cost = np.ones((4, 6))
    finder = PathFinder(free, metric="octile", corner_cutting=False)
    priced = PathFinder(free, metric="octile", cost=cost)
    free[:, 3] = False  # a wall after the fact
    cost[:, 3] = 50.0
    assert finder.plan((0, 0), (0, 5)).cost == 5.0
    assert priced.plan((0, 0), (0, 5)).cost == 5.0
    assert not finder.free.flags.writeable
    with pytest.raises(ValueError):
        finder.free[0, 0] = False


@pytest.mark.parametrize(
    ("kw", "query", "named"),
    [
        ({"landmarks": -1}, None, "landmarks must be >= 0"),
        ({"landmarks": "many"}, None, "landmarks must be an integer"),
        ({"metric": "nope"}, None, "metric"),
        ({}, ((1, 1), (0, 0)), "start (1, 1) is on an obstacle"),
        ({}, ((0, 0), (9, 0)), "goal (9, 0) is outside the 2 x 3 grid"),
        ({}, ((0, 0), [(0, 2), (1, 1)]), "goal[1] (1, 1) is on an obstacle"),
    ],
)
def test_bad_input_is_refused_naming_the_argument(kw, query, named):
    free = np.array([[True, True, True], [True, False, True]])
    with pytest.raises(ValueError, match=re.escape(named)):
        finder = PathFinder(free, **{"metric": "octile", "corner_cutting": False, **kw})
        finder.plan(*(query or ((0, 0), (0, 0))))


def test_auto_builds_landmarks_once_queries_searched_the_map_several_times():
    free = read_movingai_map(DATA / "den312d.map")
    scenarios = read_movingai_scen(DATA / "den312d.map.scen")
    finder = PathFinder(free, metric="octile", corner_cutting=False)
    assert finder.landmarks == 0
    for s in scenarios:
        assert length_matches(finder.plan(s.start, s.goal).cost, s), s
    assert finder.landmarks == 8  # the long queries expanded > 4 jump points per free cell
    never = PathFinder(free, metric="octile", corner_cutting=False, landmarks=0)
    for s in scenarios[-40:]:
        assert never.plan(s.start, s.goal).cost == finder.plan(s.start, s.goal).cost
    assert never.landmarks == 0


def test_landmarks_on_a_maze_match_every_published_length():
    free = read_movingai_map(DATA / "maze512-1-0.map")
    finder = PathFinder(free, metric="octile", corner_cutting=False, landmarks=8)
    assert finder.landmarks == 8
    for s in read_movingai_scen(DATA / "maze512-1-0.map.scen")[::12]:
        r = finder.plan(s.start, s.goal)
        assert length_matches(r.cost, s), (s.start, s.goal, r.cost, s.length_text)


def test_landmarks_are_exact_distances_from_cells_far_apart():
    free = np.ones((5, 9), dtype=bool)
    free[1:4, 4] = False
    lat = Lattice(free, (False, False), False)
    marks = build_landmarks(lat, metric_kernel("octile"), 2)
    picks = [tuple(lat.cells(np.flatnonzero(marks[:, k] == 0.0))[0]) for k in range(2)]
    assert {c[1] for c in picks} == {0, 8}  # the two far ends, one each side of the wall
    for k, cell in enumerate(picks):
        want = cost_to_goal(free, cell, OCTILE, corner_cutting=False)
        np.testing.assert_allclose(lat.view(marks[:, k]), want, rtol=1e-12)
    assert 0 < landmark_slack(marks) < 1e-6


def test_threads_share_a_finder_while_it_builds_its_landmarks():
    free = read_movingai_map(DATA / "den312d.map")
    scenarios = read_movingai_scen(DATA / "den312d.map.scen")
    finder = PathFinder(free, metric="octile", corner_cutting=False)
    bad = []

    def run(part):
        for s in part:
            if not length_matches(finder.plan(s.start, s.goal).cost, s):
                bad.append(s)

    threads = [threading.Thread(target=run, args=(scenarios[i::3],)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert bad == [] and finder.landmarks == 8
