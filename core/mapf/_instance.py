"""A MAPF instance checked and put on the free cells' compact index.

The solvers work on the free cells numbered ``0 .. n - 1`` in row-major order, with a
table of each cell's 4-connected neighbours; every input check that names an argument
lives here, so `solve`, the fields and the REST route refuse the same things the same way.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass

import numpy as np

#: The moves of the MovingAI MAPF benchmark: 4-connected steps, one tick each (a wait is
#: the fifth choice, staying put).     d_row, d_col
MOVES_4 = np.array([(-1, 0), (0, 1), (1, 0), (0, -1)], dtype=np.int64)


@dataclass(frozen=True)
class Graph:
    """The free cells of a 2-D grid as a graph: ``cells[k]`` is free cell ``k``'s
    ``(row, col)``; ``index[row, col]`` its number (``-1`` on obstacles);
    ``neighbours[k]`` its up to 4 neighbours (int32, ``-1`` padding)."""

    shape: tuple[int, int]
    cells: np.ndarray  # (n, 2) int64
    index: np.ndarray  # (H, W) int32
    neighbours: np.ndarray  # (n, 4) int32

    @property
    def size(self) -> int:
        return len(self.cells)


def graph_of(free) -> Graph:
    """The 4-connected graph of a 2-D bool grid (True = free, (row, col), (0, 0) top-left)."""
    free = check_free_2d(free)
    height, width = free.shape
    cells = np.argwhere(free)
    index = np.full(free.shape, -1, dtype=np.int32)
    index[free] = np.arange(len(cells), dtype=np.int32)
    padded = np.full((height + 2, width + 2), -1, dtype=np.int32)
    padded[1:-1, 1:-1] = index
    rows, cols = cells[:, 0] + 1, cells[:, 1] + 1
    neighbours = np.stack([padded[rows + dr, cols + dc] for dr, dc in MOVES_4], axis=1)
    return Graph((height, width), cells, index, np.ascontiguousarray(neighbours, np.int32))


def check_free_2d(free) -> np.ndarray:
    """``free`` as a C-contiguous 2-D bool array, or a ValueError naming ``free``."""
    arr = np.asarray(free)
    if arr.dtype != np.bool_:
        raise ValueError(f"free must be a boolean array (True = free), got dtype {arr.dtype}")
    if arr.ndim != 2 or min(arr.shape) < 1:
        raise ValueError(f"free must be a non-empty 2-D grid, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def _cell(value, name: str, shape: tuple[int, int]) -> tuple[int, int]:
    if (
        isinstance(value, str | bytes)
        or not hasattr(value, "__len__")
        or len(value) != 2
        or not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in value)
    ):
        raise ValueError(f"{name} must be a (row, col) pair of integers, got {value!r}")
    row, col = int(value[0]), int(value[1])
    if not (0 <= row < shape[0] and 0 <= col < shape[1]):
        raise ValueError(f"{name} {(row, col)} is off the {shape[0]} x {shape[1]} map")
    return row, col


def check_cells(graph: Graph, cells, name: str, *, distinct: bool = True) -> np.ndarray:
    """The compact indices (int32) of a list of free ``(row, col)`` cells, pairwise
    distinct if ``distinct``; ValueError naming ``name[i]`` for one off the map, on an
    obstacle or shared."""
    if isinstance(cells, np.ndarray) and cells.ndim == 2 and cells.shape[1:] == (2,):
        cells = cells.tolist()
    if isinstance(cells, str | bytes) or not hasattr(cells, "__len__"):
        raise ValueError(f"{name} must be a list of (row, col) cells, got {cells!r}")
    out = np.empty(len(cells), dtype=np.int32)
    first: dict[int, int] = {}
    for i, value in enumerate(cells):
        row, col = _cell(value, f"{name}[{i}]", graph.shape)
        k = int(graph.index[row, col])
        if k < 0:
            raise ValueError(f"{name}[{i}] {(row, col)} is on an obstacle")
        if distinct and k in first:
            raise ValueError(
                f"{name}[{i}] {(row, col)} is also {name}[{first[k]}]: two agents on one cell"
            )
        first[k] = i
        out[i] = k
    return out


def check_instance(free, starts, goals) -> tuple[Graph, np.ndarray, np.ndarray]:
    """``(graph, starts, goals)`` of a MAPF instance, the cells as compact indices."""
    graph = graph_of(free)
    s = check_cells(graph, starts, "starts")
    g = check_cells(graph, goals, "goals")
    if len(s) != len(g):
        raise ValueError(f"starts and goals must be as long: {len(s)} starts, {len(g)} goals")
    return graph, s, g
