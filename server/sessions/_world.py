"""What a session plans in, as a value: the grid, start, goals, parameters, wrapped axes and
cost layer (:class:`World`), and the pure functions that check a change and give the new
world (nothing here holds a lock or knows the running field).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from neurofield.core.maps import inflate, traversal_cost
from neurofield.server import costs, grids, planning, wire

from neurofield import core

#: "Not given" (None is a value: it clears a start, goal or cost layer).
UNSET: Any = object()

#: A session's grid has 2 axes (the page's sheet, STA1 frames) or 3 (voxels, STA3).
SESSION_NDIMS = wire.FRAME_NDIMS


@dataclasses.dataclass(frozen=True)
class World:
    """What a session plans in (swapped whole; ``free`` is read-only)."""

    free: np.ndarray
    start: tuple | None
    goal: tuple | None
    params: dict
    version: int = 0  # bumps on every change, so work on an older world can tell
    periodic: bool | tuple = False  # wrapped axes (a torus, an arm's joint angles)
    arm: Any = None  # an arm session's arm (server.sessions._arm.ArmState): free is its C-space
    extra_goals: tuple = ()  # goals after ``goal`` (docs/design.md §10.4; the cheapest wins)
    cost: np.ndarray | None = None  # per-cell costs (read-only); None: every cost is 1
    frame: Any = None  # a 2-D grid's world frame (server.world.Frame): metres; None: cells
    # the cells the imported map left unknown (ROS -1, map_server grey; read-only bool of
    # free's shape), drawn apart from obstacles; free or blocked as the import chose
    unknown: np.ndarray | None = None

    @property
    def goals(self) -> tuple:
        """Every goal (none while ``goal`` is None)."""
        return () if self.goal is None else (self.goal, *self.extra_goals)

    @property
    def flags(self) -> tuple[bool, ...]:
        """One flag per axis: the axis wraps."""
        return flags(self.periodic, self.free.ndim)

    def core_goal(self):
        """``goal`` as ``core`` takes it: one cell, or the list of every goal."""
        return self.goal if not self.extra_goals else list(self.goals)

    def next_version(self, **changes) -> World:
        """This world with ``changes``, one version on."""
        return dataclasses.replace(self, **changes, version=self.version + 1)


def flags(periodic, ndim: int) -> tuple[bool, ...]:
    """``periodic`` (one flag, or one per axis) as one flag per axis."""
    if isinstance(periodic, bool | np.bool_):
        return (bool(periodic),) * ndim
    return tuple(bool(p) for p in periodic)


@dataclasses.dataclass(frozen=True)
class Change:
    """A checked change: the new world, why (the ``reset``/``edit`` event's reason), and
    whether a running field may follow it in place (a goal moved or a cost layer changed on
    its own) instead of restarting."""

    world: World
    reason: str
    follow: bool = False


def changed(
    old: World,
    *,
    max_cells: int,
    start=UNSET,
    goal=UNSET,
    params=None,
    free=None,
    periodic=UNSET,
    cost=UNSET,
    frame=UNSET,
    unknown=None,
) -> Change:
    """``old`` with a new grid, start, goal (a cell or a list of cells), params (a partial
    merge), wrapped axes and/or cost layer (None clears it); ValueError (or TooLarge) naming
    the field when any is rejected.

    A new grid of the same ndim keeps the wrapped axes (unless ``periodic`` is given); one
    of another ndim wraps none. A new grid of the same shape keeps the cost layer (unless
    ``cost`` is given); one of another shape drops it. A new grid keeps the world frame
    when of the same shape (unless ``frame`` is given: a stored map's, or None) and has the
    ``unknown`` cells given with it (default none: a grid the user made knows every cell)."""
    if free is None:
        new_free = old.free
    else:
        new_free = grids.check_grid(free, max_cells=max_cells, ndim=SESSION_NDIMS)
        new_free.flags.writeable = False
    if periodic is UNSET:
        periodic = old.periodic if new_free.ndim == old.free.ndim else False
    new_periodic = grids.check_periodic(periodic, new_free.shape)
    new_start = grids.check_cell("start", old.start if start is UNSET else start, new_free)
    goal_in = (old.goal if not old.extra_goals else list(old.goals)) if goal is UNSET else goal
    new_goals = () if goal_in is None else costs.check_goals(goal_in, new_free)
    if cost is UNSET:
        same = old.cost is not None and old.cost.shape == new_free.shape
        new_cost = old.cost if same else None
    else:
        new_cost = costs.check_field_costs(costs.cost_from_json(cost, new_free.shape))
    if new_free.ndim != old.free.ndim:
        params = planning.ndim_defaults(params, new_free.ndim, old=old.params)
    new_params = planning.merge_params(old.params, params)
    planning.check_params(new_params, ndim=new_free.ndim)
    if frame is UNSET:
        frame = old.frame if new_free.shape == old.free.shape else None
    if free is None:
        unknown = old.unknown
    elif unknown is not None:
        unknown = check_unknown(unknown, new_free.shape)
    world = dataclasses.replace(
        old,
        frame=frame,
        unknown=unknown,
        free=new_free,
        start=new_start,
        goal=new_goals[0] if new_goals else None,
        extra_goals=new_goals[1:],
        params=new_params,
        periodic=new_periodic,
        cost=new_cost,
    )
    given = {
        "grid": free is not None,
        "periodic": new_periodic != old.flags,
        "params": bool(params),
        "cost": cost is not UNSET,
        "goal": goal is not UNSET,
        "start": start is not UNSET,
    }
    reason = next((name for name, yes in given.items() if yes), "reset")
    alone = [name for name, yes in given.items() if yes] == [reason]
    return Change(world, reason, follow=alone and reason in ("goal", "cost"))


def painted(world: World, cells, *, obstacle: bool, cost: float | None, robot) -> tuple:
    """``(world, arr)``: ``world`` with ``cells`` made obstacles (or free), or with ``cost``
    painted into its cost layer (walls stay walls); ``arr`` the checked cells. An obstacle
    may not cover the start, a goal or the ``robot``'s cell (None: no robot)."""
    arr = grids.check_cells(cells, world.free.shape)
    if cost is not None:
        layer = np.ones(world.free.shape) if world.cost is None else world.cost.copy()
        layer[tuple(arr.T)] = float(cost)
        layer = costs.check_field_costs(costs.cost_from_json(layer, world.free.shape))
        return dataclasses.replace(world, cost=layer), arr
    if obstacle:
        keep = [("start", world.start), *(("goal", g) for g in world.goals), ("robot", robot)]
        for name, cell in keep:
            if cell is not None and (arr == np.asarray(cell)).all(axis=1).any():
                raise ValueError(
                    f"cells: [{', '.join(map(str, cell))}] is the {name}; move the {name} "
                    "before painting an obstacle there"
                )
    free = world.free.copy()
    free[tuple(arr.T)] = not obstacle
    free.flags.writeable = False
    unknown = world.unknown
    if unknown is not None:  # painted cells are known now: the user said what they are
        unknown = unknown.copy()
        unknown[tuple(arr.T)] = False
        unknown = _readonly(unknown) if unknown.any() else None
    return dataclasses.replace(world, free=free, unknown=unknown), arr


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


def check_unknown(unknown, shape) -> np.ndarray | None:
    """The unknown mask as a read-only bool array of ``shape`` (None when no cell is
    unknown); ValueError naming ``unknown`` on another shape."""
    mask = np.array(unknown, dtype=bool)
    if mask.shape != tuple(shape):
        raise ValueError(f"unknown: expected the grid's shape {tuple(shape)}, got {mask.shape}")
    return _readonly(mask) if mask.any() else None


def randomized(world: World, density: float, *, seed, shape, max_cells: int) -> dict:
    """The :func:`changed` arguments for seeded random obstacles (``core.random_map``) on a
    grid of ``shape`` (default the current one): the start and goals stay free when they
    fit, else they are cleared."""
    shape = grids.check_shape(
        world.free.shape if shape is None else shape, max_cells=max_cells, field="height"
    )
    fits = [
        c
        for c in (world.start, *world.goals)
        if c is not None and all(v < n for v, n in zip(c, shape, strict=True))
    ]
    free = core.random_map(shape, density, seed=seed, keep_free=fits)
    goals = [g for g in world.goals if g in fits]
    goal = None if not goals else goals[0] if len(goals) == 1 else goals
    return {"free": free, "start": world.start if world.start in fits else None, "goal": goal}


def inflated(
    world: World,
    *,
    inflation_radius: float,
    inscribed_radius: float = 0.0,
    cost_scaling_factor: float = 1.0,
    factor: float = 0.05,
) -> np.ndarray:
    """The cost layer of the obstacles' inflation with nav2's parameters in metres
    (``core.maps.inflate`` at the world's resolution, 1 m a cell without a frame; then
    ``core.maps.traversal_cost`` with the start's ways out of the inscribed zone); an
    inflation that would change no cell is a ValueError saying why."""
    res = 1.0 if world.frame is None else world.frame.resolution
    costmap = inflate(world.free, res, inscribed_radius, inflation_radius, cost_scaling_factor)
    layer = traversal_cost(costmap, factor=factor, start=world.start)
    layer[~world.free] = 1.0  # walls stay walls; the layer holds the ground's costs
    before = np.ones(world.free.shape) if world.cost is None else world.cost
    if np.array_equal(layer[world.free], before[world.free]):
        raise ValueError(_inflation_unchanged(world, res, inflation_radius, factor))
    return layer


def _inflation_unchanged(world: World, res: float, inflation_radius: float, factor) -> str:
    """Why an inflation changes no cell of ``world`` (cells ``res`` metres wide)."""
    if world.free.all():
        return "inflation_radius: the map has no obstacles to inflate; paint some first"
    if inflation_radius == 0:
        return (
            f"inflation_radius: 0 m inflates no cell; give how far the cost spreads, at "
            f"least one cell ({res:g} m)"
        )
    if factor == 0:
        return "factor: 0 makes every inflated cell cost 1, as it is; give a factor above 0"
    return (
        "inflation_radius: the inflation gives every cell the cost it has already "
        f"(inflation_radius {inflation_radius:g} m, factor {factor:g}); raise the radius, the "
        "factor or lower cost_scaling_factor"
    )


def new_world(
    free, start, goal, params, *, periodic, cost, max_cells: int, frame=None, unknown=None
) -> World:
    """A checked first world on a 2-D or 3-D grid (ValueError naming the field, TooLarge)."""
    free = grids.check_grid(free, max_cells=max_cells, ndim=SESSION_NDIMS)
    free.flags.writeable = False
    periodic = grids.check_periodic(periodic, free.shape)
    start = grids.check_cell("start", start, free)
    goals = () if goal is None else costs.check_goals(goal, free)
    cost = costs.check_field_costs(costs.cost_from_json(cost, free.shape))
    params = planning.merge_params(None, planning.ndim_defaults(params, free.ndim))
    planning.check_params(params, ndim=free.ndim)
    return World(
        free,
        start,
        goals[0] if goals else None,
        params,
        periodic=periodic,
        extra_goals=goals[1:],
        cost=cost,
        frame=frame,
        unknown=None if unknown is None else check_unknown(unknown, free.shape),
    )
