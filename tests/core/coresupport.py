"""Independent references and hypothesis strategies for the core tests.

These are written from DESIGN.md, separately from core/, so a shared bug cannot hide.
"""

from __future__ import annotations

import heapq
import math
from collections import deque

import numpy as np
from hypothesis import strategies as st

STEPS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def move_ok(free, r, c, dr, dc, corner_cutting):
    """Whether the move (r, c) -> (r + dr, c + dc) is legal on ``free``."""
    h, w = free.shape
    nr, nc = r + dr, c + dc
    if not (0 <= r < h and 0 <= c < w and 0 <= nr < h and 0 <= nc < w):
        return False
    if not free[nr, nc] or not free[r, c]:
        return False
    return corner_cutting or dr == 0 or dc == 0 or bool(free[r + dr, c] and free[r, c + dc])


def hop_distance(free, goal, corner_cutting=True):
    """8-connected hop distance to ``goal`` (float, inf = unreachable), plain BFS."""
    dist = np.full(free.shape, math.inf)
    dist[goal] = 0
    queue = deque([goal])
    while queue:
        r, c = queue.popleft()
        for dr, dc in STEPS:
            if move_ok(free, r, c, dr, dc, corner_cutting) and dist[r + dr, c + dc] == math.inf:
                dist[r + dr, c + dc] = dist[r, c] + 1
                queue.append((r + dr, c + dc))
    return dist


def cost_to_goal(free, goal, kernel, corner_cutting=True):
    """Cheapest cost from each cell to ``goal`` under move costs ``kernel`` (heapq Dijkstra)."""
    kernel = np.asarray(kernel, dtype=float)
    dist = np.full(free.shape, math.inf)
    dist[goal] = 0.0
    heap = [(0.0, goal)]
    while heap:
        d, (r, c) = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        # predecessors p = (r, c) - (dr, dc) reach (r, c) with the move (dr, dc)
        for dr, dc in STEPS:
            cost = kernel[1 + dr, 1 + dc]
            pr, pc = r - dr, c - dc
            if not math.isfinite(cost) or not move_ok(free, pr, pc, dr, dc, corner_cutting):
                continue
            if d + cost < dist[pr, pc]:
                dist[pr, pc] = d + cost
                heapq.heappush(heap, (d + cost, (pr, pc)))
    return dist


@st.composite
def grids(draw, max_side=40, max_density=0.5, cells=1):
    """A random (H, W) bool grid and ``cells`` free cells on it (the first one is the goal)."""
    h = draw(st.integers(1, max_side))
    w = draw(st.integers(1, max_side))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    free = np.random.default_rng(seed).random((h, w)) >= density
    picked = []
    for _ in range(cells):
        cell = (draw(st.integers(0, h - 1)), draw(st.integers(0, w - 1)))
        free[cell] = True
        picked.append(cell)
    return (free, *picked)


def kernels():
    """Random custom 3 x 3 kernels: positive costs, some moves forbidden (inf)."""
    entry = st.one_of(st.floats(0.1, 10.0), st.just(math.inf))
    return (
        st.lists(entry, min_size=8, max_size=8)
        .filter(lambda xs: any(math.isfinite(x) for x in xs))
        .map(lambda xs: np.array([*xs[:4], 0.0, *xs[4:]]).reshape(3, 3))
    )
