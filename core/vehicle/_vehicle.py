"""``Vehicle``: a car-like robot's footprint, turning radius and gears, checked on entry."""

from __future__ import annotations

import math
import numbers

import numpy as np

from .._validate import check_bool, check_int


def _positive(value, name: str, *, minimum: float = 0.0, strict: bool = True) -> float:
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v > minimum if strict else v >= minimum)
    if not ok:
        relation = ">" if strict else ">="
        raise ValueError(f"{name} must be a finite number {relation} {minimum:g}, got {value!r}")
    return v


class Vehicle:
    """A car-like robot: a ``length`` x ``width`` rectangle centred on its pose (long side
    along the heading), a minimum turning radius, and forward-only or forward-and-reverse
    driving.

    Parameters
    ----------
    length, width : float [m] -- the footprint, ``> 0``
    turning_radius : float [m] -- the tightest turn of the pose's centre, ``> 0``
    reverse : bool -- may drive backwards (Reeds-Shepp-like) or forward only (Dubins-like)
    reverse_penalty : float -- reverse driving costs its length times this (``>= 1``)
    direction_change_penalty : float [m] -- added at every change between forward and
        reverse (``>= 0``)
    headings : int -- heading bins of the lattice, a multiple of 4, ``>= 8``

    Examples
    --------
    >>> car = Vehicle(length=0.5, width=0.3, turning_radius=1.0)
    >>> car
    Vehicle(length=0.5, width=0.3, turning_radius=1, reverse=False, headings=72)
    >>> Vehicle(length=0.5, width=0.3, turning_radius=0.0)
    Traceback (most recent call last):
    ...
    ValueError: turning_radius must be a finite number > 0, got 0.0
    """

    def __init__(
        self,
        length,
        width,
        turning_radius,
        reverse=False,
        *,
        reverse_penalty=1.0,
        direction_change_penalty=0.0,
        headings=72,
    ):
        self.length = _positive(length, "length")
        self.width = _positive(width, "width")
        self.turning_radius = _positive(turning_radius, "turning_radius")
        self.reverse = check_bool(reverse, "reverse")
        self.reverse_penalty = _positive(
            reverse_penalty, "reverse_penalty", minimum=1.0, strict=False
        )
        self.direction_change_penalty = _positive(
            direction_change_penalty, "direction_change_penalty", strict=False
        )
        self.headings = check_int(headings, "headings", minimum=8)
        if self.headings % 4:
            raise ValueError(
                f"headings must be a multiple of 4 (the lattice's quarter turns map bins to "
                f"bins), got {headings!r}"
            )
        if self.headings > 1440:
            raise ValueError(f"headings must be <= 1440, got {headings!r}")

    def __repr__(self) -> str:
        extra = ""
        if self.reverse_penalty != 1.0:
            extra += f", reverse_penalty={self.reverse_penalty:g}"
        if self.direction_change_penalty != 0.0:
            extra += f", direction_change_penalty={self.direction_change_penalty:g}"
        return (
            f"Vehicle(length={self.length:g}, width={self.width:g}, "
            f"turning_radius={self.turning_radius:g}, reverse={self.reverse}{extra}, "
            f"headings={self.headings})"
        )

    @property
    def footprint_radius(self) -> float:
        """Half the rectangle's diagonal [m]: the farthest footprint point from the pose."""
        return 0.5 * math.hypot(self.length, self.width)

    def footprint(self, pose) -> np.ndarray:
        """The rectangle's corners ``(4, 2)`` [m] at ``pose = (x, y, theta)``,
        counter-clockwise from the rear right.

        >>> Vehicle(2.0, 1.0, 1.0).footprint((0.0, 0.0, 0.0)).tolist()
        [[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]
        """
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        hl, hw = self.length / 2.0, self.width / 2.0
        local = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
        return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])

    def cspace(self, free, resolution, origin=(0.0, 0.0), *, ticks_per_cell=100):
        """The heading lattice of this vehicle on an occupancy grid: see
        :class:`~neurofield.core.vehicle.CarSpace`."""
        from ._space import CarSpace

        return CarSpace(self, free, resolution, origin, ticks_per_cell=ticks_per_cell)
