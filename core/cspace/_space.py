"""``CSpace``: the joint-space grid of a ``PlanarArm`` among obstacles, and paths in it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._errors import OptionError
from .._options import make_options
from .._validate import check_choice, check_int
from ._kernel import link_blocked
from ._obstacles import Obstacles
from ._reference import link_blocked_reference, segment_point_distance, segment_polygon_distance

TWO_PI = 2.0 * math.pi
IMPLEMENTATIONS = ("compiled", "reference")


def build_cspace(arm, obstacles: Obstacles, resolution, implementation: str) -> CSpace:
    """The C-space of ``arm`` among ``obstacles`` (``PlanarArm.cspace`` checks the rest)."""
    resolution = check_int(resolution, "resolution", minimum=3)
    implementation = check_choice(implementation, "implementation", IMPLEMENTATIONS)
    n = arm.links
    delta = TWO_PI / resolution
    origins = np.array([0.0 if lim is None else lim[0] for lim in arm.joint_limits])
    lengths = np.ascontiguousarray(arm.link_lengths, dtype=np.float64)
    half = arm.thickness / 2.0
    free = np.ones((resolution,) * n, dtype=bool)
    for link in range(n):
        if implementation == "compiled":
            flat = link_blocked(
                link,
                lengths,
                origins,
                delta,
                resolution,
                half,
                obstacles.circles,
                obstacles.vertices,
                obstacles.starts,
                obstacles.bounds,
            )
        else:
            flat = link_blocked_reference(
                link, lengths, origins, delta, resolution, half, obstacles
            )
        blocked = flat.reshape((resolution,) * (link + 1) + (1,) * (n - 1 - link))
        free &= ~blocked
    for axis, lim in enumerate(arm.joint_limits):
        if lim is not None:
            # a cell is inside the limits only when all of it is (its upper edge <= hi)
            upper = lim[0] + delta * np.arange(1, resolution + 1)
            inside = upper <= lim[1] + 1e-12 * max(1.0, abs(lim[1]))
            shape = [1] * n
            shape[axis] = resolution
            free &= inside.reshape(shape)
    free.flags.writeable = False
    return CSpace(arm, obstacles, free, resolution, tuple(float(v) for v in origins))


@dataclass(frozen=True, eq=False)
class ArmPath:
    """A plan in joint space, as angles and tip points (:meth:`CSpace.plan`).

    Attributes
    ----------
    reached : bool
    cells : (k, links) int64 -- the C-space cells visited (``result.path``)
    angles : (m, links) float64 [rad] -- unwrapped, continuous: ``angles[0]`` is the start as
        given, then the cells' centre poses, then the goal (shifted by whole turns to follow
        the path) when reached
    tip : (m, 2) float64 [m] -- the tip at each of ``angles``
    cost : float -- the metric's cost of ``cells`` in cell moves
    result : core.PlanResult -- what ``core.plan`` returned
    """

    reached: bool
    cells: np.ndarray
    angles: np.ndarray
    tip: np.ndarray
    cost: float
    result: object = field(repr=False)

    def to_dict(self) -> dict:
        """JSON-ready plain types."""
        r = self.result
        return {
            "reached": bool(self.reached),
            "path": self.angles.tolist(),
            "tip": self.tip.tolist(),
            "cells": self.cells.tolist(),
            "cost": float(self.cost),
            "ticks": None if r.ticks is None else int(r.ticks),
            "engine": r.engine,
            "reason": r.reason,
            "warnings": list(r.warnings),
        }


class CSpace:
    """The configuration space of an arm on a grid (made by :meth:`PlanarArm.cspace`).

    Attributes
    ----------
    arm : PlanarArm
    free : bool ndarray, shape ``(resolution,) * links`` (read-only)
        Axis ``i`` is joint ``i``; ``True`` = no pose of the cell collides.
    periodic : tuple of bool
        Per axis: the joint turns fully (no limits).
    resolution : int
    delta : float
        Cell width [rad], ``2*pi / resolution``.
    origins : tuple of float
        Where each axis starts [rad]: 0 for a joint that turns fully, ``lo`` for a limited one.
    """

    def __init__(self, arm, obstacles: Obstacles, free: np.ndarray, resolution: int, origins):
        self.arm = arm
        self.obstacles = obstacles
        self.free = free
        self.resolution = int(resolution)
        self.delta = TWO_PI / self.resolution
        self.origins = tuple(origins)
        self.periodic = tuple(lim is None for lim in arm.joint_limits)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.free.shape

    def __repr__(self) -> str:
        share = self.free.mean() if self.free.size else 0.0
        return f"CSpace({self.arm!r}, resolution={self.resolution}, free={share:.1%})"

    def angles(self, cell) -> np.ndarray:
        """The centre pose of a cell [rad]: ``origin + 2*pi*(i + 0.5) / resolution`` per
        axis; ``(links,)``, or ``(k, links)`` for ``k`` cells."""
        c = np.asarray(cell, dtype=np.float64)
        if c.shape[-1:] != (self.arm.links,):
            raise ValueError(f"cell must hold {self.arm.links} indices, got shape {c.shape}")
        return np.asarray(self.origins) + self.delta * (c + 0.5)

    def cell(self, q, name: str = "q") -> tuple[int, ...]:
        """The cell holding pose ``q`` [rad] (wrapped on periodic axes; ValueError outside a
        joint's limits)."""
        try:
            q = np.array(q, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise ValueError(f"{name} must be {self.arm.links} joint angles [rad]") from None
        if q.shape != (self.arm.links,) or not np.all(np.isfinite(q)):
            raise ValueError(f"{name} must be {self.arm.links} finite joint angles [rad], got {q}")
        out = []
        for axis, (v, lim) in enumerate(zip(q, self.arm.joint_limits, strict=True)):
            if lim is None:
                i = math.floor((v % TWO_PI) / self.delta)
            else:
                if not lim[0] <= v <= lim[1]:
                    raise ValueError(
                        f"{name}[{axis}] = {v:g} rad is outside joint {axis}'s limits "
                        f"[{lim[0]:g}, {lim[1]:g}]"
                    )
                i = math.floor((v - lim[0]) / self.delta)
            out.append(min(max(i, 0), self.resolution - 1))
        return tuple(out)

    def clearance(self, q) -> float:
        """How far pose ``q``'s links stay from the obstacles [m] (<= 0: it collides)."""
        pts = self.arm.points(q)
        a, b = pts[:-1], pts[1:]
        best = math.inf
        for x, y, r in self.obstacles.circles:
            best = min(best, float(np.min(segment_point_distance(a, b, np.array([x, y])) - r)))
        for poly in self.obstacles.polygons:
            best = min(best, float(np.min(segment_polygon_distance(a, b, poly))))
        return best - self.arm.thickness / 2.0

    def path_angles(self, cells, start=None, goal=None) -> np.ndarray:
        """Cells' centre poses as one continuous joint path [rad] (``(m, links)``).

        Steps across the seam are unwrapped (no jump of ~2*pi). With ``start`` the path is
        shifted by whole turns to begin at it and ``start`` itself comes first; with
        ``goal`` (when the last cell holds it) the goal, shifted by whole turns to follow
        the path, comes last; a path of one cell is just ``start`` (and ``goal`` unless it
        is ``start``). Moving linearly between consecutive entries never collides.
        """
        centres = self.angles(np.asarray(cells, dtype=np.int64).reshape(-1, self.arm.links))
        path = np.unwrap(centres, axis=0)
        if len(path) == 1 and start is not None:
            # start and end in one cell: no pose of a free cell collides and the cell is a
            # box, so the straight move start -> goal is safe; no detour through its centre
            s = np.asarray(start, dtype=np.float64)
            if goal is None:
                return s[None]
            g = np.asarray(goal, dtype=np.float64)
            g = g + TWO_PI * np.round((s - g) / TWO_PI)
            return s[None] if np.max(np.abs(g - s)) <= 1e-12 else np.stack([s, g])
        parts = []
        if start is not None:
            s = np.asarray(start, dtype=np.float64)
            path = path + TWO_PI * np.round((s - path[0]) / TWO_PI)
            if np.max(np.abs(s - path[0])) > 1e-12:
                parts.append(s[None])
        parts.append(path)
        if goal is not None:
            g = np.asarray(goal, dtype=np.float64)
            g = g + TWO_PI * np.round((path[-1] - g) / TWO_PI)
            if np.max(np.abs(g - path[-1])) > 1e-12:
                parts.append(g[None])
        return np.concatenate(parts)

    def check_pose(self, q, name: str) -> tuple[int, ...]:
        """The free cell of pose ``q``, or a ValueError naming ``name`` and why it is not."""
        cell = self.cell(q, name)
        if not self.free[cell]:
            clearance = self.clearance(q)
            where = ", ".join(map(str, cell))
            if clearance <= 0:
                raise ValueError(f"{name}: the pose collides with an obstacle (cell [{where}])")
            if any(
                lim is not None and self.origins[a] + self.delta * (cell[a] + 1) > lim[1]
                for a, lim in enumerate(self.arm.joint_limits)
            ):
                raise ValueError(
                    f"{name}: cell [{where}] runs past a joint limit, so it is blocked; "
                    "move the pose inside or raise the resolution"
                )
            raise ValueError(
                f"{name}: the pose clears the obstacles by only {clearance:.3g} m, and its "
                f"cell [{where}] is blocked (some pose in the cell may collide); move it "
                "away or raise the resolution"
            )
        return cell

    def plan(self, start, goal, options=None, **kwargs) -> ArmPath:
        """Plan from pose ``start`` to pose ``goal`` [rad] with ``core.plan`` on this grid
        (periodic on the joints that turn fully; ``options``, a ``PlanOptions``, and any
        other ``core.plan`` keyword)."""
        from .._plan import plan  # numba engines: loaded when an arm first plans

        options = make_options(options, **kwargs)
        if options.periodic is not False:
            raise OptionError(
                "periodic", "periodic: set by the arm's joint limits, not by the caller"
            )
        s = self.check_pose(start, "start")
        g = self.check_pose(goal, "goal")
        result = plan(self.free, s, g, options, periodic=self.periodic)
        angles = self.path_angles(
            result.path,
            start=np.asarray(start, dtype=np.float64).reshape(-1),
            goal=np.asarray(goal, dtype=np.float64).reshape(-1) if result.reached else None,
        )
        return ArmPath(
            reached=bool(result.reached),
            cells=result.path,
            angles=angles,
            tip=self.arm.tip(angles),
            cost=float(result.cost),
            result=result,
        )
