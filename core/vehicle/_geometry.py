"""The footprint against the grid: which cell squares a rotated rectangle or polygon
touches.

Units here are cells: cell ``(cx, cy)`` (``x`` right, ``y`` up, integers) is the closed square
``[cx - 1/2, cx + 1/2] x [cy - 1/2, cy + 1/2]``, so a pose at the origin sits on cell
``(0, 0)``'s centre.  The test is the separating-axis theorem for two convex polygons: a
rectangle and a square are disjoint iff their projections are disjoint on one of the four
edge normals (two of the square, two of the rectangle).  Touching counts as touching (closed
sets), so the answer errs on the safe side by a boundary.

A polygon footprint (simple: convex or not) meets a closed square iff one of its edges
meets the square (separating axes again: a segment and a square are disjoint iff their
projections are disjoint on x, on y or on the segment's normal) or, when no edge does, the
square lies inside it (its centre is inside, by the crossing rule).  The polygon is tested
against squares grown to half side ``half`` (``1/2`` plus the margin): a polygon grown by a
disc of radius ``m`` meets a square iff the polygon meets the square grown by that disc,
which the square grown by ``m`` on each side contains.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, nogil=True)
def rect_touches_square(px, py, th, half_length, half_width, cx, cy):
    """Whether the rectangle centred at ``(px, py)`` with its long side along ``th`` (half
    extents ``half_length`` x ``half_width``) meets the closed unit square of cell
    ``(cx, cy)``."""
    c, s = math.cos(th), math.sin(th)
    ex = abs(c) * half_length + abs(s) * half_width  # the rectangle's reach along x
    ey = abs(s) * half_length + abs(c) * half_width
    dx, dy = cx - px, cy - py
    if abs(dx) > ex + 0.5 or abs(dy) > ey + 0.5:
        return False
    # the rectangle's own axes: project the square (centre and half extent) onto each
    u = dx * c + dy * s
    if abs(u) > half_length + 0.5 * (abs(c) + abs(s)):
        return False
    v = -dx * s + dy * c
    return abs(v) <= half_width + 0.5 * (abs(s) + abs(c))


@numba.njit(cache=True, nogil=True)
def _touched_cells(poses, half_length, half_width):
    """Every cell ``(cx, cy)`` some pose's rectangle touches, as a ``(k, 2)`` int64 array
    sorted by ``cx`` then ``cy`` (marked on a bitmap of the poses' bounding box)."""
    reach = math.hypot(half_length, half_width) + 1.0
    x0 = math.floor(poses[:, 0].min() - reach)
    y0 = math.floor(poses[:, 1].min() - reach)
    nx = math.ceil(poses[:, 0].max() + reach) - x0 + 1
    ny = math.ceil(poses[:, 1].max() + reach) - y0 + 1
    mark = np.zeros((nx, ny), dtype=np.bool_)
    for i in range(poses.shape[0]):
        px, py, th = poses[i, 0], poses[i, 1], poses[i, 2]
        for cx in range(math.floor(px - reach), math.ceil(px + reach) + 1):
            for cy in range(math.floor(py - reach), math.ceil(py + reach) + 1):
                if not mark[cx - x0, cy - y0] and rect_touches_square(
                    px, py, th, half_length, half_width, cx, cy
                ):
                    mark[cx - x0, cy - y0] = True
    idx = np.argwhere(mark)
    res = np.empty((idx.shape[0], 2), dtype=np.int64)
    for i in range(idx.shape[0]):
        res[i, 0] = idx[i, 0] + x0
        res[i, 1] = idx[i, 1] + y0
    return res


@numba.njit(cache=True, nogil=True)
def polygon_touches_square(xs, ys, cx, cy, half):
    """Whether the simple polygon with vertices ``(xs[i], ys[i])`` (cells, any orientation)
    meets the closed square of half side ``half`` centred on ``(cx, cy)``."""
    k = xs.shape[0]
    lo_x, hi_x, lo_y, hi_y = cx - half, cx + half, cy - half, cy + half
    for i in range(k):
        ax, ay = xs[i], ys[i]
        bx, by = xs[(i + 1) % k], ys[(i + 1) % k]
        if max(ax, bx) < lo_x or min(ax, bx) > hi_x or max(ay, by) < lo_y or min(ay, by) > hi_y:
            continue
        nx, ny = ay - by, bx - ax  # the edge's normal
        d = nx * (ax - cx) + ny * (ay - cy)
        if abs(d) <= half * (abs(nx) + abs(ny)):
            return True
    inside = False
    for i in range(k):
        ax, ay = xs[i], ys[i]
        bx, by = xs[(i + 1) % k], ys[(i + 1) % k]
        if (ay > cy) != (by > cy) and cx < ax + (cy - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


@numba.njit(cache=True, nogil=True)
def _touched_cells_polygon(poses, outline, half):
    """:func:`_touched_cells` for a polygon ``outline`` ``(k, 2)`` (cells, the vehicle's
    frame) tested against squares of half side ``half``."""
    reach = 0.0
    for j in range(outline.shape[0]):
        reach = max(reach, math.hypot(outline[j, 0], outline[j, 1]))
    reach += half + 1.0
    x0 = math.floor(poses[:, 0].min() - reach)
    y0 = math.floor(poses[:, 1].min() - reach)
    nx = math.ceil(poses[:, 0].max() + reach) - x0 + 1
    ny = math.ceil(poses[:, 1].max() + reach) - y0 + 1
    mark = np.zeros((nx, ny), dtype=np.bool_)
    k = outline.shape[0]
    xs = np.empty(k)
    ys = np.empty(k)
    for i in range(poses.shape[0]):
        px, py, th = poses[i, 0], poses[i, 1], poses[i, 2]
        c, s = math.cos(th), math.sin(th)
        for j in range(k):
            xs[j] = px + c * outline[j, 0] - s * outline[j, 1]
            ys[j] = py + s * outline[j, 0] + c * outline[j, 1]
        for cx in range(math.floor(xs.min() - half), math.ceil(xs.max() + half) + 1):
            for cy in range(math.floor(ys.min() - half), math.ceil(ys.max() + half) + 1):
                if not mark[cx - x0, cy - y0] and polygon_touches_square(xs, ys, cx, cy, half):
                    mark[cx - x0, cy - y0] = True
    idx = np.argwhere(mark)
    res = np.empty((idx.shape[0], 2), dtype=np.int64)
    for i in range(idx.shape[0]):
        res[i, 0] = idx[i, 0] + x0
        res[i, 1] = idx[i, 1] + y0
    return res


def shape_cells(poses, shape) -> np.ndarray:
    """The distinct cells ``(cx, cy)`` (``(k, 2)`` int64, sorted) that a footprint
    ``shape`` touches at any of ``poses`` (``(n, 3)``, cells and radians): ``("rect",
    half_length, half_width)`` (:func:`touched_cells`) or ``("polygon", outline, half)``
    with ``outline`` a tuple of ``(x, y)`` vertices in cells and ``half`` the squares' half
    side."""
    if shape[0] == "rect":
        return touched_cells(poses, shape[1], shape[2])
    poses = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    outline = np.ascontiguousarray(np.asarray(shape[1], dtype=np.float64).reshape(-1, 2))
    return _touched_cells_polygon(poses, outline, float(shape[2]))


def touched_cells(poses, half_length: float, half_width: float) -> np.ndarray:
    """The distinct cells ``(cx, cy)`` (``(k, 2)`` int64, sorted) that the rectangle touches at
    any of ``poses`` (``(n, 3)``: x, y, theta in cells and radians)."""
    poses = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
    return _touched_cells(poses, float(half_length), float(half_width))


def cell_runs(cells: np.ndarray) -> np.ndarray:
    """Cells ``(cx, cy)`` as runs ``(d_row, first_col, last_col)`` along grid rows (``(k, 3)``
    int64; ``d_row = -cy`` because rows grow downwards), the form the kernels test with one
    prefix-sum lookup per run."""
    if cells.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    rc = np.unique(np.stack([-cells[:, 1], cells[:, 0]], axis=1), axis=0)  # sorted by row, col
    runs = []
    start = 0
    for i in range(1, len(rc) + 1):
        if i == len(rc) or rc[i, 0] != rc[i - 1, 0] or rc[i, 1] != rc[i - 1, 1] + 1:
            runs.append((rc[start, 0], rc[start, 1], rc[i - 1, 1]))
            start = i
    return np.array(runs, dtype=np.int64)
