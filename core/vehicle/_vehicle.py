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


def _polygon(footprint) -> np.ndarray:
    """``footprint`` as a counter-clockwise ``(k, 2)`` float array, checked: 3 to
    ``MAX_VERTICES`` finite vertices, a positive area, no two edges crossing or touching
    but neighbours at their shared vertex (a simple polygon)."""
    try:
        pts = np.array(footprint, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(
            f"footprint must be a list of (x, y) vertices [m], got {footprint!r}"
        ) from None
    if pts.ndim != 2 or pts.shape[1] != 2 or not 3 <= len(pts) <= MAX_VERTICES:
        raise ValueError(
            f"footprint must be 3 to {MAX_VERTICES} (x, y) vertices [m], got shape {pts.shape}"
        )
    if not np.isfinite(pts).all():
        raise ValueError("footprint: every vertex must be finite")
    x, y = pts[:, 0], pts[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    scale = float(np.abs(pts).max())
    if abs(area) <= 1e-12 * max(scale, 1e-300) ** 2:
        raise ValueError("footprint: the polygon has no area")
    k = len(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def meet(a, b, c, d):  # closed segments ab and cd share a point
        d1, d2 = cross(c, d, a), cross(c, d, b)
        d3, d4 = cross(a, b, c), cross(a, b, d)
        if ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4)):
            return True

        def on(p, q, r):  # r on segment pq, given collinear
            return min(p[0], q[0]) <= r[0] <= max(p[0], q[0]) and min(p[1], q[1]) <= r[1] <= max(
                p[1], q[1]
            )

        return (
            (d1 == 0 and on(c, d, a))
            or (d2 == 0 and on(c, d, b))
            or (d3 == 0 and on(a, b, c))
            or (d4 == 0 and on(a, b, d))
        )

    for i in range(k):
        if np.array_equal(pts[i], pts[(i + 1) % k]):
            raise ValueError(f"footprint: vertices {i} and {(i + 1) % k} are the same point")
    for i in range(k):
        for j in range(i + 1, k):
            if j == i + 1 or (i == 0 and j == k - 1):
                continue  # neighbours share a vertex
            if meet(pts[i], pts[(i + 1) % k], pts[j], pts[(j + 1) % k]):
                raise ValueError(f"footprint: edges {i} and {j} cross (not a simple polygon)")
    return pts[::-1].copy() if area < 0 else pts


#: The most vertices a footprint polygon may have.
MAX_VERTICES = 64


class Vehicle:
    """A car-like robot: a ``length`` x ``width`` rectangle centred on its pose (long side
    along the heading), or a polygon ``footprint`` in the vehicle's frame; a minimum turning
    radius, and forward-only or forward-and-reverse driving.

    Parameters
    ----------
    length, width : float [m] -- the rectangle, ``> 0``; with ``footprint``, leave them out
        (they become the polygon's extent along and across the heading)
    turning_radius : float [m] -- the tightest turn of the pose's centre, ``> 0``
    reverse : bool -- may drive backwards (Reeds-Shepp-like) or forward only (Dubins-like)
    reverse_penalty : float -- reverse driving costs its length times this (``>= 1``)
    direction_change_penalty : float [m] -- added at every change between forward and
        reverse (``>= 0``)
    headings : int -- heading bins of the lattice, a multiple of 4, ``>= 8``
    footprint : sequence of (x, y) [m], optional -- a simple polygon (convex or not, 3 to 64
        vertices, either orientation) in the vehicle's frame: ``x`` along the heading,
        ``y`` to its left, the pose at ``(0, 0)`` (which need not be inside it)

    Examples
    --------
    >>> car = Vehicle(length=0.5, width=0.3, turning_radius=1.0)
    >>> car
    Vehicle(length=0.5, width=0.3, turning_radius=1, reverse=False, headings=72)
    >>> Vehicle(length=0.5, width=0.3, turning_radius=0.0)
    Traceback (most recent call last):
    ...
    ValueError: turning_radius must be a finite number > 0, got 0.0
    >>> wedge = Vehicle(turning_radius=1.0, footprint=[(-0.2, -0.15), (0.3, 0), (-0.2, 0.15)])
    >>> wedge.length, wedge.width, len(wedge.outline)
    (0.5, 0.3, 3)
    """

    def __init__(
        self,
        length=None,
        width=None,
        turning_radius=None,
        reverse=False,
        *,
        reverse_penalty=1.0,
        direction_change_penalty=0.0,
        headings=72,
        footprint=None,
    ):
        if footprint is None:
            self.polygon = None
            self.length = _positive(length, "length")
            self.width = _positive(width, "width")
        else:
            if length is not None or width is not None:
                raise ValueError("give length and width (a rectangle) or footprint, not both")
            self.polygon = _polygon(footprint)
            self.polygon.flags.writeable = False
            self.length = float(np.ptp(self.polygon[:, 0]))
            self.width = float(np.ptp(self.polygon[:, 1]))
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
        shape = "" if self.polygon is None else f"footprint={len(self.polygon)} vertices, "
        return (
            f"Vehicle({shape}length={self.length:g}, width={self.width:g}, "
            f"turning_radius={self.turning_radius:g}, reverse={self.reverse}{extra}, "
            f"headings={self.headings})"
        )

    @property
    def outline(self) -> np.ndarray:
        """The footprint's vertices ``(k, 2)`` [m] in the vehicle's frame, counter-clockwise
        (the rectangle's from the rear right)."""
        if self.polygon is not None:
            return self.polygon
        hl, hw = self.length / 2.0, self.width / 2.0
        return np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])

    @property
    def covers_pose(self) -> bool:
        """Whether the footprint holds its own pose ``(0, 0)`` (inside or on its boundary):
        always for the rectangle; a polygon need not (a trailer ahead of its hitch).  Only
        then does the pose cross free cells alone, which the A* 2-D bound relies on."""
        if self.polygon is None:
            return True
        xs, ys = self.polygon[:, 0], self.polygon[:, 1]
        inside = False
        k = len(xs)
        for i in range(k):
            ax, ay, bx, by = xs[i], ys[i], xs[(i + 1) % k], ys[(i + 1) % k]
            on_line = ax * by - ay * bx == 0
            if on_line and min(ax, bx) <= 0 <= max(ax, bx) and min(ay, by) <= 0 <= max(ay, by):
                return True  # on an edge
            if (ay > 0) != (by > 0) and ax - ay * (bx - ax) / (by - ay) > 0:
                inside = not inside
        return inside

    @property
    def footprint_radius(self) -> float:
        """The farthest footprint point from the pose [m] (half the rectangle's diagonal)."""
        if self.polygon is None:
            return 0.5 * math.hypot(self.length, self.width)
        return float(np.hypot(self.polygon[:, 0], self.polygon[:, 1]).max())

    def footprint(self, pose) -> np.ndarray:
        """The footprint's vertices ``(k, 2)`` [m] at ``pose = (x, y, theta)``,
        counter-clockwise (the rectangle's 4 corners from the rear right).

        >>> Vehicle(2.0, 1.0, 1.0).footprint((0.0, 0.0, 0.0)).tolist()
        [[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]]
        """
        x, y, th = (float(v) for v in pose)
        c, s = math.cos(th), math.sin(th)
        return self.outline @ np.array([[c, s], [-s, c]]) + np.array([x, y])

    def footprint_shape(self, margin: float, resolution: float) -> tuple:
        """The footprint grown by ``margin`` [m] in cells, as ``core.vehicle._geometry``'s
        ``shape_cells`` takes it (hashable: the primitives are cached by it)."""
        if self.polygon is None:
            return (
                "rect",
                (self.length / 2.0 + margin) / resolution,
                (self.width / 2.0 + margin) / resolution,
            )
        outline = tuple((float(x) / resolution, float(y) / resolution) for x, y in self.polygon)
        return ("polygon", outline, 0.5 + margin / resolution)

    def cspace(self, free, resolution, origin=(0.0, 0.0), *, cost=None, ticks_per_cell=100):
        """The heading lattice of this vehicle on an occupancy grid (and an optional cost
        grid): see :class:`~neurofield.core.vehicle.CarSpace`."""
        from ._space import CarSpace

        return CarSpace(self, free, resolution, origin, cost=cost, ticks_per_cell=ticks_per_cell)
