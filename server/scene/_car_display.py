"""What the 3-D scenes draw of a car (numpy only): its footprint as a prism (the polygon
triangulated by ear clipping, walls on every edge), the rotation of a heading about ``z``,
and the map's metres in scene cells (``x = (x_m - ox) / resolution``, ``y = (y_m - oy) /
resolution``: cell ``(row, col)``'s centre is ``(col + 1/2, H - row - 1/2)``, as the scenes
lie the map)."""

from __future__ import annotations

import math

import numpy as np


def outline_of(vehicle: dict) -> np.ndarray:
    """The footprint ``(k, 2)`` [m] in the vehicle's frame of a vehicle's JSON (``footprint``
    or the ``length`` x ``width`` rectangle centred on the pose), counter-clockwise."""
    if vehicle.get("footprint"):
        poly = np.asarray(vehicle["footprint"], dtype=np.float64)
    else:
        hl, hw = 0.5 * float(vehicle["length"]), 0.5 * float(vehicle["width"])
        poly = np.array([[-hl, -hw], [hl, -hw], [hl, hw], [-hl, hw]])
    return ccw(poly)


def ccw(poly: np.ndarray) -> np.ndarray:
    """``poly`` counter-clockwise (reversed when its signed area is negative)."""
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
    return poly if area >= 0 else poly[::-1].copy()


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _inside(p, a, b, c) -> bool:
    """``p`` inside or on triangle ``abc`` (counter-clockwise)."""
    return _cross(a, b, p) >= 0 and _cross(b, c, p) >= 0 and _cross(c, a, p) >= 0


def triangulate(poly: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles (vertex indices, counter-clockwise) covering the simple polygon ``poly``
    (counter-clockwise, convex or not): ear clipping."""
    left = list(range(len(poly)))
    out = []
    while len(left) > 3:
        for k in range(len(left)):
            i, j, m = left[k - 1], left[k], left[(k + 1) % len(left)]
            a, b, c = poly[i], poly[j], poly[m]
            if _cross(a, b, c) <= 0:
                continue  # a reflex (or flat) corner is no ear
            others = (poly[n] for n in left if n not in (i, j, m))
            if any(_inside(p, a, b, c) for p in others):
                continue
            out.append((i, j, m))
            del left[k]
            break
        else:  # only flat corners left (collinear vertices): a fan covers them
            out.extend((left[0], left[n], left[n + 1]) for n in range(1, len(left) - 1))
            return out
    out.append(tuple(left))
    return out


def prism(poly: np.ndarray, height: float) -> tuple[np.ndarray, np.ndarray]:
    """A mesh of the polygon ``poly`` (counter-clockwise) from ``z = 0`` to ``height``:
    ``(vertices (2k, 3) float32, faces (n, 3) uint32)``, faces wound outwards."""
    k = len(poly)
    bottom = np.column_stack([poly, np.zeros(k)])
    top = np.column_stack([poly, np.full(k, float(height))])
    tris = triangulate(poly)
    faces = [(i + k, j + k, m + k) for i, j, m in tris]  # the top, seen from above
    faces += [(m, j, i) for i, j, m in tris]  # the bottom, seen from below
    for i in range(k):
        n = (i + 1) % k
        faces += [(i, n, n + k), (i, n + k, i + k)]
    return np.vstack([bottom, top]).astype(np.float32), np.asarray(faces, dtype=np.uint32)


def heading_wxyz(theta: float) -> tuple[float, float, float, float]:
    """The quaternion ``(w, x, y, z)`` of a turn by ``theta`` about ``+z``."""
    return (math.cos(0.5 * theta), 0.0, 0.0, math.sin(0.5 * theta))


def scene_xy(x: float, y: float, resolution: float, origin) -> tuple[float, float]:
    """The scene point [cells] of a map point [m]."""
    return (x - origin[0]) / resolution, (y - origin[1]) / resolution
