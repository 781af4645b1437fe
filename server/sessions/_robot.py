"""A robot that lives on a session (docs/design.md §10.5).

Mixed into :class:`~server.sessions._session.Session`. The robot walks on the session's
ticker: the field ticks while it walks (playing or paused), and every tick the robot
earns ``speed / fps`` steps; a step climbs the field's LTA to the best coupled
neighbour (``core.NeuralField.climb``), one cell, never onto an obstacle (the session
refuses to paint one under it).  It waits while the field is following an edit (not
``settled``; at most two of the movers' periods among movers, else three seconds, then it
climbs the field as it is) or the wave has not reached it, and is ``blocked`` when the
wave is over without reaching it (no way to the goal); it walks on, from where it
stands, as soon as an edit opens a way.
Among moving obstacles (``_movers.py``) it never steps where a mover is or will be after
the next move (it waits for the mover to pass), and when a mover is about to move onto it
it steps aside (``dodges``); a mover that still reaches it (cornered) stops at it and is
counted in ``collisions``.
Every viewer sees the same robot: the session JSON's ``robot`` and a websocket event per
step or change, ``{"type": "robot", "cell", "state", "step", ...}``.  All of it runs
under the session's lock in one tick's hold, so edits and steps never interleave.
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
    """``robot_action`` and the robot's part of a tick (see the module docstring)."""

    _robot: RobotState | None = None

    def robot_json(self) -> dict | None:
        robot = self._robot
        return None if robot is None else robot.json()

    def robot_action(self, action: str, *, cell=None, speed=None) -> dict | None:
        """``place`` the robot on ``cell``, ``walk`` it at ``speed`` cells a second (it
        starts at the session's start if it was never placed) or ``stop`` it."""
        with self.lock:
            self._check_open()
            world = self._world
            if world.free.ndim != 2:
                raise ValueError("robot: a robot walks 2-D sessions only")
            if action == "place":
                if cell is None:
                    raise ValueError("cell: place needs a cell")
                placed = grids.check_cell("cell", cell, self._field_free(world))
                self._robot = RobotState(placed)
                self._robot_event()
            elif action == "walk":
                if speed is not None:
                    speed = float(speed)
                    if not (0 < speed <= MAX_SPEED) or not np.isfinite(speed):
                        raise ValueError(f"speed: must be above 0 and at most {MAX_SPEED:g}")
                robot = self._robot
                if robot is None:
                    if world.start is None:
                        raise ValueError("cell: the session has no start; place the robot first")
                    robot = self._robot = RobotState(tuple(world.start))
                self._require_field()
                if speed is not None:
                    robot.speed = speed
                robot.state = "walking"
                robot.budget = 0.0
                self._robot_event()
                self._ticker.start(self.fps)  # the field runs as it walks (playing or not)
            elif action == "stop":
                if self._robot is not None and self._robot.state != "stopped":
                    self._robot.state = "stopped"
                    self._robot_event()
            else:
                raise ValueError(f"action: must be place, walk or stop, got {action!r}")
            self.touch()
            return self.robot_json()

    def _robot_walking(self) -> bool:
        robot = self._robot
        return robot is not None and robot.state in ("walking", "blocked")

    def _robot_event(self) -> None:
        robot = self._robot
        if robot is not None:
            self._emit(
                wire.robot_event(
                    robot.cell, robot.state, robot.steps, cost=robot.cost, replans=robot.replans
                )
            )

    def _robot_on_edit(self, world) -> None:
        """The world changed under the robot (lock held): count a replan, drop the robot
        if its cell is gone (a grid of another shape, or blocked by a new grid)."""
        robot = self._robot
        if robot is None:
            return
        cell = robot.cell
        if world.free.shape != self._world.free.shape or not world.free[cell]:
            self._robot = None
            return
        if robot.state in ("walking", "blocked"):
            robot.replans += 1

    def _robot_tick(self) -> None:
        """The robot's part of one tick (lock held): take the steps it has earned."""
        robot = self._robot
        field = self._field
        if robot is None or field is None or robot.state not in ("walking", "blocked"):
            return
        robot.budget = min(robot.budget + robot.speed / self.fps, 2.0)
        unsafe = self._robot_unsafe(robot.cell)
        if robot.cell in self._world.goals:
            robot.state = "reached"
            self._robot_event()
            return
        if unsafe and robot.cell in unsafe:
            # a mover comes at it: step aside (uphill if it can) to a cell from which it can
            # keep out of every mover's way; a step ahead of its speed if need be (one of debt)
            aside = field.climb(robot.cell, avoid=unsafe) or field.climb(
                robot.cell, avoid=unsafe, aside=True
            )
            if aside is not None and robot.budget >= 0.0:
                robot.dodges += 1
                robot.budget -= 1.0
                self._robot_step(aside)
            return
        while robot.budget >= 1.0 or robot.state == "blocked":
            if not field.settled:
                # the field is following an edit: wait for it, but among movers (edits every
                # few ticks) only so long, then walk on the best field it has
                robot.waited += 1
                patience = 2 * self._mover_period if self._movers else PATIENCE_SECONDS * self.fps
                if robot.waited <= patience:
                    return
            else:
                robot.waited = 0
            nxt = field.climb(robot.cell, avoid=unsafe)
            if nxt is None and unsafe and field.climb(robot.cell) is not None:
                return  # its way goes where a mover is about to be: wait for it to pass
            if nxt is None:
                if field.quiet and robot.state != "blocked":
                    robot.state = "blocked"  # the wave is over and never reached it
                    self._robot_event()
                return  # not reached yet: wait for the wave
            if robot.state == "blocked":
                robot.state = "walking"
                robot.budget = max(robot.budget, 0.0)
                if robot.budget < 1.0:
                    self._robot_event()
                    return
            robot.budget -= 1.0
            self._robot_step(nxt)
            if robot.state == "reached":
                return
            unsafe = self._robot_unsafe(robot.cell)

    def _robot_unsafe(self, cell) -> set:
        """The cells of ``cell``'s neighbourhood (itself included) the robot must not be on
        after this tick's step (lock held): from them no walk of one cell a tick (waiting
        allowed) keeps out of the movers' way over their next moves (``LOOKAHEAD`` ticks,
        two of their periods at least; a space-time search backwards over the movers'
        forecast).  When no cell there can (cornered), the longest horizon, halved, that
        some cell survives.  Empty without movers."""
        ticks = min(max(2 * self._mover_period, LOOKAHEAD), 4 * LOOKAHEAD)
        forecast = self._mover_forecast(cell, ticks)
        if forecast is None:
            return set()
        (r0, c0), blocked = forecast
        free = self._world.free[r0 : r0 + blocked.shape[1], c0 : c0 + blocked.shape[2]]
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

    def _robot_step(self, cell) -> None:
        """Move the robot one cell (lock held) and tell the viewers."""
        robot = self._robot
        robot.cell = cell
        robot.steps += 1
        cost = self._world.cost
        robot.cost += 1.0 if cost is None else float(cost[cell])
        if cell in self._world.goals:
            robot.state = "reached"
        self._robot_event()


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
