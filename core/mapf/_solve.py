"""``solve``: check a MAPF instance, build its distance fields, run a solver, report."""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field

import numpy as np

from ._fields import bfs_fields
from ._instance import Graph, check_instance
from ._lacam import LaCAM
from ._pibt import compile_kernels, make_rng, make_work, pibt_run

SOLVERS = ("lacam", "lacam*", "pibt")
#: Ticks of one compiled PIBT call between two looks at the clock.
PIBT_CHUNK = 256


@dataclass
class MapfResult:
    """A MAPF answer.

    ``paths[i][t]`` is agent ``i``'s ``(row, col)`` at tick ``t``, from its start to its
    goal (``len(paths[i]) == cost_i + 1``); after its path ends an agent stays on its goal.
    An agent's cost is the tick at which it reaches its goal for the last time (waits on
    the way count). ``lower_bound`` is the sum of the agents' own shortest distances, ``gap``
    ``sum_of_costs / lower_bound - 1`` (0 when both are 0). Unsolved: ``paths == []``,
    ``sum_of_costs`` and ``makespan`` None, ``reason`` says why.
    """

    solved: bool
    paths: list[list[tuple[int, int]]]
    sum_of_costs: int | None
    makespan: int | None
    lower_bound: int
    solver: str
    time: float  # [s], fields included
    reason: str | None = None
    optimal: bool = False  # lacam*: its search ran dry, so no plan has a smaller sum of loss
    nodes: int = 0  # configurations the search generated (lacam, lacam*)
    costs: list[int] = field(default_factory=list)

    @property
    def gap(self) -> float | None:
        if not self.solved:
            return None
        if self.lower_bound == 0:
            return 0.0
        return self.sum_of_costs / self.lower_bound - 1.0


def _check_time_limit(time_limit) -> float:
    if (
        isinstance(time_limit, bool)
        or not isinstance(time_limit, numbers.Real)
        or not math.isfinite(time_limit)
        or time_limit <= 0
    ):
        raise ValueError(f"time_limit must be a positive number of seconds, got {time_limit!r}")
    return float(time_limit)


def check_reachable(graph: Graph, dist: np.ndarray, starts, goals) -> None:
    """ValueError naming the first agent whose goal its start cannot reach."""
    unreachable = np.iinfo(dist.dtype).max
    d = dist[np.arange(len(starts)), starts]
    bad = np.flatnonzero(d == unreachable)
    if bad.size:
        i = int(bad[0])
        s, g = (tuple(int(v) for v in graph.cells[c]) for c in (starts[i], goals[i]))
        raise ValueError(f"goals[{i}] {g} cannot be reached from starts[{i}] {s} (agent {i})")


def _paths(graph: Graph, configs: np.ndarray, goals: np.ndarray):
    """Per-agent paths cut where each agent rests on its goal for good, and their costs."""
    away = configs != goals[None, :]
    ticks = configs.shape[0]
    # the last tick away from the goal, plus one; 0 for an agent that never leaves it
    last = np.where(away.any(axis=0), ticks - np.argmax(away[::-1], axis=0), 0)
    paths = [
        [tuple(cell) for cell in graph.cells[configs[: c + 1, i]].tolist()]
        for i, c in enumerate(last.tolist())
    ]
    return paths, last.tolist()


def _run_pibt(graph, dist, starts, goals, deadline, seed):
    n_agents = len(starts)
    prio = dist[np.arange(n_agents), starts] / max(n_agents, 1)
    work, rng = make_work(graph.size, n_agents), make_rng(seed)
    deg = (graph.neighbours >= 0).sum(axis=1).astype(np.int32)
    chunks = [starts[None, :].copy()]
    while True:
        out = np.empty((PIBT_CHUNK + 1, n_agents), dtype=np.int32)
        out[0] = chunks[-1][-1]
        t = pibt_run(prio, graph.neighbours, deg, dist, goals, work, rng, True, out)
        if t >= 0:
            chunks.append(out[1 : t + 1])
            return np.concatenate(chunks), None
        chunks.append(out[1:])
        if time.perf_counter() > deadline:
            return None, "pibt: time_limit reached before every agent was home"


def solve(
    free,
    starts,
    goals,
    *,
    time_limit: float = 10.0,
    solver: str = "lacam",
    seed: int = 0,
) -> MapfResult:
    """Plan collision-free paths for many agents on a grid (multi-agent path finding).

    Moves are the MovingAI MAPF benchmark's: one tick each, to a 4-connected neighbour or a
    wait; no two agents in one cell at one tick (vertex conflict), no two swapping cells
    along one edge in one tick (edge conflict). Following is allowed (an agent may enter a
    cell another leaves in the same tick), and so are rotations of agents around a cycle.

    Parameters
    ----------
    free : bool (H, W) array, True = free, indexed ``(row, col)`` with (0, 0) top-left.
    starts, goals : lists of ``(row, col)`` free cells, one per agent, pairwise distinct.
    time_limit : seconds the solver may take (checked between search steps; the kernels'
        one-time compilation in a fresh process is not counted).
    solver : ``"lacam"`` (complete: finds a plan whenever one exists, given time; the first
        one found), ``"lacam*"`` (LaCAM*: keeps improving the plan until ``time_limit``
        or until it is optimal in sum of loss; ``optimal`` says which), ``"pibt"`` (PIBT
        alone: fastest, incomplete).
    seed : tie-breaking of the solvers' random choices.

    Returns
    -------
    MapfResult

    Raises
    ------
    ValueError naming the argument: a cell off the map or on an obstacle, two agents on one
    start or one goal, a goal its agent cannot reach.

    Examples
    --------
    >>> free = np.array([[True, True, True], [False, True, False]])
    >>> r = solve(free, [(0, 0), (0, 2)], [(0, 2), (0, 0)])
    >>> r.solved, r.sum_of_costs, r.makespan, r.lower_bound
    (True, 7, 4, 4)
    """
    time_limit = _check_time_limit(time_limit)
    compile_kernels()  # once per process (seconds from a cold cache): not the solver's time
    t0 = time.perf_counter()
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    graph, s, g = check_instance(free, starts, goals)
    dist = bfs_fields(graph, g)
    check_reachable(graph, dist, s, g)
    lower = int(dist[np.arange(len(s)), s].sum(dtype=np.int64))
    deadline = t0 + time_limit
    optimal, nodes = False, 0
    if solver == "pibt":
        configs, reason = _run_pibt(graph, dist, s, g, deadline, seed)
    else:
        deg = (graph.neighbours >= 0).sum(axis=1).astype(np.int32)
        search = LaCAM(graph.neighbours, deg, dist, s, g, seed=seed)
        found = search.run(deadline, anytime=solver == "lacam*")
        nodes = search.nodes
        optimal = solver == "lacam*" and search.exhausted and found is not None
        configs = None if found is None else np.stack(found)
        reason = None
        if found is None:
            reason = (
                "no plan exists (the search visited every reachable configuration)"
                if search.exhausted
                else f"{solver}: time_limit reached before a plan was found"
            )
    if configs is None:
        return MapfResult(
            False, [], None, None, lower, solver, time.perf_counter() - t0, reason, False, nodes
        )
    paths, costs = _paths(graph, configs, g)
    return MapfResult(
        solved=True,
        paths=paths,
        sum_of_costs=int(sum(costs)),
        makespan=int(max(costs, default=0)),
        lower_bound=lower,
        solver=solver,
        time=time.perf_counter() - t0,
        optimal=optimal,
        nodes=nodes,
        costs=costs,
    )
