"""Metres on the wire: a 2-D grid's world frame and cells <-> points (x, y) [m].

The ROS map_server convention (docs/design.md §11): for a grid of H rows at ``resolution``
metres a cell with origin ``(ox, oy)`` (the lower-left corner), cell (row, col) has its
centre at
``x = ox + (col + 0.5) * resolution``, ``y = oy + (H - row - 0.5) * resolution``; the
formulas are ``core.maps.cell_to_world`` / ``world_to_cell``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from neurofield.core.maps import cell_to_world, world_to_cell


@dataclass(frozen=True)
class Frame:
    """Where a 2-D grid of ``shape`` lies in the world."""

    resolution: float  # [m/cell]
    origin: tuple[float, float]  # [m] the lower-left corner of cell (H - 1, 0)
    shape: tuple[int, int]

    def to_xy(self, cells) -> list[list[float]]:
        """Centres (x, y) [m] of ``cells`` ((k, 2) rows, cols)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        if cells.size == 0:
            return []
        xy = cell_to_world(
            cells, resolution=self.resolution, origin=self.origin, height=self.shape[0]
        )
        return np.asarray(xy, dtype=float).reshape(-1, 2).tolist()

    def to_cell(self, field: str, xy) -> tuple[int, int]:
        """The cell holding point ``xy`` [m]; ValueError naming ``field`` when it is not a
        point of the map."""
        try:
            x, y = (float(v) for v in xy)
        except (TypeError, ValueError):
            raise ValueError(f"{field}: expected [x, y] in metres, got {xy!r}") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"{field}: expected finite metres, got {xy!r}")
        row, col = (
            int(v)
            for v in world_to_cell(
                (x, y), resolution=self.resolution, origin=self.origin, height=self.shape[0]
            )
        )
        h, w = self.shape
        if not (0 <= row < h and 0 <= col < w):
            ox, oy = self.origin
            raise ValueError(
                f"{field}: ({x:g}, {y:g}) m is outside the map (x from {ox:g} to "
                f"{ox + w * self.resolution:g}, y from {oy:g} to {oy + h * self.resolution:g})"
            )
        return row, col


def frame_of(resolution, origin, shape, *, field: str = "resolution") -> Frame | None:
    """The frame of a grid of ``shape`` (None without a ``resolution``); ValueError naming
    ``field`` (or ``origin``) when it is not one."""
    if resolution is None:
        if origin is not None:
            raise ValueError("origin: give the resolution [m/cell] with it")
        return None
    if len(shape) != 2:
        raise ValueError(f"{field}: metres are for 2-D maps; this one has {len(shape)} axes")
    resolution = float(resolution)
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(
            f"{field}: must be a positive number of metres per cell, got {resolution!r}"
        )
    ox, oy = (0.0, 0.0) if origin is None else (float(origin[0]), float(origin[1]))
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise ValueError(f"origin: expected finite metres, got {origin!r}")
    return Frame(resolution, (ox, oy), (int(shape[0]), int(shape[1])))


def frame_of_meta(meta: dict, shape) -> Frame | None:
    """The frame a stored map's metadata records (an imported ROS map's), or None."""
    resolution, origin = meta.get("resolution"), meta.get("origin")
    ok = isinstance(resolution, int | float) and len(shape) == 2
    ok = ok and math.isfinite(resolution) and resolution > 0
    if not ok:
        return None
    if not (isinstance(origin, list) and len(origin) in (2, 3)):
        origin = None
    return frame_of(resolution, origin, shape)
