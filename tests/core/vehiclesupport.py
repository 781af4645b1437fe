"""Independent references for the car tests, written from docs/design.md §11.3 and the
``core.vehicle`` docstring, not from its code: polygons and cell squares by the separating
axis theorem, Dubins segments integrated from their definition, and Dijkstra over an edge
list with heapq."""

from __future__ import annotations

import heapq
import itertools
import math

import numpy as np


def rectangle(pose, length, width):
    """Corners (4, 2) of a length x width rectangle centred on pose, long side along theta."""
    x, y, th = pose
    u = np.array([math.cos(th), math.sin(th)])
    v = np.array([-math.sin(th), math.cos(th)])
    c = np.array([x, y])
    return np.array(
        [
            c - u * length / 2 - v * width / 2,
            c + u * length / 2 - v * width / 2,
            c + u * length / 2 + v * width / 2,
            c - u * length / 2 + v * width / 2,
        ]
    )


def footprint_hits(free, pose, length, width, resolution, origin=(0.0, 0.0)):
    """Blocked cells (or off-map cells) the rectangle at pose touches: a list of (row, col).

    Separating axes, vectorised over the candidate cells: the rectangle and a cell square
    are disjoint iff their projections are disjoint on one of the rectangle's two edge
    normals or on x or y.
    """
    h, w = free.shape
    poly = rectangle(pose, length, width)
    xs, ys = poly[:, 0], poly[:, 1]
    c0 = math.floor((xs.min() - origin[0]) / resolution) - 1
    c1 = math.floor((xs.max() - origin[0]) / resolution) + 1
    r0 = h - 1 - (math.floor((ys.max() - origin[1]) / resolution) + 1)
    r1 = h - 1 - (math.floor((ys.min() - origin[1]) / resolution) - 1)
    rows, cols = np.meshgrid(np.arange(r0, r1 + 1), np.arange(c0, c1 + 1), indexing="ij")
    rows, cols = rows.ravel(), cols.ravel()
    inside = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    blocked = ~inside
    blocked[inside] = ~free[rows[inside], cols[inside]]
    rows, cols = rows[blocked], cols[blocked]
    x0 = origin[0] + cols * resolution
    y0 = origin[1] + (h - rows - 1) * resolution
    corners = np.stack(
        [
            np.stack([x0, y0], -1),
            np.stack([x0 + resolution, y0], -1),
            np.stack([x0 + resolution, y0 + resolution], -1),
            np.stack([x0, y0 + resolution], -1),
        ],
        1,
    )  # (k, 4, 2)
    th = pose[2]
    axes = np.array(
        [[1.0, 0.0], [0.0, 1.0], [math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]]
    )
    touch = np.ones(len(rows), dtype=bool)
    eps = 1e-12
    for n in axes:
        pr = poly @ n
        pc = corners @ n  # (k, 4)
        touch &= ~((pc.max(axis=1) < pr.min() - eps) | (pr.max() < pc.min(axis=1) - eps))
    return list(zip(rows[touch].tolist(), cols[touch].tolist(), strict=True))


def drive(pose, word, params, r):
    """The end pose of a Dubins word (segment letters, lengths over r) from pose, each arc
    integrated about its own centre."""
    x, y, th = pose
    for letter, u in zip(word, params, strict=False):
        s = u * r
        if letter == "S":
            x, y = x + s * math.cos(th), y + s * math.sin(th)
            continue
        sign = 1.0 if letter == "L" else -1.0
        cx, cy = x - sign * r * math.sin(th), y + sign * r * math.cos(th)
        th = th + sign * u
        x, y = cx + sign * r * math.sin(th), cy - sign * r * math.cos(th)
    return x, y, th


def dijkstra_to(n, src, dst, cost, goals):
    """Cost from every node to the nearest goal over edges src -> dst (float, inf)."""
    back = [[] for _ in range(n)]
    for a, b, c in zip(src.tolist(), dst.tolist(), cost.tolist(), strict=True):
        back[b].append((a, c))
    dist = np.full(n, np.inf)
    heap = []
    for g in np.asarray(goals).tolist():
        dist[g] = 0.0
        heap.append((0.0, g))
    heapq.heapify(heap)
    while heap:
        d, m = heapq.heappop(heap)
        if d > dist[m]:
            continue
        for k, c in back[m]:
            if d + c < dist[k]:
                dist[k] = d + c
                heapq.heappush(heap, (d + c, k))
    return dist


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def _segments_meet(a, b, c, d) -> bool:
    """Whether closed segments ab and cd share a point (orientations, then collinear overlap)."""

    def orient(p, q, r):
        v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
        return 0 if abs(v) < 1e-15 else (1 if v > 0 else -1)

    def within(p, q, r):
        return (
            min(p[0], q[0]) - 1e-15 <= r[0] <= max(p[0], q[0]) + 1e-15
            and min(p[1], q[1]) - 1e-15 <= r[1] <= max(p[1], q[1]) + 1e-15
        )

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 != o2 and o3 != o4:
        return True
    return (
        (o1 == 0 and within(a, b, c))
        or (o2 == 0 and within(a, b, d))
        or (o3 == 0 and within(c, d, a))
        or (o4 == 0 and within(c, d, b))
    )


def _inside(poly, p) -> bool:
    """Point p strictly inside the simple polygon (winding number, no crossing rule)."""
    total = 0.0
    for i in range(len(poly)):
        a = poly[i] - p
        b = poly[(i + 1) % len(poly)] - p
        total += math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)
    return abs(total) > math.pi


def polygon_hits(free, poly, resolution, origin=(0.0, 0.0), grow=0.0):
    """Blocked (or off-map) cells whose closed square, grown by ``grow`` [m] on every side,
    the simple polygon ``poly`` ((k, 2) [m], in the map's frame) touches: a list of (row, col).

    The classic test, not separating axes: two simple polygons meet iff an edge of one meets
    an edge of the other, or a vertex of one lies inside the other."""
    h, w = free.shape
    poly = np.asarray(poly, dtype=float)
    c0 = math.floor((poly[:, 0].min() - grow - origin[0]) / resolution) - 1
    c1 = math.floor((poly[:, 0].max() + grow - origin[0]) / resolution) + 1
    r0 = h - 1 - (math.floor((poly[:, 1].max() + grow - origin[1]) / resolution) + 1)
    r1 = h - 1 - (math.floor((poly[:, 1].min() - grow - origin[1]) / resolution) - 1)
    hits = []
    k = len(poly)
    for row in range(r0, r1 + 1):
        for col in range(c0, c1 + 1):
            if 0 <= row < h and 0 <= col < w and free[row, col]:
                continue
            x0 = origin[0] + col * resolution - grow
            y0 = origin[1] + (h - row - 1) * resolution - grow
            side = resolution + 2 * grow
            sq = np.array([[x0, y0], [x0 + side, y0], [x0 + side, y0 + side], [x0, y0 + side]])
            touch = any(
                _segments_meet(poly[i], poly[(i + 1) % k], sq[j], sq[(j + 1) % 4])
                for i in range(k)
                for j in range(4)
            )
            touch = touch or _inside(poly, sq[0])
            touch = touch or bool(np.all((poly[0] >= sq[0] - 1e-15) & (poly[0] <= sq[2] + 1e-15)))
            if touch:
                hits.append((row, col))
    return hits


def place(outline, pose):
    """The vehicle-frame polygon ``outline`` at ``pose`` (x, y, theta) in the map's frame."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    pts = np.asarray(outline, dtype=float)
    return np.stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]], 1)


def move_charge(prim, row, col, cost, radius):
    """The cost-weighted arc length [cells] of primitive ``prim`` from cell ``(row, col)``,
    written from the ``CarSpace`` docstring piece by piece: each piece between two sampled
    poses is ``radius * |dtheta|`` long on an arc (its chord on a straight), the pieces
    scaled to sum to the primitive's length, and a piece pays, per cell its chord crosses,
    that cell's cost times its share of the chord (1 off the map)."""
    poses = prim.poses
    pieces = []
    for a, b in itertools.pairwise(poses):
        turn = abs(b[2] - a[2])
        ds = radius * turn if turn > 1e-12 else math.hypot(b[0] - a[0], b[1] - a[1])
        pieces.append((ds, a, b))
    scale = prim.length / sum(ds for ds, _a, _b in pieces)
    h, w = cost.shape
    total = 0.0
    for ds, a, b in pieces:
        # where the chord crosses the cell borders (half-integers: centres are whole)
        ts = {0.0, 1.0}
        for axis in (0, 1):
            lo, hi = sorted((a[axis], b[axis]))
            for k in range(math.floor(lo) - 1, math.ceil(hi) + 2):
                edge = k + 0.5
                if lo < edge < hi:
                    ts.add((edge - a[axis]) / (b[axis] - a[axis]))
        ts = sorted(ts)
        for t0, t1 in itertools.pairwise(ts):
            tm = (t0 + t1) / 2
            x, y = a[0] + tm * (b[0] - a[0]), a[1] + tm * (b[1] - a[1])
            r, c = row - math.floor(y + 0.5), col + math.floor(x + 0.5)
            inside = 0 <= r < h and 0 <= c < w
            total += ds * scale * (t1 - t0) * (cost[r, c] if inside else 1.0)
    return total
