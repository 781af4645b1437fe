"""An independent check of a MAPF plan: every rule from scratch, the costs recomputed.

It shares nothing with the solvers (no graph, no fields): plain Python on the grid, so a
bug in one is not repeated in the other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PlanCheck:
    """What :func:`validate` recomputed: each agent's cost (the tick it reaches its goal
    for the last time), their sum and the makespan (the largest)."""

    costs: list[int]
    sum_of_costs: int
    makespan: int


def _cells(path, i: int) -> list[tuple[int, int]]:
    out = []
    for t, cell in enumerate(path):
        if len(cell) != 2:
            raise ValueError(f"paths[{i}][{t}]: expected a (row, col) pair, got {cell!r}")
        out.append((int(cell[0]), int(cell[1])))
    return out


def validate(free, starts, goals, paths) -> PlanCheck:
    """Check a plan against the MAPF rules and recompute its costs.

    Rules: each path starts on its agent's start and ends on its goal; every cell is on
    the map and free; each tick moves one 4-connected step or waits; after its path ends
    an agent stays on its goal; no two agents share a cell at a tick (vertex conflict) or
    swap cells between two ticks (edge conflict).

    Raises
    ------
    ValueError naming the agent(s), the tick and the broken rule.

    Examples
    --------
    >>> free = np.ones((1, 3), dtype=bool)
    >>> validate(free, [(0, 0)], [(0, 2)], [[(0, 0), (0, 1), (0, 2)]])
    PlanCheck(costs=[2], sum_of_costs=2, makespan=2)
    >>> validate(free, [(0, 0), (0, 1)], [(0, 1), (0, 0)], [[(0, 0), (0, 1)], [(0, 1), (0, 0)]])
    Traceback (most recent call last):
    ...
    ValueError: agents 0 and 1 swap cells (0, 0) and (0, 1) between ticks 0 and 1
    """
    free = np.asarray(free, dtype=bool)
    height, width = free.shape
    if not (len(starts) == len(goals) == len(paths)):
        raise ValueError(
            f"{len(starts)} starts, {len(goals)} goals and {len(paths)} paths: one each per agent"
        )
    plans = [_cells(p, i) for i, p in enumerate(paths)]
    for i, path in enumerate(plans):
        if not path:
            raise ValueError(f"paths[{i}] is empty")
        if path[0] != tuple(starts[i]):
            raise ValueError(f"paths[{i}] starts at {path[0]}, not at its start {tuple(starts[i])}")
        if path[-1] != tuple(goals[i]):
            raise ValueError(f"paths[{i}] ends at {path[-1]}, not at its goal {tuple(goals[i])}")
        for t, (r, c) in enumerate(path):
            if not (0 <= r < height and 0 <= c < width):
                raise ValueError(f"paths[{i}][{t}] {(r, c)} is off the map")
            if not free[r, c]:
                raise ValueError(f"paths[{i}][{t}] {(r, c)} is on an obstacle")
            if t and abs(r - path[t - 1][0]) + abs(c - path[t - 1][1]) > 1:
                raise ValueError(
                    f"paths[{i}] jumps from {path[t - 1]} to {(r, c)} between ticks {t - 1} and {t}"
                )
    horizon = max(len(p) for p in plans) if plans else 0

    def at(i: int, t: int) -> tuple[int, int]:
        path = plans[i]
        return path[t] if t < len(path) else path[-1]

    for t in range(horizon):
        seen: dict[tuple[int, int], int] = {}
        for i in range(len(plans)):
            cell = at(i, t)
            if cell in seen:
                raise ValueError(f"agents {seen[cell]} and {i} are both on {cell} at tick {t}")
            seen[cell] = i
        if t == 0:
            continue
        before = {at(i, t - 1): i for i in range(len(plans))}
        for i in range(len(plans)):
            j = before.get(at(i, t))
            if j is not None and j != i and at(j, t) == at(i, t - 1):
                a, b = sorted((i, j))
                raise ValueError(
                    f"agents {a} and {b} swap cells {at(a, t - 1)} and {at(b, t - 1)} "
                    f"between ticks {t - 1} and {t}"
                )
    costs = []
    for i, path in enumerate(plans):
        goal = tuple(goals[i])
        cost = len(path) - 1
        while cost > 0 and path[cost - 1] == goal:
            cost -= 1
        costs.append(cost)
    return PlanCheck(costs, sum(costs), max(costs, default=0))
