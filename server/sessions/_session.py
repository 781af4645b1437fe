"""One field session: a world (grid, start, goal, params), its ``core.NeuralField`` and the
events its listeners get.

Readers never wait behind the field: the world and a snapshot of the field (tick, active
count, ...) are immutable values swapped under ``lock``, and :meth:`Session.summary` reads
them without it. Writers (paint, update, reset, ticks) take ``lock``. How the field
advances is in ``_running`` (steps, runs, playing), planning in ``_planning``.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Iterable
from typing import Any

import numpy as np
from neurofield.server import costs, grids, pieces, planning, wire
from neurofield.server.errors import NotFound
from neurofield.server.sessions._events import Listener, Listeners, TurnLock
from neurofield.server.sessions._movers import Movers
from neurofield.server.sessions._planning import Planning
from neurofield.server.sessions._robot import Robot
from neurofield.server.sessions._running import Running
from neurofield.server.sessions._ticker import Ticker

from neurofield import core

log = logging.getLogger("neurofield.server")

_UNSET: Any = object()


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

    @property
    def goals(self) -> tuple:
        """Every goal (none while ``goal`` is None)."""
        return () if self.goal is None else (self.goal, *self.extra_goals)

    def core_goal(self):
        """``goal`` as ``core`` takes it: one cell, or the list of every goal."""
        return self.goal if not self.extra_goals else list(self.goals)


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """The field as readers see it: taken after every tick played and every chunk run."""

    tick: int
    active_count: int
    start_active: bool


class Session(Running, Planning, Robot, Movers):
    """One grid with its neural field, start, goal, parameters and listeners.

    Create sessions with ``SessionManager.create``; change them only through the methods
    (thread-safe). ``free``, ``params`` and ``active`` are copies.
    """

    def __init__(self, session_id: str, world: World, *, max_cells: int, max_step_ticks: int):
        self.lock = TurnLock()
        self.id = session_id
        self.max_cells = max_cells
        self.max_step_ticks = max_step_ticks
        self._world = world
        self._field = self._new_field(world)
        self._listeners = Listeners(session_id)
        self._reached_tick: int | None = None
        self._snap = self._take_snapshot()
        self._ticker = Ticker(self._tick, name=f"ticker-{session_id[:8]}")
        self.last_plan = None
        self.playing = False
        self.fps = 30.0
        self.closed = False
        self.created = time.time()
        self.last_active = time.monotonic()

    # -- read-only views (no lock: immutable values) -----------------------------------
    @property
    def free(self) -> np.ndarray:
        return self._world.free.copy()

    @property
    def shape(self) -> tuple[int, ...]:
        return self._world.free.shape

    @property
    def start(self) -> tuple | None:
        return self._world.start

    @property
    def goal(self) -> tuple | None:
        return self._world.goal

    @property
    def goals(self) -> tuple:
        """Every goal (the robot goes to the cheapest); empty without a goal."""
        return self._world.goals

    @property
    def cost(self) -> np.ndarray | None:
        """The cost layer (read-only float64, ``inf`` = blocked), or None."""
        return self._world.cost

    @property
    def params(self) -> dict:
        return planning.merge_params(self._world.params, None)

    @property
    def version(self) -> int:
        return self._world.version

    @property
    def field(self):
        """The ``core.NeuralField`` (None while the session has no goal)."""
        return self._field

    @property
    def tick(self) -> int:
        return self._snap.tick

    @property
    def reached_tick(self) -> int | None:
        return self._reached_tick

    @property
    def viewers(self) -> int:
        return self._listeners.viewers

    @property
    def warnings(self) -> list[str]:
        field = self._field
        return [] if field is None else list(field.warnings)

    @property
    def periodic(self) -> tuple[bool, ...]:
        """One flag per axis: the axis wraps."""
        return _flags(self._world.periodic, self._world.free.ndim)

    def summary(
        self, *, rows: bool = True, grid_form: str | None = None, later: list | None = None
    ) -> dict:
        """The session's REST JSON (``rows=False`` leaves out ``grid``; ``grid_form``:
        rows or packed, default rows in 2-D and packed in 3-D). With ``later`` (a list),
        big text rows and a big cost layer are left as placeholders and ``(kind, array)``
        appended to it for ``pieces.with_later``."""
        world, snap = self._world, self._snap
        shape = world.free.shape
        height, width = grids.plane(shape)
        out = {
            "id": self.id,
            "shape": list(shape),
            "height": height,
            "width": width,
            "periodic": list(_flags(world.periodic, len(shape))),
            "start": None if world.start is None else list(world.start),
            "goal": None if world.goal is None else list(world.goal),
            "goals": [list(g) for g in world.goals],
            "has_cost": world.cost is not None,
            "params": planning.merge_params(world.params, None),
            "tick": snap.tick,
            "active_count": snap.active_count,
            "start_active": snap.start_active,
            "reached_tick": self._reached_tick,
            "playing": self.playing,
            "fps": self.fps,
            "viewers": self.viewers,
            "warnings": self.warnings,
            "settled": self.settled,
            "robot": self.robot_json(),
            "movers": self.movers_json(),
        }
        if rows and later is not None:  # the same world's arrays: they are immutable
            if pieces.rows_later(world.free, grid_form):
                later.append(("rows", world.free))
                out["grid"] = {"rows": list(pieces.ROWS_LATER)}
            else:
                out["grid"] = grids.grid_json(world.free, grid_form)
            if world.cost is not None and world.cost.size > pieces.STREAM_CELLS:
                later.append(("cost", world.cost))
                out["cost"] = costs.cost_placeholder(world.cost)
            else:
                out["cost"] = costs.cost_json(world.cost)
        elif rows:
            out["grid"] = grids.grid_json(world.free, grid_form)
            out["cost"] = costs.cost_json(world.cost)
        return out

    def status(self) -> dict:
        snap = self._snap
        return wire.status_event(
            tick=snap.tick, active_count=snap.active_count, playing=self.playing, fps=self.fps
        )

    # -- the field (under the lock) ------------------------------------------------------
    @property
    def active(self) -> np.ndarray:
        with self.lock:
            if self._field is None:
                return np.zeros(self.shape, dtype=bool)
            return np.array(self._field.active, dtype=bool)

    @property
    def lta(self) -> np.ndarray:
        with self.lock:
            if self._field is None:
                return np.zeros(self.shape, dtype=float)
            return np.array(self._field.lta, dtype=float)

    def lta_blocks(self, factor: int) -> np.ndarray:
        """The largest LTA of each ``factor`` x ``factor`` block of a 2-D session (what the
        3-D scene shows; ``NeuralField.lta_block_max``: no full LTA array on big grids)."""
        with self.lock:
            if self._field is None:
                h, w = self.shape
                return np.zeros((-(-h // factor), -(-w // factor)))
            return self._field.lta_block_max(factor)

    def lta_at(self) -> tuple[int, np.ndarray]:
        """``(tick, lta)`` read together."""
        with self.lock:
            tick = 0 if self._field is None else int(self._field.tick)
            return tick, self.lta

    def frame(self) -> bytes:
        """The binary STA frame of the current tick."""
        with self.lock:
            return self._frame()[0]

    def _frame(self) -> tuple[wire.Frame, int]:
        """``(frame, active count)`` of the current tick (the field's packed active map:
        on the fast path a copy of its bits, not a pass over the grid)."""
        if self._field is None:
            return wire.encode_frame(0, np.zeros(self.shape, dtype=bool)), 0
        bits, count = self._field.active_packed()
        return wire.encode_packed_frame(self._field_tick(), self.shape, bits), count

    def _field_tick(self) -> int:
        return 0 if self._field is None else int(self._field.tick)

    def _take_snapshot(self, count: int | None = None) -> Snapshot:
        if self._field is None:
            return Snapshot(0, 0, False)
        if count is None:
            count = self._field.active_packed()[1]
        start = self._world.start
        return Snapshot(
            int(self._field.tick),
            int(count),
            bool(start is not None and self._field.is_active(start)),
        )

    def _publish(self, *, frame: bool) -> None:
        """Take a snapshot; with ``frame`` also send the frame to the listeners."""
        if frame and self._listeners:
            data, count = self._frame()
            self._snap = self._take_snapshot(count)
            self._listeners.emit(data)
        else:
            self._snap = self._take_snapshot()

    # -- listeners -------------------------------------------------------------------
    def add_listener(self, fn: Listener, *, viewer: bool = False):
        """Call ``fn(event)`` for every event; returns a function that removes it.

        ``viewer=True`` counts the listener in ``viewers`` and keeps the session from
        being evicted while it is attached (websocket viewers use it).
        """
        with self.lock:
            entry = self._listeners.add(fn, viewer=viewer)
            self.touch()

        def remove() -> None:
            with self.lock:
                self._listeners.remove(entry)
                self.touch()

        return remove

    def _emit(self, event) -> None:
        self._listeners.emit(event)  # with the lock held: every listener sees one order

    def touch(self) -> None:
        self.last_active = time.monotonic()

    # -- changes of the world --------------------------------------------------------
    def _new_field(self, world: World):
        if world.goal is None:
            return None
        return core.NeuralField(
            self._field_free(world),
            world.core_goal(),
            cost=world.cost,
            **planning.plan_options(world.params, periodic=world.periodic).field_kwargs(),
        )

    @property
    def settled(self) -> bool:
        """Whether the field is right for its map (False while it follows an edit)."""
        field = self._field
        return True if field is None else bool(field.settled)

    def _edit(self, reason: str, world: World, **extra) -> None:
        """A new grid, cost layer or goal the running field follows in place
        (``core.NeuralField.edit``: the tick goes on, viewers get ``edit``); a field that
        cannot restarts (``reset``)."""
        field = self._field
        if field is None or world.goal is None:
            self._restart(reason, world, **extra)
            return
        cost = world.cost
        if cost is None and field.cost is not None:  # the layer cleared: plain ground
            cost = np.ones(world.free.shape)
        if not field.edit(free=self._field_free(world), goal=world.core_goal(), cost=cost):
            self._restart(reason, world, field, **extra)
            return
        self._robot_on_edit(world)
        self._movers_on_edit(world)
        self._world = dataclasses.replace(world, version=self._world.version + 1)
        self.last_plan = None
        self.touch()
        self._emit(wire.edit_event(reason, self.summary(rows=False), **extra))
        self._publish(frame=True)

    def _restart(self, reason: str, world: World | None = None, field=_UNSET, **extra) -> None:
        if world is not None:
            self._robot_on_edit(world)
            self._movers_on_edit(world)
            self._world = dataclasses.replace(world, version=self._world.version + 1)
            self.last_plan = None
        else:
            self._world = dataclasses.replace(self._world, version=self._world.version + 1)
        self._field = self._new_field(self._world) if field is _UNSET else field
        self._reached_tick = None
        if self._field is None and self.playing:
            self.playing = False
            self._ticker.stop()
        self.touch()
        self._snap = Snapshot(0, 0, False)  # tick 0: nothing fired yet
        self._emit(wire.reset_event(reason, self.summary(rows=False), **extra))
        self._publish(frame=True)

    def paint(self, cells: Iterable, obstacle: bool = True, *, cost: float | None = None) -> None:
        """Make ``cells`` (one index per axis: [[row, col], ...] in 2-D) obstacles (or
        free), or with ``cost`` give them that traversal cost in the cost layer (walls stay
        walls; cost 1 is plain ground).  The running field follows obstacles and costs
        painted or erased (``edit`` event, the tick goes on) when it can
        (``core.NeuralField.edit``); one that cannot (STA noise, inhibition below the
        bound: the numpy reference) restarts the wave (``reset``)."""
        with self.lock:
            self._check_open()
            world = self._world
            arr = grids.check_cells(cells, world.free.shape)
            if cost is not None:
                layer = np.ones(world.free.shape) if world.cost is None else world.cost.copy()
                layer[tuple(arr.T)] = float(cost)
                layer = costs.cost_from_json(layer, world.free.shape)
                # the running field follows it (core refuses costs it cannot realise)
                self._edit(
                    "paint", dataclasses.replace(world, cost=layer), cells=arr, cost=float(cost)
                )
                return
            if obstacle:
                named = [("start", world.start)] + [("goal", g) for g in world.goals]
                if self._robot is not None:
                    named.append(("robot", self._robot.cell))
                for name, cell in named:
                    if cell is not None and (arr == np.asarray(cell)).all(axis=1).any():
                        text = ", ".join(map(str, cell))
                        raise ValueError(
                            f"cells: [{text}] is the {name}; move the {name} "
                            "before painting an obstacle there"
                        )
            free = world.free.copy()
            free[tuple(arr.T)] = not obstacle
            free.flags.writeable = False
            self._edit(
                "paint", dataclasses.replace(world, free=free), cells=arr, obstacle=bool(obstacle)
            )

    def update(
        self,
        *,
        start=_UNSET,
        goal=_UNSET,
        params=None,
        free=None,
        periodic=_UNSET,
        cost=_UNSET,
    ) -> None:
        """Change the grid, start, goal (a cell or a list of cells), params (partial
        ``params`` merge), the wrapped axes and/or the cost layer (None clears it); the
        wave restarts, except that the running field follows a goal moved or a cost layer
        changed on its own (``edit`` event). Nothing changes when any value is rejected.

        A new grid of the same ndim keeps the wrapped axes (unless ``periodic`` is given);
        one of another ndim wraps none. A new grid of the same shape keeps the cost layer
        (unless ``cost`` is given); one of another shape drops it."""
        with self.lock:
            self._check_open()
            old = self._world
            if free is None:
                new_free = old.free
            else:
                new_free = grids.check_grid(free, max_cells=self.max_cells, ndim=SESSION_NDIMS)
                new_free.flags.writeable = False
            if periodic is _UNSET:
                periodic = old.periodic if new_free.ndim == old.free.ndim else False
            new_periodic = grids.check_periodic(periodic, new_free.shape)
            new_start = grids.check_cell("start", old.start if start is _UNSET else start, new_free)
            goal_in = goal
            if goal is _UNSET:
                goal_in = old.goal if not old.extra_goals else list(old.goals)
            new_goals = () if goal_in is None else costs.check_goals(goal_in, new_free)
            if cost is _UNSET:
                same = old.cost is not None and old.cost.shape == new_free.shape
                new_cost = old.cost if same else None
            else:
                new_cost = costs.cost_from_json(cost, new_free.shape)
            if new_free.ndim != old.free.ndim:
                params = planning.ndim_defaults(params, new_free.ndim, old=old.params)
            new_params = planning.merge_params(old.params, params)
            planning.check_params(new_params, ndim=new_free.ndim)
            world = dataclasses.replace(
                old,
                free=new_free,
                start=new_start,
                goal=new_goals[0] if new_goals else None,
                extra_goals=new_goals[1:],
                params=new_params,
                periodic=new_periodic,
                cost=new_cost,
            )
            if (
                goal is not _UNSET
                and free is None
                and not params
                and start is _UNSET
                and cost is _UNSET
                and new_periodic == _flags(old.periodic, old.free.ndim)
            ):
                self._edit("goal", world)  # a goal moved: the running field follows it
                return
            if (
                cost is not _UNSET
                and free is None
                and not params
                and start is _UNSET
                and goal is _UNSET
                and new_periodic == _flags(old.periodic, old.free.ndim)
            ):
                self._edit("cost", world)  # a new cost layer: the running field follows it
                return
            field = self._new_field(world)  # core validates the params
            if free is not None:
                reason = "grid"
            elif new_periodic != _flags(old.periodic, old.free.ndim):
                reason = "periodic"
            elif params:
                reason = "params"
            elif cost is not _UNSET:
                reason = "cost"
            elif goal is not _UNSET:
                reason = "goal"
            elif start is not _UNSET:
                reason = "start"
            else:
                reason = "reset"
            self._restart(reason, world, field)

    def inflate(
        self,
        *,
        inflation_radius: float,
        inscribed_radius: float = 0.0,
        cost_scaling_factor: float = 1.0,
        factor: float = 0.05,
    ) -> None:
        """The cost layer becomes the obstacles' inflation (``core.maps.inflate`` with 1 m
        cells, ``core.maps.traversal_cost`` with the start's ways out of the inscribed
        zone); the running field follows it (``edit`` reason ``cost``)."""
        from neurofield.core.maps import inflate, traversal_cost

        with self.lock:
            world = self._world
            costmap = inflate(
                world.free, 1.0, inscribed_radius, inflation_radius, cost_scaling_factor
            )
            layer = traversal_cost(costmap, factor=factor, start=world.start)
            layer[~world.free] = 1.0  # walls stay walls; the layer holds the ground's costs
            self.update(cost=layer)

    def randomize(self, density: float, *, seed=None, shape=None) -> None:
        """Seeded random obstacles (``core.random_map``) on a grid of ``shape`` (default the
        current one); the start and goal stay free when they fit, else they are cleared."""
        with self.lock:
            self._check_open()
            world = self._world
            shape = grids.check_shape(
                world.free.shape if shape is None else shape,
                max_cells=self.max_cells,
                field="height",
            )
            fits = [
                c
                for c in (world.start, *world.goals)
                if c is not None and all(v < n for v, n in zip(c, shape, strict=True))
            ]
            free = core.random_map(shape, density, seed=seed, keep_free=fits)
            start = world.start if world.start in fits else None
            goals = [g for g in world.goals if g in fits]
            goal = None if not goals else goals[0] if len(goals) == 1 else goals
            self.update(free=free, start=start, goal=goal)

    def reset(self) -> None:
        """Restart the wave from tick 0 (same grid and parameters)."""
        with self.lock:
            self._check_open()
            self._restart("reset")

    # -- lifetime --------------------------------------------------------------------
    def _check_open(self) -> None:
        if self.closed:
            raise NotFound(f"session: {self.id!r} was deleted")

    def close(self, reason: str = "deleted") -> None:
        """Stop ticking and tell the listeners the session is gone (``closed`` last)."""
        with self.lock:
            if self.closed:
                return
            self.closed = True
            self.playing = False
            self._ticker.stop()
            self._emit(wire.error_event(f"session: {self.id!r} was {reason}"))
            self._emit(wire.closed_event(reason))
            self._listeners.clear()
        self._ticker.join(timeout=5)


#: A session's grid has 2 axes (the page's sheet, STA1 frames) or 3 (voxels, STA3).
SESSION_NDIMS = wire.FRAME_NDIMS


def _flags(periodic, ndim: int) -> tuple[bool, ...]:
    if isinstance(periodic, bool | np.bool_):
        return (bool(periodic),) * ndim
    return tuple(bool(p) for p in periodic)
