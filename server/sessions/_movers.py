"""Moving obstacles on a session: rectangles that bounce, and the field follows them.

Mixed into :class:`~server.sessions._session.Session`. A mover is a rectangle of cells
``[[r0, c0], [r1, c1]]`` (corners, inclusive) with a velocity ``[dr, dc]`` in cells per
move; every ``period`` ticks each mover moves once.  A mover bounces (that component of its
velocity turns round) off the grid's edges and off the goals, which it never covers.  It
does not know the robot: the robot gets out of its way (``_robot.py``: it never steps where
a mover is or will be after the next move, and steps aside when a mover is about to move
onto it).  Only when the robot cannot (cornered, or too slow) does a mover stop at it and
bounce: that is a *collision*, counted in the robot's JSON (``collisions``, must stay 0).
Mover cells are obstacles of the field: ``core.NeuralField.edit`` follows every move.  The
session's grid (``free``) stays the map the user painted; the field runs on the grid minus
the movers.  Viewers get ``{"type": "movers", "movers": [...], "tick"}`` after every move.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from neurofield.server import wire

MAX_MOVERS = 64
MAX_PERIOD = 1000


@dataclasses.dataclass
class Mover:
    top: int
    left: int
    height: int
    width: int
    dr: int
    dc: int

    def json(self) -> dict:
        return {
            "cells": [
                [self.top, self.left],
                [self.top + self.height - 1, self.left + self.width - 1],
            ],
            "velocity": [self.dr, self.dc],
        }

    def covers(self, cell, top=None, left=None) -> bool:
        top = self.top if top is None else top
        left = self.left if left is None else left
        return top <= cell[0] < top + self.height and left <= cell[1] < left + self.width


def check_movers(movers, shape, keep) -> list[Mover]:
    """Movers from JSON (ValueError naming the field); none may cover a cell of ``keep``."""
    if not isinstance(movers, list) or len(movers) > MAX_MOVERS:
        raise ValueError(f"movers: expected a list of at most {MAX_MOVERS} movers")
    h, w = shape
    out = []
    for i, m in enumerate(movers):
        cells = m.get("cells")
        vel = m.get("velocity", [0, 0])
        try:
            (r0, c0), (r1, c1) = ((int(a), int(b)) for a, b in cells)
            dr, dc = (int(v) for v in vel)
        except (TypeError, ValueError):
            raise ValueError(
                f"movers[{i}]: cells must be two corners [[r0, c0], [r1, c1]] and velocity "
                "[dr, dc], whole numbers"
            ) from None
        r0, r1 = sorted((r0, r1))
        c0, c1 = sorted((c0, c1))
        if r0 < 0 or c0 < 0 or r1 >= h or c1 >= w:
            raise ValueError(f"movers[{i}]: the rectangle leaves the {h}x{w} grid")
        if abs(dr) >= h or abs(dc) >= w:
            raise ValueError(f"movers[{i}]: velocity must be smaller than the grid")
        mover = Mover(r0, c0, r1 - r0 + 1, c1 - c0 + 1, dr, dc)
        for name, cell in keep:
            if mover.covers(cell):
                raise ValueError(f"movers[{i}]: the rectangle covers the {name} {list(cell)}")
        out.append(mover)
    return out


class Movers:
    """``set_movers``, ``clear_movers`` and the movers' part of a tick."""

    _movers: tuple = ()
    _mover_period: int = 4
    _mover_clock: int = 0

    def movers_json(self) -> list[dict]:
        return [m.json() for m in self._movers]

    def _mover_keep(self) -> list[tuple[str, tuple]]:
        """Cells a new mover may not cover (the goals and the robot)."""
        keep = [("goal", g) for g in self._world.goals]
        if self._robot is not None:
            keep.append(("robot", self._robot.cell))
        return keep

    def _mover_forecast(self, cell, ticks: int):
        """Where the movers will be around ``cell`` (lock held): ``(corner, blocked)`` with
        ``blocked[j]`` the cells of a window around ``cell`` (``corner`` its top-left) that
        movers cover after ``j`` more ticks (``j = 0``: now), ``j = 0 .. ticks``; movers
        move as they will if nothing stops them.  None without movers."""
        if not self._movers:
            return None
        shape = self._world.free.shape
        reach = ticks + 1
        r0, c0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
        r1, c1 = min(cell[0] + reach + 1, shape[0]), min(cell[1] + reach + 1, shape[1])
        blocked = np.zeros((ticks + 1, r1 - r0, c1 - c0), dtype=bool)
        goals = list(self._world.goals)
        for m in self._movers:
            ghost = dataclasses.replace(m)
            for j in range(ticks + 1):
                if j and (self._mover_clock + j) % self._mover_period == 0:
                    ghost.top, ghost.left, ghost.dr, ghost.dc = _advance(ghost, shape, goals)
                top, left = max(ghost.top, r0), max(ghost.left, c0)
                bottom = min(ghost.top + m.height, r1)
                right = min(ghost.left + m.width, c1)
                if top < bottom and left < right:
                    blocked[j, top - r0 : bottom - r0, left - c0 : right - c0] = True
        return (r0, c0), blocked

    def _movers_on_edit(self, world) -> None:
        """The world changes (lock held): movers off a grid of another shape are gone."""
        if self._movers and world.free.shape != self._world.free.shape:
            self._movers = ()

    def _field_free(self, world) -> np.ndarray:
        """The grid the field runs on: the session's, minus the movers."""
        if not self._movers or world.free.shape != self._world.free.shape:
            return world.free
        free = world.free.copy()
        for m in self._movers:
            free[m.top : m.top + m.height, m.left : m.left + m.width] = False
        return free

    def set_movers(self, movers, *, period: int = 4) -> None:
        """Replace the movers (JSON as ``POST /movers`` takes it); they move every
        ``period`` ticks while the field ticks."""
        with self.lock:
            self._check_open()
            world = self._world
            if world.free.ndim != 2:
                raise ValueError("movers: movers move on 2-D sessions only")
            if (
                isinstance(period, bool)
                or not isinstance(period, int)
                or not (1 <= period <= MAX_PERIOD)
            ):
                raise ValueError(f"period: must be a whole number of ticks from 1 to {MAX_PERIOD}")
            self._movers = tuple(check_movers(movers, world.free.shape, self._mover_keep()))
            self._mover_period = period
            self._mover_clock = 0
            self._movers_moved()

    def clear_movers(self) -> None:
        with self.lock:
            self._check_open()
            self._movers = ()
            self._movers_moved()

    def _movers_moved(self) -> None:
        """Tell the field and the viewers (lock held)."""
        field = self._field
        world = self._world
        if (
            field is not None
            and world.goal is not None
            and not field.edit(free=self._field_free(world), goal=world.core_goal())
        ):
            self._reached_tick = None  # a field that cannot follow restarted
        self._emit(wire.movers_event(self.movers_json(), self._field_tick()))

    def _movers_tick(self) -> None:
        """The movers' part of one tick (lock held): every ``period`` ticks, move once."""
        if not self._movers:
            return
        self._mover_clock += 1
        if self._mover_clock % self._mover_period:
            return
        shape = self._world.free.shape
        goals = list(self._world.goals)
        robot = self._robot
        for m in self._movers:
            top, left, dr, dc = _advance(m, shape, goals)
            if robot is not None and m.covers(robot.cell, top, left):
                # the robot could not get out of the way: the mover stops at it
                robot.collisions += 1
                top, left, dr, dc = _advance(m, shape, [*goals, robot.cell])
            m.top, m.left, m.dr, m.dc = top, left, dr, dc
        self._movers_moved()


def _advance(m: Mover, shape, keep) -> tuple[int, int, int, int]:
    """Where ``m`` is after one move (top, left, dr, dc), bouncing off the grid's edges and
    off the cells of ``keep``: per axis, a blocked step turns that velocity round and stays."""
    h, w = shape
    top, left, dr, dc = m.top, m.left, m.dr, m.dc
    for axis in (0, 1):
        step = (dr, dc)[axis]
        if step == 0:
            continue
        t, lft = (top + step, left) if axis == 0 else (top, left + step)
        inside = t >= 0 and t + m.height <= h and lft >= 0 and lft + m.width <= w
        if not inside or any(m.covers(c, t, lft) for c in keep):
            if axis == 0:
                dr = -dr
            else:
                dc = -dc
            continue
        top, left = t, lft
    return top, left, dr, dc
