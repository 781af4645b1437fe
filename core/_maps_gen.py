"""Seeded map generators: uniform random obstacles and the paper's 100 x 100 setup."""

from __future__ import annotations

import numbers

import numpy as np

from ._exact import bfs_hops
from ._validate import check_real, make_rng

PAPER_SHAPE = (100, 100)
PAPER_GOAL = (70, 10)
PAPER_START = (10, 90)


def random_map(shape, density, *, seed=None, keep_free=()) -> np.ndarray:
    """A grid whose cells are obstacles independently with probability ``density``.

    Parameters
    ----------
    shape : (int, int)
        ``(H, W)``.
    density : float
        Obstacle probability in [0, 1].
    seed : None, int or numpy Generator
    keep_free : iterable of (int, int)
        Cells forced free (e.g. start and goal).

    Returns
    -------
    free : (H, W) bool ndarray

    Examples
    --------
    >>> random_map((2, 3), 0.0).tolist()
    [[True, True, True], [True, True, True]]
    >>> bool(random_map((4, 4), 1.0, keep_free=[(1, 2)])[1, 2])
    True
    """
    shape = _check_shape(shape)
    density = check_real(density, "density")
    if not 0.0 <= density <= 1.0:
        raise ValueError(f"density must be in [0, 1], got {density!r}")
    rng = make_rng(seed)
    free = rng.random(shape) >= density
    for cell in keep_free:
        r, c = int(cell[0]), int(cell[1])
        if not (0 <= r < shape[0] and 0 <= c < shape[1]):
            raise ValueError(f"keep_free cell {(r, c)} is outside the {shape[0]} x {shape[1]} grid")
        free[r, c] = True
    return free


def _check_shape(shape) -> tuple[int, int]:
    if (
        not hasattr(shape, "__len__")
        or len(shape) != 2
        or not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in shape)
        or min(shape) < 1
    ):
        raise ValueError(f"shape must be a pair of positive integers, got {shape!r}")
    return int(shape[0]), int(shape[1])


def _blob(rng, shape, free):
    """Carve one irregular obstacle: a chain of overlapping random ellipses."""
    h, w = shape
    rows, cols = np.mgrid[0:h, 0:w]
    r, c = rng.uniform(0, h), rng.uniform(0, w)
    for _ in range(int(rng.integers(2, 6))):
        a, b = rng.uniform(2.0, 7.0), rng.uniform(2.0, 7.0)
        t = rng.uniform(0, np.pi)
        dr, dc = rows - r, cols - c
        u = dr * np.cos(t) + dc * np.sin(t)
        v = -dr * np.sin(t) + dc * np.cos(t)
        free[(u / a) ** 2 + (v / b) ** 2 <= 1.0] = False
        step = rng.uniform(3.0, 7.0)
        ang = rng.uniform(0, 2 * np.pi)
        r, c = r + step * np.cos(ang), c + step * np.sin(ang)


def paper_setup(seed=0):
    """The paper's simulation: 100 x 100 neurons, irregular random obstacles.

    Goal (70, 10), start (10, 90); both are free and connected (8-neighbourhood).

    Returns
    -------
    free : (100, 100) bool ndarray
    start, goal : (int, int)

    Examples
    --------
    >>> free, start, goal = paper_setup(seed=0)
    >>> free.shape, start, goal, bool(free[start] and free[goal])
    ((100, 100), (10, 90), (70, 10), True)
    """
    rng = make_rng(seed)
    rows, cols = np.mgrid[0 : PAPER_SHAPE[0], 0 : PAPER_SHAPE[1]]
    while True:
        free = np.ones(PAPER_SHAPE, dtype=bool)
        for _ in range(int(rng.integers(14, 20))):
            _blob(rng, PAPER_SHAPE, free)
        for cell in (PAPER_START, PAPER_GOAL):
            free[(rows - cell[0]) ** 2 + (cols - cell[1]) ** 2 <= 4] = True
        hops = bfs_hops(free, PAPER_GOAL[0], PAPER_GOAL[1], np.ones(8, dtype=bool), True)
        if hops[PAPER_START] >= 0:
            return free, PAPER_START, PAPER_GOAL
