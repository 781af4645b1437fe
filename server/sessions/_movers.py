"""Moving obstacles on a session: rectangles that bounce, and the field follows them.

:class:`Movers` is the session's part: its movers, their period and clock. A mover is a
rectangle of cells ``[[r0, c0], [r1, c1]]`` (corners, inclusive) with a velocity
``[dr, dc]`` in cells per move; every ``period`` ticks each mover moves once.  A mover
bounces (that component of its velocity turns round) off the grid's edges and off the
goals, which it never covers.  It does not know the robot: the robot gets out of its way
(``_robot.py``: it never steps where a mover is or will be after the next move, and steps
aside when a mover is about to move onto it).  Only when the robot cannot (cornered, or
too slow) does a mover stop at it and bounce: that is a *collision*, counted in the
robot's JSON (``collisions``, must stay 0).  Mover cells are obstacles of the field:
``core.NeuralField.edit`` follows every move.  The session's grid (``free``) stays the map
the user painted; the field runs on the grid minus the movers.  Viewers get
``{"type": "movers", "movers": [...], "tick"}`` after every move.
"""

from __future__ import annotations

import dataclasses

import numpy as np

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
    """The session's moving obstacles: set, cleared, forecast and moved. Every method runs
    with the session's lock held."""

    def __init__(self) -> None:
        self.movers: tuple[Mover, ...] = ()
        self.period = 4
        self._clock = 0  # ticks since they were set
        self._shape: tuple = ()  # the grid they move on

    def __len__(self) -> int:
        return len(self.movers)

    def json(self) -> list[dict]:
        return [m.json() for m in self.movers]

    def set(self, movers, *, period: int, world, robot) -> None:
        """Replace the movers (JSON as ``POST /movers`` takes it) on ``world``'s grid; they
        may not cover a goal or the ``robot``'s cell (None: no robot)."""
        if world.free.ndim != 2:
            raise ValueError("movers: movers move on 2-D sessions only")
        if isinstance(period, bool) or not isinstance(period, int) or not 1 <= period <= MAX_PERIOD:
            raise ValueError(f"period: must be a whole number of ticks from 1 to {MAX_PERIOD}")
        keep = [("goal", g) for g in world.goals]
        if robot is not None:
            keep.append(("robot", robot))
        self.movers = tuple(check_movers(movers, world.free.shape, keep))
        self._shape = world.free.shape
        self.period = period
        self._clock = 0

    def clear(self) -> None:
        self.movers = ()

    def on_edit(self, event) -> None:
        """The world changed: movers off a grid of another shape are gone."""
        if self.movers and event.new.free.shape != event.old.free.shape:
            self.movers = ()

    def field_free(self, world) -> np.ndarray:
        """The grid the field runs on: ``world``'s, minus the movers."""
        if not self.movers or world.free.shape != self._shape:
            return world.free
        free = world.free.copy()
        for m in self.movers:
            free[m.top : m.top + m.height, m.left : m.left + m.width] = False
        return free

    def forecast(self, cell, ticks: int, goals):
        """Where the movers will be around ``cell``: ``(corner, blocked)`` with
        ``blocked[j]`` the cells of a window around ``cell`` (``corner`` its top-left) that
        movers cover after ``j`` more ticks (``j = 0``: now), ``j = 0 .. ticks``; movers
        move as they will if nothing stops them.  None without movers."""
        if not self.movers:
            return None
        shape = self._shape
        reach = ticks + 1
        r0, c0 = max(cell[0] - reach, 0), max(cell[1] - reach, 0)
        r1, c1 = min(cell[0] + reach + 1, shape[0]), min(cell[1] + reach + 1, shape[1])
        blocked = np.zeros((ticks + 1, r1 - r0, c1 - c0), dtype=bool)
        goals = list(goals)
        for m in self.movers:
            ghost = dataclasses.replace(m)
            for j in range(ticks + 1):
                if j and (self._clock + j) % self.period == 0:
                    ghost.top, ghost.left, ghost.dr, ghost.dc = _advance(ghost, shape, goals)
                top, left = max(ghost.top, r0), max(ghost.left, c0)
                bottom = min(ghost.top + m.height, r1)
                right = min(ghost.left + m.width, c1)
                if top < bottom and left < right:
                    blocked[j, top - r0 : bottom - r0, left - c0 : right - c0] = True
        return (r0, c0), blocked

    def tick(self, goals, robot) -> tuple[bool, int]:
        """The movers' part of one tick: every ``period`` ticks, move once, bouncing off the
        edges and the ``goals``; ``(moved, collisions)``, a collision being a mover that
        could not miss the ``robot``'s cell (None: no robot) and stopped at it."""
        if not self.movers:
            return False, 0
        self._clock += 1
        if self._clock % self.period:
            return False, 0
        goals = list(goals)
        collisions = 0
        for m in self.movers:
            top, left, dr, dc = _advance(m, self._shape, goals)
            if robot is not None and m.covers(robot, top, left):
                # the robot could not get out of the way: the mover stops at it
                collisions += 1
                top, left, dr, dc = _advance(m, self._shape, [*goals, robot])
            m.top, m.left, m.dr, m.dc = top, left, dr, dc
        return True, collisions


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
