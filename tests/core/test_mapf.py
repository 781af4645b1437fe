"""core.mapf: plans are valid by an independent check, exact on small cases, complete
(solved exactly when an exhaustive search of joint configurations finds a plan), and
LaCAM*'s sum of loss is the optimum once its search runs dry."""

from __future__ import annotations

import doctest
import heapq
import importlib
from collections import deque
from itertools import pairwise, product
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from neurofield.core.mapf import read_instance, read_scenario, solve, validate

DATA = Path(__file__).resolve().parents[1] / "data" / "mapf"
STEPS = ((0, 0), (-1, 0), (0, 1), (1, 0), (0, -1))  # wait first; d_row, d_col


def grid(rows: list[str]) -> np.ndarray:
    return np.array([[ch == "." for ch in row] for row in rows], dtype=bool)


def bfs(free, goal) -> dict:
    """Hop distances (4-connected) to ``goal``: an independent reference."""
    dist = {tuple(goal): 0}
    queue = deque([tuple(goal)])
    while queue:
        r, c = queue.popleft()
        for dr, dc in STEPS[1:]:
            n = (r + dr, c + dc)
            inside = 0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1]
            if inside and free[n] and n not in dist:
                dist[n] = dist[(r, c)] + 1
                queue.append(n)
    return dist


def joint_moves(free, config):
    """Every next configuration of ``config`` without a vertex or an edge conflict."""
    options = []
    for r, c in config:
        here = []
        for dr, dc in STEPS:
            n = (r + dr, c + dc)
            if 0 <= n[0] < free.shape[0] and 0 <= n[1] < free.shape[1] and free[n]:
                here.append(n)
        options.append(here)
    for nxt in product(*options):
        if len(set(nxt)) < len(nxt):
            continue
        swaps = any(
            nxt[i] == config[j] and nxt[j] == config[i] and i != j
            for i in range(len(config))
            for j in range(i + 1, len(config))
        )
        if not swaps:
            yield nxt


def least_loss(free, starts, goals):
    """The smallest sum of loss (agent-ticks not spent resting on one's goal) over all
    plans, by Dijkstra on joint configurations; None when no plan exists."""
    start, goal = tuple(map(tuple, starts)), tuple(map(tuple, goals))
    best = {start: 0}
    heap = [(0, start)]
    while heap:
        cost, config = heapq.heappop(heap)
        if config == goal:
            return cost
        if cost > best[config]:
            continue
        for nxt in joint_moves(free, config):
            step = sum(not (a == g and b == g) for a, b, g in zip(config, nxt, goal, strict=True))
            if cost + step < best.get(nxt, 1 << 60):
                best[nxt] = cost + step
                heapq.heappush(heap, (cost + step, nxt))
    return None


def loss_of(paths, goals) -> int:
    """The sum of loss of a plan whose agents stay on their goals after their paths."""
    horizon = max(len(p) for p in paths)
    total = 0
    for path, goal in zip(paths, goals, strict=True):
        full = list(path) + [path[-1]] * (horizon - len(path))
        total += sum(not (a == tuple(goal) and b == tuple(goal)) for a, b in pairwise(full))
    return total


def checked(free, starts, goals, **kwargs):
    """``solve``'s answer, its plan validated and its figures recomputed."""
    r = solve(free, starts, goals, **kwargs)
    if r.solved:
        check = validate(free, starts, goals, r.paths)
        assert (r.sum_of_costs, r.makespan, r.costs) == (
            check.sum_of_costs,
            check.makespan,
            check.costs,
        )
        assert r.sum_of_costs >= r.lower_bound
        assert r.gap == pytest.approx(
            r.sum_of_costs / max(r.lower_bound, 1) - 1.0 if r.lower_bound else 0.0
        )
    else:
        assert r.paths == [] and r.sum_of_costs is None and r.reason
    return r


@pytest.mark.parametrize("name", ["_fields", "_scen", "_solve", "_validate", "__init__"])
def test_docstring_examples_hold(name):
    module = importlib.import_module(
        "neurofield.core.mapf" + ("" if name == "__init__" else f".{name}")
    )
    failed, tried = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert tried > 0 and failed == 0


# -- exact small cases -------------------------------------------------------------------


@pytest.mark.parametrize("solver", ["lacam", "lacam*", "pibt"])
def test_a_corridor_swap_goes_through_the_side_pocket(solver):
    free = grid(["...", "#.#"])
    r = checked(free, [(0, 0), (0, 2)], [(0, 2), (0, 0)], solver=solver)
    assert r.solved and r.lower_bound == 4
    # one agent steps into the pocket (1, 1) and out again: 4 + 3 moves, the least possible
    assert r.sum_of_costs == 7 and r.makespan == 4
    assert any((1, 1) in p for p in r.paths)


def test_a_corridor_without_a_pocket_has_no_plan_and_the_search_proves_it():
    r = checked(grid(["..."]), [(0, 0), (0, 2)], [(0, 2), (0, 0)], solver="lacam")
    assert not r.solved
    assert r.reason.startswith("no plan exists")


@pytest.mark.parametrize("solver", ["lacam", "lacam*", "pibt"])
def test_a_full_2x2_block_rotates_in_one_tick(solver):
    free = np.ones((2, 2), dtype=bool)
    ring = [(0, 0), (0, 1), (1, 1), (1, 0)]
    r = checked(free, ring, ring[1:] + ring[:1], solver=solver)
    assert r.solved and (r.sum_of_costs, r.makespan, r.lower_bound) == (4, 1, 4)
    assert r.paths == [[a, b] for a, b in zip(ring, ring[1:] + ring[:1], strict=True)]


def test_agents_already_home_cost_nothing():
    r = checked(np.ones((3, 3), dtype=bool), [(0, 0), (2, 2)], [(0, 0), (2, 2)])
    assert r.solved and r.paths == [[(0, 0)], [(2, 2)]]
    assert (r.sum_of_costs, r.makespan, r.lower_bound, r.gap) == (0, 0, 0, 0.0)


def test_an_agent_that_leaves_its_goal_to_make_way_pays_until_it_is_back():
    # agent 1 rests on (0, 1), the only way through; it must step into the pocket and back
    free = grid(["...", "#.#"])
    r = checked(free, [(0, 0), (0, 1)], [(0, 2), (0, 1)], solver="lacam*")
    assert r.solved and r.lower_bound == 2
    assert r.costs[1] > 0 and r.paths[1][-1] == (0, 1)
    assert r.optimal and loss_of(r.paths, [(0, 2), (0, 1)]) == least_loss(
        free, [(0, 0), (0, 1)], [(0, 2), (0, 1)]
    )


# -- bad input ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("starts", "goals", "message"),
    [
        ([(0, 0), (0, 0)], [(0, 2), (2, 2)], r"starts\[1\] \(0, 0\) is also starts\[0\]"),
        ([(0, 0), (2, 0)], [(2, 2), (2, 2)], r"goals\[1\] \(2, 2\) is also goals\[0\]"),
        ([(1, 1)], [(0, 0)], r"starts\[0\] \(1, 1\) is on an obstacle"),
        ([(0, 0)], [(3, 0)], r"goals\[0\] \(3, 0\) is off the 3 x 3 map"),
        ([(0, 0)], [(0, -1)], r"goals\[0\] \(0, -1\) is off"),
        ([(0, 0)], [(0, 1), (0, 2)], "1 starts, 2 goals"),
        ([(0, 0, 1)], [(0, 1)], r"starts\[0\] must be a \(row, col\) pair"),
    ],
)
def test_bad_agents_are_refused_naming_the_argument(starts, goals, message):
    free = grid(["...", ".#.", "..."])
    with pytest.raises(ValueError, match=message):
        solve(free, starts, goals)


def test_an_unreachable_goal_names_its_agent():
    free = grid(["..#..", "..#.."])
    with pytest.raises(
        ValueError,
        match=r"goals\[1\] \(0, 4\) cannot be reached from starts\[1\] \(1, 0\) \(agent 1\)",
    ):
        solve(free, [(0, 0), (1, 0)], [(0, 1), (0, 4)])


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"time_limit": 0}, "time_limit must be a positive number"),
        ({"time_limit": float("nan")}, "time_limit must be a positive number"),
        ({"solver": "cbs"}, "solver must be one of"),
    ],
)
def test_bad_options_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        solve(np.ones((2, 2), dtype=bool), [(0, 0)], [(1, 1)], **kwargs)


def test_a_grid_that_is_not_2d_bool_is_refused():
    with pytest.raises(ValueError, match="free must be a boolean array"):
        solve(np.ones((2, 2)), [(0, 0)], [(1, 1)])
    with pytest.raises(ValueError, match="free must be a non-empty 2-D grid"):
        solve(np.ones(4, dtype=bool), [(0,)], [(1,)])


# -- the validator catches what it must ------------------------------------------------------


S, G = [(0, 0), (0, 2)], [(0, 2), (0, 0)]  # two agents swapping ends of "...", "#.#"
POCKET = [[(0, 0), (0, 1), (1, 1), (0, 1), (0, 2)], [(0, 2), (0, 2), (0, 1), (0, 0)]]


@pytest.mark.parametrize(
    ("paths", "message"),
    [
        (
            [[(0, 0), (0, 1), (0, 2)], [(0, 2), (0, 1), (0, 0)]],
            r"agents 0 and 1 are both on \(0, 1\) at tick 1",
        ),
        (
            [[(0, 0), (0, 1), (0, 2)], [(0, 2), (0, 2), (0, 1), (0, 0)]],
            r"agents 0 and 1 swap cells \(0, 1\) and \(0, 2\) between ticks 1 and 2",
        ),
        (
            [[(0, 0), (0, 2)], POCKET[1]],
            r"paths\[0\] jumps from \(0, 0\) to \(0, 2\) between ticks 0 and 1",
        ),
        (
            [[(0, 0), (1, 0), (1, 1), (0, 1), (0, 2)], POCKET[1]],
            r"paths\[0\]\[1\] \(1, 0\) is on an obstacle",
        ),
        (
            [[(0, 0), (-1, 0), (0, 0), (0, 1), (0, 2)], POCKET[1]],
            r"paths\[0\]\[1\] \(-1, 0\) is off the map",
        ),
        ([POCKET[0][1:], POCKET[1]], r"paths\[0\] starts at \(0, 1\), not at its start \(0, 0\)"),
        ([POCKET[0][:-1], POCKET[1]], r"paths\[0\] ends at \(0, 1\), not at its goal \(0, 2\)"),
        ([POCKET[0], []], r"paths\[1\] is empty"),
        ([POCKET[0]], "2 starts, 2 goals and 1 paths"),
    ],
)
def test_the_validator_refuses_broken_plans(paths, message):
    free = grid(["...", "#.#"])
    assert validate(free, S, G, POCKET).sum_of_costs == 7
    with pytest.raises(ValueError, match=message):
        validate(free, S, G, paths)


def test_the_validator_sees_an_agent_resting_on_its_goal_after_its_path():
    free = grid(["...", "#.#"])
    # agent 0 is home at tick 1 and stays there; agent 1 walks into it at tick 2
    with pytest.raises(ValueError, match=r"agents 0 and 1 are both on \(0, 1\) at tick 2"):
        validate(
            free,
            [(0, 0), (0, 2)],
            [(0, 1), (1, 1)],
            [[(0, 0), (0, 1)], [(0, 2), (0, 2), (0, 1), (1, 1)]],
        )


def test_the_validator_counts_waits_and_returns():
    free = grid(["...", "#.#"])
    paths = [[(0, 0), (0, 1), (1, 1), (1, 1), (0, 1)], [(0, 2), (0, 2), (0, 2)]]
    check = validate(free, [(0, 0), (0, 2)], [(0, 1), (0, 2)], paths)
    assert check.costs == [4, 0] and check.sum_of_costs == 4 and check.makespan == 4


# -- properties on random small maps --------------------------------------------------------


@st.composite
def instances(draw, max_side=6, max_agents=3):
    height = draw(st.integers(1, max_side))
    width = draw(st.integers(2, max_side))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    free = rng.random((height, width)) >= draw(st.floats(0.0, 0.4))
    cells = np.argwhere(free)
    agents = draw(st.integers(1, max_agents))
    if len(cells) < agents:
        free[:] = True
        cells = np.argwhere(free)
    agents = min(agents, len(cells))
    starts = [
        tuple(int(v) for v in c) for c in cells[rng.choice(len(cells), agents, replace=False)]
    ]
    goals = []
    for s in starts:  # each goal in its start's component, goals distinct
        reach = [c for c in bfs(free, s) if c not in goals]
        goals.append(reach[int(rng.integers(len(reach)))] if reach else s)
    if len(set(goals)) < len(goals):
        goals = starts
    return free, starts, goals


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances())
def test_lacam_solves_exactly_the_instances_that_have_a_plan(case):
    free, starts, goals = case
    best = least_loss(free, starts, goals)
    r = checked(free, starts, goals, solver="lacam", time_limit=30.0)
    assert r.solved == (best is not None)
    if not r.solved:
        assert r.reason.startswith("no plan exists")
    else:
        assert loss_of(r.paths, goals) >= best


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(instances())
def test_lacam_star_reaches_the_least_sum_of_loss_once_its_search_runs_dry(case):
    free, starts, goals = case
    best = least_loss(free, starts, goals)
    r = checked(free, starts, goals, solver="lacam*", time_limit=30.0)
    assert r.solved == (best is not None)
    if r.solved:
        assert r.optimal
        assert loss_of(r.paths, goals) == best


@settings(max_examples=60, deadline=None)
@given(instances(max_side=10, max_agents=1), st.sampled_from(["lacam", "lacam*", "pibt"]))
def test_one_agent_walks_a_shortest_path(case, solver):
    free, (start,), (goal,) = case
    r = checked(free, [start], [goal], solver=solver)
    d = bfs(free, goal)[start]
    assert r.solved and r.lower_bound == d and r.sum_of_costs == d and len(r.paths[0]) == d + 1


@settings(max_examples=40, deadline=None)
@given(instances(max_side=12, max_agents=12), st.sampled_from(["lacam", "pibt"]))
def test_every_plan_on_bigger_random_maps_is_valid(case, solver):
    free, starts, goals = case
    r = checked(free, starts, goals, solver=solver, time_limit=5.0)
    lower = sum(bfs(free, g)[s] for s, g in zip(starts, goals, strict=True))
    assert r.lower_bound == lower


# -- the MovingAI benchmark ----------------------------------------------------------------


def test_the_scenario_reader_takes_the_first_k_lines_as_row_col():
    inst = read_scenario(DATA / "random-32-32-20-random-1.scen", agents=3)
    # the file's first lines: x (column) then y (row)
    assert inst.starts == [(16, 5), (29, 21), (1, 27)]
    assert inst.goals == [(24, 31), (22, 24), (23, 28)]
    assert inst.map_name == "random-32-32-20.map"
    with pytest.raises(ValueError, match=r"agents: random-32-32-20-random-1\.scen has 409 agents"):
        read_scenario(DATA / "random-32-32-20-random-1.scen", agents=410)
    with pytest.raises(ValueError, match="agents must be a positive integer"):
        read_scenario(DATA / "random-32-32-20-random-1.scen", agents=0)


def test_a_scenario_for_another_map_size_is_refused(tmp_path):
    with pytest.raises(ValueError, match="is for a 32 x 32 map"):
        (tmp_path / "small.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
        read_instance(tmp_path / "small.map", DATA / "random-32-32-20-random-1.scen")


@pytest.mark.parametrize(
    ("name", "scen", "agents", "solver"),
    [
        ("random-32-32-20", "random-32-32-20-random-1", 100, "lacam"),
        ("random-32-32-20", "random-32-32-20-random-1", 400, "lacam"),
        ("random-32-32-20", "random-32-32-20-random-1", 100, "pibt"),
        ("room-32-32-4", "room-32-32-4-even-1", 130, "lacam"),
    ],
)
def test_movingai_instances_are_solved_with_valid_plans(name, scen, agents, solver):
    free, inst = read_instance(DATA / f"{name}.map", DATA / f"{scen}.scen", agents=agents)
    r = checked(free, inst.starts, inst.goals, solver=solver, time_limit=60.0)
    assert r.solved, r.reason
    lower = sum(bfs(free, g)[s] for s, g in zip(inst.starts, inst.goals, strict=True))
    assert r.lower_bound == lower


def test_lacam_star_improves_on_the_first_plan_given_time():
    free, inst = read_instance(
        DATA / "random-32-32-20.map", DATA / "random-32-32-20-random-1.scen", agents=50
    )
    first = checked(free, inst.starts, inst.goals, solver="lacam")
    better = checked(free, inst.starts, inst.goals, solver="lacam*", time_limit=3.0)
    assert first.solved and better.solved
    assert loss_of(better.paths, inst.goals) <= loss_of(first.paths, inst.goals)
