"""A car on a session: a car-like robot walking a ``core.vehicle`` plan pose by pose.

A car is a ``core.vehicle.Vehicle`` with a start and a goal pose (metres and radians in the
session's world frame, ROS map_server's) on a 2-D session's grid (not a wrapping one).
Setting it builds the vehicle's heading lattice on the grid (``CarSpace``: at most the
server's ``car_max_states`` states, else ``TooLarge``) and plans on it; while the session
plays, every tick moves the car one pose along the plan's dense poses (``resolution / 4``
of arc length apart at most). When the map is edited (a paint, a new grid: an edit that
changes which cells are free) the lattice is built anew on the new grid and the car
replans from its current pose, snapped to the lattice, to the same goal. Painting a wall
under the car's footprint at its current pose is refused; a new grid that puts an obstacle
there, or has another shape, drops the car. A plan that cannot be found (the goal walled
off, the snapped pose too close to a wall) leaves the car standing, ``blocked`` with the
reason, until an edit lets a replan find one.

The lattice is built on the session's cost layer too (a move costs its centre's arc length
weighted by the costs of the cells it passes, ``CarSpace``), so an edit of the cost layer
(a cost paint, a new layer, an inflation) replans the car as a wall does. The movers are
not its obstacles (they are the field's and the robot's); the neural field on the session
does not steer the car: its plans are ``CarSpace.plan``'s on the lattice.

Viewers get ``{"type": "car", "reason", "car", "tick"}``: the whole car (its path
included) when it is set, starts a replan (``planning``), is replanned, dropped or cleared
(``car`` null), and ``{"type": "car", "reason": "step", "pose", "index", "reverse",
"state", "steps", "tick"}`` on every tick it drives.

:class:`Car` is the session's part: it reacts to the session's edits (:meth:`Car.on_edit`)
and drives on its ticks (:meth:`Car.tick`), with the session's lock held. The replan an edit
asks for runs without it (:meth:`Car.replan`, called by the edit once it lets the lock go):
building the lattice and planning a big car take seconds, in which the ticker, readers of
the field and other edits go on. The car stands (``planning``) meanwhile; the replan's
result is taken only when no newer edit asked for another (each edit counts a generation)
and the car is still the one it was planned for.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from neurofield.core.vehicle import CarSpace, Vehicle
from neurofield.server import wire
from neurofield.server.errors import TooLarge
from neurofield.server.sessions._walker import Walker

STATES = ("planning", "driving", "reached", "blocked")
#: The default of the ``car_max_states`` setting: lattice states of one session's car.
DEFAULT_MAX_STATES = 4_000_000


@dataclasses.dataclass
class CarState:
    vehicle: Vehicle
    spec: dict  # what was put: vehicle (JSON), start, goal, engine (and hybrid's), tolerances
    resolution: float
    origin: tuple[float, float]
    space: CarSpace
    pose: tuple[float, float, float]
    reverse: bool = False
    path: object = None  # core.vehicle.CarPath (None: blocked)
    path_json: dict | None = None
    index: int = 0  # the pose's index in the path's poses
    steps: int = 0
    replans: int = 0
    planning: bool = False
    generation: int = 0  # edits that asked for a replan
    reason: str | None = None
    plan_time: float = 0.0

    @property
    def state(self) -> str:
        if self.planning:
            return "planning"
        if self.path is None:
            return "blocked"
        return "reached" if self.index >= len(self.path.poses) - 1 else "driving"

    def json(self) -> dict:
        spec = self.spec
        return {
            "state": self.state,
            "reason": self.reason,
            "pose": [float(v) for v in self.pose],
            "reverse": bool(self.reverse),
            "index": self.index,
            "steps": self.steps,
            "replans": self.replans,
            "vehicle": spec["vehicle"],
            "start": spec["start"],
            "goal": spec["goal"],
            "engine": spec["engine"],
            "heuristic_weight": spec.get("heuristic_weight"),
            "analytic_expansion": spec.get("analytic_expansion"),
            "position_tolerance": spec["position_tolerance"],
            "heading_tolerance": spec["heading_tolerance"],
            "resolution": self.resolution,
            "origin": list(self.origin),
            "states": int(self.space.free.size * self.space.gears),
            "plan_time": self.plan_time,
            "path": self.path_json,
        }


def _pose(p: dict) -> tuple[float, float, float]:
    return (float(p["x"]), float(p["y"]), float(p.get("theta", 0.0)))


class Car(Walker):
    """The session's car (None until set). Every method but :meth:`replan` runs with the
    session's lock."""

    event = staticmethod(wire.car_event)
    _state: CarState | None

    def __init__(self, emit) -> None:
        super().__init__(emit)
        self._pending = None  # (state, generation, free, cost): the replan an edit asked for

    @property
    def driving(self) -> bool:
        return self.state is not None and self.state.state == "driving"

    # -- setting and clearing ---------------------------------------------------------
    def set(
        self, vehicle: Vehicle, spec: dict, *, world, resolution, origin, max_states: int, tick
    ) -> None:
        """Put the car ``vehicle`` on ``world`` (``spec``: its JSON ``vehicle``, ``start`` and
        ``goal`` poses as ``{x, y, theta}``, ``engine`` and the tolerances) and plan it;
        ``ValueError`` (core's words) for a start or goal in collision or off the map or a
        footprint that fits nowhere, ``TooLarge`` over ``max_states`` lattice states."""
        check_world(world)
        free = world.free
        gears = 2 if vehicle.reverse and vehicle.direction_change_penalty > 0 else 1
        states = free.size * vehicle.headings * gears
        if states > max_states:
            raise TooLarge(
                f"vehicle: the session's {free.shape[0]} x {free.shape[1]} grid at "
                f"{vehicle.headings} headings{' and 2 gears' if gears == 2 else ''} is "
                f"{states} lattice states, over this server's car_max_states limit of "
                f"{max_states} (NEUROFIELD_CAR_MAX_STATES); use fewer headings"
            )
        began = time.perf_counter()
        space = _space(vehicle, free, resolution, origin, world.cost)
        start = _pose(spec["start"])
        path = _plan(space, start, spec)  # ValueError: a 422 as core words it
        state = CarState(vehicle, spec, float(resolution), tuple(origin), space, start)
        self._take(state, path)
        state.plan_time = time.perf_counter() - began
        self.state = state
        self._tick = tick
        self._event("set")

    @staticmethod
    def _take(state: CarState, path) -> None:
        """``path`` (a ``CarPath``) becomes the one the car drives, from its first pose."""
        state.index = 0
        if path.reached:
            state.path, state.path_json, state.reason = path, path.to_dict(), None
            state.pose = tuple(float(v) for v in path.poses[0])
            state.reverse = bool(path.reverse[0])
        else:
            state.path, state.path_json, state.reason = None, None, path.reason

    # -- the map changes ---------------------------------------------------------------
    def cells(self) -> np.ndarray:
        """The cells ``(row, col)`` the car's footprint touches at its pose (none: no car)."""
        if self.state is None:
            return np.zeros((0, 2), dtype=np.int64)
        return self.state.space.footprint_cells(self.state.pose)

    def keep_free(self, cells: np.ndarray) -> None:
        """A wall may not be painted under the car's footprint at its pose (``ValueError``
        naming the first such cell)."""
        state = self.state
        if state is None or len(cells) == 0:
            return
        under = self.cells()
        hit = (cells[:, None, :] == under[None, :, :]).all(axis=2).any(axis=1)
        if hit.any():
            cell = cells[int(np.argmax(hit))]
            x, y, th = state.pose
            raise ValueError(
                f"cells: [{int(cell[0])}, {int(cell[1])}] is under the car's footprint at "
                f"its pose ({x:.3f}, {y:.3f}, {th:.3f}); drop the car before painting an "
                "obstacle there"
            )

    def on_edit(self, event) -> None:
        """The world changed: build the lattice anew and replan from the car's pose when the
        free cells or the cost layer changed; drop the car when the grid has another shape or
        puts an obstacle under its footprint."""
        state = self.state
        old, new = event.old.free, event.new.free
        if state is None or not (_changed(old, new) or _changed(event.old.cost, event.new.cost)):
            return
        why = None
        if old.shape != new.shape:
            why = f"the grid is {new.shape[0]} x {new.shape[1]} now"
        else:
            blocked = [c for c in self.cells().tolist() if not new[tuple(c)]]
            if blocked:
                why = f"the car's footprint touches the obstacle {blocked[0]} now"
        if why is not None:
            self.state = None
            self._emit(wire.car_event(f"dropped: {why}", None, self._tick))
            return
        state.planning = True
        state.generation += 1
        self._pending = (state, state.generation, new, event.new.cost)
        self._changed()
        self._event("planning")

    def replan(self, lock) -> None:
        """The replan the last edit asked for (:meth:`on_edit`), if one is pending: the
        lattice built on the edited grid and the car planned from its pose, without
        ``lock`` (the session's, which the caller does not hold); the result is taken under
        it only if no newer edit asked for another replan meanwhile and the car was not
        replaced or cleared (the newer edit's own call plans then)."""
        with lock:
            job, self._pending = self._pending, None
        if job is None:
            return
        state, generation, free, cost = job
        began = time.perf_counter()
        space = path = None
        try:  # the car stands while planning: its pose and spec do not change
            space = _space(state.vehicle, free, state.resolution, state.origin, cost)
            path = _plan(space, state.pose, state.spec)
            reason = None
        except ValueError as exc:  # e.g. the snapped pose is in collision: it stands, blocked
            reason = str(exc)
        with lock:
            if self.state is not state or state.generation != generation:
                return
            if space is not None:
                state.space = space
            if path is None:
                state.path, state.path_json, state.reason = None, None, reason
                state.index = 0
            else:
                self._take(state, path)
            state.planning = False
            state.plan_time = time.perf_counter() - began
            state.replans += 1
            self._changed()
            self._event("replan")

    # -- driving ------------------------------------------------------------------------
    def tick(self, tick: int) -> None:
        """The car's part of one tick: one pose along its path."""
        self._tick = tick
        state = self.state
        if state is None or state.state != "driving":
            return
        state.index += 1
        state.steps += 1
        state.pose = tuple(float(v) for v in state.path.poses[state.index])
        state.reverse = bool(state.path.reverse[state.index])
        self._changed()
        self._emit(
            wire.car_step_event(
                list(state.pose), state.index, state.reverse, state.state, state.steps, tick
            )
        )


def check_world(world) -> None:
    """A car drives a 2-D session that does not wrap (``ValueError`` otherwise)."""
    if world.free.ndim != 2:
        raise ValueError(f"car: cars drive 2-D sessions only, this one has {world.free.ndim} axes")
    if any(world.flags):
        raise ValueError("car: cars do not drive wrapping (periodic) sessions")


def _changed(old, new) -> bool:
    """Two grids or cost layers (None: none) differ."""
    if old is new:
        return False
    if old is None or new is None:
        return True
    return old.shape != new.shape or not np.array_equal(old, new)


def _space(vehicle: Vehicle, free, resolution, origin, cost=None) -> CarSpace:
    """The vehicle's lattice on ``free`` and the cost layer ``cost`` (core's ValueErrors,
    ``vehicle.`` in front of the vehicle's own arguments)."""
    try:
        return vehicle.cspace(free, resolution=resolution, origin=origin, cost=cost)
    except ValueError as exc:
        text = str(exc)
        if text.startswith("turning_radius"):
            text = f"vehicle.{text}"
        raise ValueError(text) from None


def _plan(space: CarSpace, start, spec: dict):
    return space.plan(
        start,
        _pose(spec["goal"]),
        spec["engine"],
        position_tolerance=spec["position_tolerance"],
        heading_tolerance=spec["heading_tolerance"],
        heuristic_weight=spec.get("heuristic_weight"),
        analytic_expansion=spec.get("analytic_expansion"),
    )
