"""Independent references and hypothesis strategies for the core tests.

These are written from docs/design.md (§1-§4, §10), separately from core/, so a shared bug
cannot hide: plain Python over cell tuples, no padding, no flat indices.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import deque

import numpy as np
from hypothesis import strategies as st


def steps(ndim):
    """The Moore moves of ``ndim`` axes (any order: these references never depend on it)."""
    return [d for d in itertools.product((-1, 0, 1), repeat=ndim) if any(d)]


STEPS = steps(2)


def as_periodic(periodic, ndim):
    return (bool(periodic),) * ndim if isinstance(periodic, bool) else tuple(periodic)


def neighbour(cell, d, shape, periodic):
    """``cell + d`` wrapped on periodic axes, or None off the grid."""
    out = []
    for v, dv, n, wrap in zip(cell, d, shape, periodic, strict=True):
        u = v + dv
        if wrap:
            u %= n
        elif not 0 <= u < n:
            return None
        out.append(u)
    return tuple(out)


def move_ok(free, cell, d, corner_cutting=True, periodic=False):
    """Whether the move ``cell -> cell + d`` is legal on ``free`` (docs/design.md §3).

    Both cells free; without corner cutting a move changing k >= 2 axes needs every cell
    reached by changing a non-empty proper subset of those axes free.
    """
    periodic = as_periodic(periodic, free.ndim)
    cell = tuple(cell)
    if not all(0 <= v < n for v, n in zip(cell, free.shape, strict=True)):
        return False
    m = neighbour(cell, d, free.shape, periodic)
    if m is None or not free[m] or not free[cell]:
        return False
    if corner_cutting:
        return True
    axes = [a for a, v in enumerate(d) if v]
    for k in range(1, len(axes)):
        for subset in itertools.combinations(axes, k):
            s = tuple(v if a in subset else 0 for a, v in enumerate(d))
            side = neighbour(cell, s, free.shape, periodic)
            if side is None or not free[side]:
                return False
    return True


def hop_distance(free, goal, corner_cutting=True, periodic=False):
    """Moore-neighbourhood hop distance to ``goal`` (float, inf = unreachable), plain BFS."""
    periodic = as_periodic(periodic, free.ndim)
    goal = tuple(goal)
    dist = np.full(free.shape, math.inf)
    dist[goal] = 0
    queue = deque([goal])
    moves = steps(free.ndim)
    while queue:
        cell = queue.popleft()
        for d in moves:
            # the coupling is symmetric, so BFS from the goal gives the distance to it
            if move_ok(free, cell, d, corner_cutting, periodic):
                m = neighbour(cell, d, free.shape, periodic)
                if dist[m] == math.inf:
                    dist[m] = dist[cell] + 1
                    queue.append(m)
    return dist


def cost_to_goal(
    free, goal, kernel, corner_cutting=True, periodic=False, cell_cost=None, goals=None
):
    """Cheapest cost from each cell to ``goal`` under move costs ``kernel`` (heapq Dijkstra).

    ``kernel[tuple(1 + d)]`` is the cost of the move ``d`` (inf = forbidden).  With
    ``cell_cost`` a move into ``m`` costs ``kernel[d] * cell_cost[m]`` and cells of infinite
    cost are blocked (docs/design.md §10.4); ``goals`` (a list of cells) replaces ``goal``: the cost
    to the nearest.
    """
    kernel = np.asarray(kernel, dtype=float)
    periodic = as_periodic(periodic, free.ndim)
    if cell_cost is not None:
        free = free & np.isfinite(cell_cost)
    dist = np.full(free.shape, math.inf)
    heap = []
    for g in goals if goals is not None else [goal]:
        dist[tuple(g)] = 0.0
        heap.append((0.0, tuple(g)))
    moves = steps(free.ndim)
    while heap:
        dcur, cell = heapq.heappop(heap)
        if dcur > dist[cell]:
            continue
        # predecessors p = cell - d reach cell with the move d
        for d in moves:
            cost = kernel[tuple(1 + v for v in d)]
            if cell_cost is not None:
                cost = cost * cell_cost[cell]  # the robot pays for entering ``cell``
            p = neighbour(cell, tuple(-v for v in d), free.shape, periodic)
            if p is None or not math.isfinite(cost):
                continue
            if not move_ok(free, p, d, corner_cutting, periodic):
                continue
            if dcur + cost < dist[p]:
                dist[p] = dcur + cost
                heapq.heappush(heap, (dcur + cost, p))
    return dist


def preset_kernel(name, ndim):
    """docs/design.md §3's presets, for a move changing k axes: chebyshev 1, manhattan 1 if k == 1
    else forbidden, octile sqrt(k), diagonal 3 if k == 1 else 1 (fig. 6 generalised)."""
    kernel = np.zeros((3,) * ndim)
    for d in steps(ndim):
        k = sum(1 for v in d if v)
        kernel[tuple(1 + v for v in d)] = {
            "chebyshev": 1.0,
            "manhattan": 1.0 if k == 1 else math.inf,
            "octile": math.sqrt(k),
            "diagonal": 3.0 if k == 1 else 1.0,
        }[name]
    return kernel


def literal_tick(x, w, free, goal, inhibition, y, corner_cutting=True, periodic=False):
    """One synchronous tick of Eq. 4 and 5, cell by cell (docs/design.md §1.2): the neighbourhood
    sum runs over the coupled Moore neighbours, D = 1 for them and -A for the neuron."""
    periodic = as_periodic(periodic, free.ndim)
    f = x > 0
    new_x = np.zeros_like(x)
    for cell in itertools.product(*(range(n) for n in free.shape)):
        if not free[cell]:
            new_x[cell] = x[cell]  # lambda = 0: an obstacle neuron never changes
            continue
        total = -inhibition * float(f[cell])
        for d in steps(free.ndim):
            if move_ok(free, cell, d, corner_cutting, periodic):
                total += float(f[neighbour(cell, d, free.shape, periodic)])
        disturbance = y if cell == tuple(goal) else 0.0
        new_x[cell] = max(x[cell] + disturbance + total, 0.0)
    new_w = w + np.abs((new_x > 0).astype(float) - f.astype(float))
    return new_x, new_w


@st.composite
def grids(draw, max_side=40, max_density=0.5, cells=1, ndim=2, min_side=1):
    """A random bool grid of ``ndim`` axes and ``cells`` free cells on it (the first one
    is the goal)."""
    shape = tuple(draw(st.integers(min_side, max_side)) for _ in range(ndim))
    density = draw(st.floats(0.0, max_density))
    seed = draw(st.integers(0, 2**32 - 1))
    free = np.random.default_rng(seed).random(shape) >= density
    picked = []
    for _ in range(cells):
        cell = tuple(draw(st.integers(0, n - 1)) for n in shape)
        free[cell] = True
        picked.append(cell)
    return (free, *picked)


@st.composite
def periodic_flags(draw, shape):
    """Periodic flags for ``shape``: a bool or one per axis, only on axes of >= 3 cells."""
    flags = tuple(n >= 3 and draw(st.booleans()) for n in shape)
    if draw(st.booleans()) and (all(flags) or not any(flags)):
        return flags[0] if flags else False
    return flags


@st.composite
def nd_cases(draw, ndims=(1, 3, 4), max_cells=600, cells=1, max_density=0.45):
    """``(free, periodic, *cells)`` on small grids of 1, 3 or 4 axes (or those given), some
    axes periodic; at most ``max_cells`` cells so the plain-Python references stay quick."""
    ndim = draw(st.sampled_from(ndims))
    side = max(1, round(max_cells ** (1 / ndim)))
    grid = draw(grids(max_side=side, max_density=max_density, cells=cells, ndim=ndim))
    periodic = draw(periodic_flags(grid[0].shape))
    return (grid[0], periodic, *grid[1:])


def kernels(ndim=2):
    """Random custom (3,) * ndim kernels: positive costs, some moves forbidden (inf)."""
    n = 3**ndim - 1
    entry = st.one_of(st.floats(0.1, 10.0), st.just(math.inf))
    return (
        st.lists(entry, min_size=n, max_size=n)
        .filter(lambda xs: any(math.isfinite(x) for x in xs))
        .map(lambda xs: np.array([*xs[: n // 2], 0.0, *xs[n // 2 :]]).reshape((3,) * ndim))
    )


@st.composite
def cell_costs(draw, shape, whole=True, top=5, blocked=0.1):
    """Per-cell costs for a grid of ``shape``: values in ``[1, top]`` (whole numbers when
    ``whole``), a fraction ``blocked`` of them ``inf``."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if whole:
        cost = rng.integers(1, top + 1, size=shape).astype(float)
    else:
        cost = rng.uniform(1.0, top, size=shape)
    cost[rng.random(shape) < blocked] = math.inf
    return cost


def path_cost(path, kernel, cell_cost=None):
    """docs/design.md §10.4's cost of a walk: a move ``k -> m`` costs ``kernel[d] * cell_cost[m]``
    (a step of more than one cell is a move across the seam of a periodic axis)."""
    kernel = np.asarray(kernel, dtype=float)
    total = 0.0
    for a, b in itertools.pairwise([tuple(int(v) for v in c) for c in path]):
        d = []
        for u, v in zip(a, b, strict=True):
            dv = v - u
            if abs(dv) > 1:
                dv = -int(np.sign(dv))
            d.append(dv)
        c = kernel[tuple(1 + v for v in d)]
        total += c * (1.0 if cell_cost is None else cell_cost[tuple(b)])
    return total
