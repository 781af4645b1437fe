"""``Problem``: a plan's options met with its grid, start and goals (checked once)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._lattice import Lattice, check_lattice_args
from ._metrics import metric_kernel, move_costs
from ._options import PlanOptions
from ._validate import LazyRng, check_cell, check_cost, check_free, check_goals, check_not_blocked


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a plan needs, checked: the :class:`~core.PlanOptions` and what they
    become on this grid.  ``goals`` is a tuple of cells (the walk ends at the cheapest),
    ``sources`` their padded indices (goals on free cells only).

    ``free`` is the grid the engines see: obstacles and cells of infinite ``cost``
    blocked.  ``cost`` (grid-shaped float64, or None = 1 everywhere) and ``pcost`` (the
    same on the lattice's padded flat layout, 1 on blocked cells and ghosts) price a move
    from ``k`` into ``m`` at ``costs[move] * cost[m]`` (docs/design.md §10.4)."""

    options: PlanOptions
    free: np.ndarray
    lat: Lattice
    start: tuple[int, ...]
    goals: tuple[tuple[int, ...], ...]
    kernel: np.ndarray
    costs: np.ndarray  # move costs in moves(ndim) order, inf = forbidden
    max_steps: int  # options.max_steps, or 10 * free cells
    inhibition: float  # options.inhibition, or the default of the grid's ndim
    rng_source: LazyRng  # the plan's random numbers, made on first use (see ``rng``)
    chebyshev: bool  # every move costs 1 under the metric (the paper's field)
    sources: np.ndarray  # padded flat indices of the goals on free cells
    cost: np.ndarray | None = None
    pcost: np.ndarray | None = None
    goal_tolerance: float = 0.0  # the walk ends within this Euclidean distance of a goal
    nearest_reachable: bool = False

    @property
    def rng(self) -> np.random.Generator:
        """The generator every noise source of this plan draws from."""
        return self.rng_source.get()

    @property
    def hops(self) -> bool:
        """Every move costs exactly 1 (chebyshev, no per-cell cost): hop counts are exact."""
        return self.chebyshev and self.pcost is None

    @property
    def tolerance2(self) -> float:
        """The squared goal tolerance the controller compares squared distances with."""
        return self.goal_tolerance * self.goal_tolerance


def make_problem(free, start, goal, options: PlanOptions, cost=None) -> Problem:
    """Meet ``options`` with the grid: check ``free``, ``cost``, ``start`` and ``goal``
    and what the options need of the grid (kernel ndim, periodic axes)."""
    obstacles = check_free(free)
    cost = check_cost(cost, obstacles)
    free = obstacles if cost is None else obstacles & np.isfinite(cost)
    start = check_not_blocked(check_cell(start, obstacles, "start"), free, "start")
    nearest = options.nearest_reachable
    goals = check_goals(goal, obstacles, allow_blocked=nearest)
    if not nearest:
        for i, g in enumerate(goals):
            check_not_blocked(g, free, "goal" if len(goals) == 1 else f"goal[{i}]")
    kernel = metric_kernel(options.metric, free.ndim)
    lat: Lattice = check_lattice_args(free, options.periodic, options.corner_cutting)
    costs = move_costs(kernel)
    pcost = None
    if cost is not None and not np.all(cost[free] == 1.0):
        pcost = lat.pad(np.where(free, cost, 1.0), fill=1.0)
    tolerance = options.goal_tolerance
    return Problem(
        options=options,
        free=free,
        lat=lat,
        start=start,
        goals=goals,
        kernel=kernel,
        costs=costs,
        max_steps=10 * lat.n_free if options.max_steps is None else options.max_steps,
        inhibition=options.inhibition_for(free.ndim),
        rng_source=LazyRng(options.seed),
        chebyshev=bool(np.all(costs == 1.0)),  # is_chebyshev(kernel), costs read once
        sources=np.array([lat.index(g) for g in goals if free[g]], dtype=np.int64),
        cost=None if pcost is None else cost,
        pcost=pcost,
        goal_tolerance=0.0 if tolerance is None else tolerance,
        nearest_reachable=nearest,
    )
