"""A robot that lives on a session (docs/design.md §10.5).

The robot walks on the session's ticker: the field ticks while it walks (playing or
paused), and every tick the robot earns ``speed / fps`` steps; a step climbs the field's
LTA to the best coupled neighbour (``core.NeuralField.climb``), one cell, never onto an
obstacle (the session refuses to paint one under it).  It waits while the field is
following an edit (not ``settled``; at most two of the movers' periods among movers, else
three seconds, then it climbs the field as it is) or the wave has not reached it, and is
``blocked`` when the wave is over without reaching it (no way to the goal); it walks on,
from where it stands, as soon as an edit opens a way.
Among moving obstacles (``_movers.py``) it never steps where a mover is or will be after
the next move (it waits for the mover to pass), and when a mover is about to move onto it
it steps aside (``dodges``); a mover that still reaches it (cornered) stops at it and is
counted in ``collisions``.
Every viewer sees the same robot: the session JSON's ``robot`` and a websocket event per
step or change, ``{"type": "robot", "cell", "state", "step", ...}``.  All of it runs
under the session's lock in one tick's hold, so edits and steps never interleave.

:class:`Robot` is the session's part: it reads the world and the field it is handed, asks
the movers (``_movers.Movers``) where they will be, and reacts to the session's edits
(:meth:`Robot.on_edit`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from neurofield.server import grids, wire

STATES = ("idle", "walking", "reached", "stopped", "blocked")
MAX_SPEED = 120.0  # [cells/s]; a step a tick at the fastest ticker
# [s] the longest the robot waits for the field to settle (edits in a stream, faster than
# the field settles, would keep it standing): then it climbs the field as it is, which is
# safe (after rule 1 no neuron reads less than its distance, so every climb is a real way
# to the goal) but may not be the shortest
PATIENCE_SECONDS = 3.0
LOOKAHEAD = 8  # [ticks] the least the robot looks ahead at the movers' moves


@dataclasses.dataclass
class RobotState:
    cell: tuple
    state: str = "idle"
    steps: int = 0
    replans: int = 0
    cost: float = 0.0
    speed: float = 5.0
    budget: float = 0.0  # steps earned and not taken yet
    waited: int = 0  # ticks it has waited for the field to settle
    dodges: int = 0  # steps taken aside, out of a mover's way
    collisions: int = 0  # movers' moves it could not get out of the way of
    came_from: tuple | None = None  # the cell before ``cell`` (its last move wins a tie)
    origin: tuple | None = None  # where it was placed (None: the session's start)

    def json(self) -> dict:
        return {
            "cell": list(self.cell),
            "state": self.state,
            "steps": self.steps,
            "replans": self.replans,
            "cost": self.cost,
            "speed": self.speed,
            "dodges": self.dodges,
            "collisions": self.collisions,
        }


class Robot:
    """The session's robot (None until placed or walked): its actions, its reaction to
    edits and its part of a tick. Every method runs with the session's lock held."""

    def __init__(self, movers, emit) -> None:
        self.state: RobotState | None = None
        self._movers = movers  # the session's movers part: where they will be
        self._emit = emit  # the session's listeners

    @property
    def cell(self) -> tuple | None:
        return None if self.state is None else self.state.cell

    @property
    def walking(self) -> bool:
        """Whether it walks (or waits, blocked, to walk on): the field must keep ticking."""
        return self.state is not None and self.state.state in ("walking", "blocked")

    def json(self) -> dict | None:
        return None if self.state is None else self.state.json()

    def act(self, action: str, *, world, cell, speed, field) -> bool:
        """``place`` the robot on ``cell`` (a free cell of the grid less the movers),
        ``walk`` it at ``speed`` cells a second (from ``world``'s start if it was never
        placed; a robot that has reached the goal walks again from where it was placed,
        else from the start; ``field``, the running field, must have a field to climb) or
        ``stop`` it;
        True when it walks (the session's ticker must drive it: :meth:`tick`)."""
        if world.free.ndim != 2:
            raise ValueError("robot: a robot walks 2-D sessions only")
        if action == "place":
            if cell is None:
                raise ValueError("cell: place needs a cell")
            free = self._movers.field_free(world)
            placed = grids.check_cell("cell", cell, free)
            self.state = RobotState(placed, origin=placed)
            self._event()
        elif action == "walk":
            self.walk(
                start=world.start, speed=speed, require_field=field.require, goals=world.goals
            )
            return True
        elif action == "stop":
            if self.state is not None and self.state.state != "stopped":
                self.state.state = "stopped"
                self._event()
        else:
            raise ValueError(f"action: must be place, walk or stop, got {action!r}")
        return False

    def walk(self, *, start, speed: float | None = None, require_field=None, goals=()) -> None:
        """Walk at ``speed`` cells a second (from ``start`` if it was never placed; after
        it reached one of ``goals``, again from where it was placed, else from ``start``);
        ``require_field()`` raises when there is no field to climb."""
        if speed is not None:
            speed = float(speed)
            if not (0 < speed <= MAX_SPEED) or not np.isfinite(speed):
                raise ValueError(f"speed: must be above 0 and at most {MAX_SPEED:g}")
        robot = self.state
        if robot is not None and robot.state == "reached":
            # a walk after the goal is a new walk, not a walk of no steps on the goal
            origin = robot.origin if robot.origin is not None else start
            if origin is not None and tuple(origin) not in goals:
                self.state = RobotState(tuple(origin), speed=robot.speed, origin=robot.origin)
        if self.state is None:
            if start is None:
                raise ValueError("cell: the session has no start; place the robot first")
            self.state = RobotState(tuple(start))
        if require_field is not None:
            require_field()
        if speed is not None:
            self.state.speed = speed
        self.state.state = "walking"
        self.state.budget = 0.0
        self._event()

    def collided(self, count: int) -> None:
        """Movers' moves it could not get out of the way of."""
        if self.state is not None:
            self.state.collisions += count

    def on_edit(self, event) -> None:
        """The world changed under the robot: count a replan, drop the robot if its cell
        is gone (a grid of another shape, or blocked by a new grid)."""
        robot = self.state
        if robot is None:
            return
        if event.new.free.shape != event.old.free.shape or not event.new.free[robot.cell]:
            self.state = None
            return
        if robot.state in ("walking", "blocked"):
            robot.replans += 1

    def _event(self) -> None:
        robot = self.state
        if robot is not None:
            self._emit(
                wire.robot_event(
                    robot.cell, robot.state, robot.steps, cost=robot.cost, replans=robot.replans
                )
            )

    def tick(self, world, field, fps: float) -> None:
        """The robot's part of one tick: take the steps it has earned on ``field``."""
        robot = self.state
        if robot is None or field is None or robot.state not in ("walking", "blocked"):
            return
        robot.budget = min(robot.budget + robot.speed / fps, 2.0)
        unsafe = self._unsafe(world, robot.cell)
        if robot.cell in world.goals:
            robot.state = "reached"
            self._event()
            return
        if unsafe and robot.cell in unsafe:
            # a mover comes at it: step aside (uphill if it can) to a cell from which it can
            # keep out of every mover's way; a step ahead of its speed if need be (one of debt)
            before = robot.came_from
            aside = field.climb(robot.cell, avoid=unsafe, came_from=before) or field.climb(
                robot.cell, avoid=unsafe, aside=True, came_from=before
            )
            if aside is not None and robot.budget >= 0.0:
                robot.dodges += 1
                robot.budget -= 1.0
                self._step(world, aside)
            return
        patience = 2 * self._movers.period if len(self._movers) else PATIENCE_SECONDS * fps
        while robot.budget >= 1.0 or robot.state == "blocked":
            if not field.settled:
                # the field is following an edit: wait for it, but among movers (edits every
                # few ticks) only so long, then walk on the best field it has
                robot.waited += 1
                if robot.waited <= patience:
                    return
            else:
                robot.waited = 0
            nxt = field.climb(robot.cell, avoid=unsafe, came_from=robot.came_from)
            if nxt is None and unsafe and field.climb(robot.cell) is not None:
                return  # its way goes where a mover is about to be: wait for it to pass
            if nxt is None:
                if field.quiet and robot.state != "blocked":
                    robot.state = "blocked"  # the wave is over and never reached it
                    self._event()
                return  # not reached yet: wait for the wave
            if robot.state == "blocked":
                robot.state = "walking"
                robot.budget = max(robot.budget, 0.0)
                if robot.budget < 1.0:
                    self._event()
                    return
            robot.budget -= 1.0
            self._step(world, nxt)
            if robot.state == "reached":
                return
            unsafe = self._unsafe(world, robot.cell)

    def _unsafe(self, world, cell) -> set:
        """The cells of ``cell``'s neighbourhood (itself included) the robot must not be on
        after this tick's step: from them no walk of one cell a tick (waiting allowed)
        keeps out of the movers' way over their next moves (``LOOKAHEAD`` ticks, two of
        their periods at least; a space-time search backwards over the movers' forecast).
        When no cell there can (cornered), the longest horizon, halved, that some cell
        survives.  Empty without movers."""
        ticks = min(max(2 * self._movers.period, LOOKAHEAD), 4 * LOOKAHEAD)
        forecast = self._movers.forecast(cell, ticks, world.goals)
        if forecast is None:
            return set()
        (r0, c0), blocked = forecast
        free = world.free[r0 : r0 + blocked.shape[1], c0 : c0 + blocked.shape[2]]
        r, c = cell[0] - r0, cell[1] - c0
        rows = slice(max(r - 1, 0), r + 2)
        cols = slice(max(c - 1, 0), c + 2)
        horizon = ticks
        while True:
            alive = _survivors(free, blocked[: horizon + 1])
            if alive[rows, cols].any() or horizon == 1:
                break
            horizon //= 2
        return {
            (r0 + i, c0 + k)
            for i in range(rows.start, min(rows.stop, alive.shape[0]))
            for k in range(cols.start, min(cols.stop, alive.shape[1]))
            if not alive[i, k]
        }

    def _step(self, world, cell) -> None:
        """Move the robot one cell and tell the viewers."""
        robot = self.state
        robot.came_from, robot.cell = robot.cell, cell
        robot.steps += 1
        robot.cost += 1.0 if world.cost is None else float(world.cost[cell])
        if cell in world.goals:
            robot.state = "reached"
        self._event()


def _survivors(free: np.ndarray, blocked: np.ndarray) -> np.ndarray:
    """Cells where a walker may stand after its step now so that a walk of one cell a tick
    (or a wait) keeps it off ``blocked[j]`` (movers after ``j`` more ticks) through the last
    ``j``: backwards over ``j``, a cell survives tick ``j`` when it is free, not covered at
    ``j`` nor by the move after, and next to (or is) a survivor of ``j + 1``."""
    last = len(blocked) - 1
    alive = free & ~blocked[last]
    for j in range(last - 1, -1, -1):
        grown = np.pad(alive, 1)
        near = np.zeros_like(alive)
        for dr in (0, 1, 2):
            for dc in (0, 1, 2):
                near |= grown[dr : dr + alive.shape[0], dc : dc + alive.shape[1]]
        alive = free & ~blocked[j] & ~blocked[j + 1] & near
    return alive
