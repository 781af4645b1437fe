"""``Problem``: ``plan``'s arguments, checked once (errors name the argument)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._constants import LTA_NOISE_MODELS, SELECTIONS, STATE_LTA_NOISE_MODELS
from ._lattice import Lattice, check_lattice_args
from ._metrics import metric_kernel, move_costs
from ._validate import (
    LazyRng,
    check_bits,
    check_bool,
    check_cell,
    check_choice,
    check_cost,
    check_disturbance,
    check_free,
    check_goals,
    check_inhibition,
    check_int,
    check_not_blocked,
    check_real,
)


@dataclass(frozen=True, eq=False)
class Problem:
    """Everything a plan needs, checked.  ``goals`` is a tuple of cells (the walk ends at
    the cheapest), ``sources`` their padded indices (goals on free cells only).

    ``free`` is the grid the engines see: obstacles and cells of infinite ``cost``
    blocked.  ``cost`` (grid-shaped float64, or None = 1 everywhere) and ``pcost`` (the
    same on the lattice's padded flat layout, 1 on blocked cells and ghosts) price a move
    from ``k`` into ``m`` at ``costs[move] * cost[m]`` (docs/design.md §10.4)."""

    free: np.ndarray
    lat: Lattice
    start: tuple[int, ...]
    goals: tuple[tuple[int, ...], ...]
    kernel: np.ndarray
    costs: np.ndarray  # move costs in moves(ndim) order, inf = forbidden
    selection: str
    selection_noise_bits: float | None
    lta_noise_bits: float | None
    lta_noise_model: str
    sta_noise_bits: float | None
    replan: bool
    max_replans: int
    max_steps: int
    inhibition: float
    disturbance: float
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
    def state_noise(self) -> bool:
        """LTA noise that enters Eq. 5 at every tick (it lives in the field)."""
        return self.lta_noise_bits is not None and self.lta_noise_model in STATE_LTA_NOISE_MODELS

    @property
    def dynamics_noise(self) -> bool:
        return self.sta_noise_bits is not None or self.state_noise

    @property
    def hops(self) -> bool:
        """Every move costs exactly 1 (chebyshev, no per-cell cost): hop counts are exact."""
        return self.chebyshev and self.pcost is None

    @property
    def tolerance2(self) -> float:
        """The squared goal tolerance the controller compares squared distances with."""
        return self.goal_tolerance * self.goal_tolerance


def make_problem(free, start, goal, **options) -> Problem:
    """Check ``plan``'s arguments (see :func:`core.plan`) and bundle them."""
    obstacles = check_free(free)
    cost = check_cost(options.get("cost"), obstacles)
    free = obstacles if cost is None else obstacles & np.isfinite(cost)
    start = check_not_blocked(check_cell(start, obstacles, "start"), free, "start")
    nearest = check_bool(options.get("nearest_reachable", False), "nearest_reachable")
    goals = check_goals(goal, obstacles, allow_blocked=nearest)
    if not nearest:
        for i, g in enumerate(goals):
            check_not_blocked(g, free, "goal" if len(goals) == 1 else f"goal[{i}]")
    tolerance = options.get("goal_tolerance")
    tolerance = 0.0 if tolerance is None else check_real(tolerance, "goal_tolerance")
    if tolerance < 0:
        raise ValueError(f"goal_tolerance must be >= 0 cells, got {tolerance!r}")
    kernel = metric_kernel(options["metric"], free.ndim)
    lat: Lattice = check_lattice_args(free, options["periodic"], options["corner_cutting"])
    n_free = lat.n_free
    costs = move_costs(kernel)
    max_steps = options["max_steps"]
    pcost = None
    if cost is not None and not np.all(cost[free] == 1.0):
        pcost = lat.pad(np.where(free, cost, 1.0), fill=1.0)
    return Problem(
        free=free,
        lat=lat,
        start=start,
        goals=goals,
        kernel=kernel,
        costs=costs,
        selection=check_choice(options["selection"], "selection", SELECTIONS),
        selection_noise_bits=check_bits(options["selection_noise_bits"], "selection_noise_bits"),
        lta_noise_bits=check_bits(options["lta_noise_bits"], "lta_noise_bits"),
        lta_noise_model=check_choice(
            options["lta_noise_model"], "lta_noise_model", LTA_NOISE_MODELS
        ),
        sta_noise_bits=check_bits(options["sta_noise_bits"], "sta_noise_bits"),
        replan=check_bool(options["replan"], "replan"),
        max_replans=check_int(options["max_replans"], "max_replans", minimum=0),
        max_steps=10 * n_free
        if max_steps is None
        else check_int(max_steps, "max_steps", minimum=0),
        inhibition=check_inhibition(options["inhibition"], free.ndim),
        disturbance=check_disturbance(options["disturbance"]),
        rng_source=LazyRng(options["seed"]),
        chebyshev=bool(np.all(costs == 1.0)),  # is_chebyshev(kernel), costs read once
        sources=np.array([lat.index(g) for g in goals if free[g]], dtype=np.int64),
        cost=None if pcost is None else cost,
        pcost=pcost,
        goal_tolerance=tolerance,
        nearest_reachable=nearest,
    )
