"""Distance fields to many goals: the oracle of PIBT and LaCAM.

``fields[i, k]`` is the number of 4-connected moves from free cell ``k`` to agent ``i``'s
goal (the compact index of ``core.mapf._instance.Graph``). One breadth-first search per
goal, all goals in one compiled call; the exact engine. The neural field (``engine="field"``,
``core.NeuralField`` with the ``manhattan`` metric: only the four axis moves couple)
computes the same numbers as ``tick - lta`` once its wave has died out, which
``tests/core/test_mapf_fields.py`` checks cell for cell.

Memory: 2 bytes per agent and free cell (``uint16``) on maps of fewer than 65,535 free
cells, else 4 (``uint32``); ``unreachable`` (the dtype's largest value) marks the cells
that cannot reach the goal. 1,000 goals on den520d (256 x 256, 28,178 free cells) hold
56 MB.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from ._instance import Graph, check_cells, graph_of

FIELD_ENGINES = ("exact", "field")


def field_dtype(n_free: int) -> np.dtype:
    """The smallest unsigned dtype holding every distance of an ``n_free``-cell map plus
    the ``unreachable`` marker (a distance is at most ``n_free - 1``)."""
    return np.dtype(np.uint16) if n_free < np.iinfo(np.uint16).max else np.dtype(np.uint32)


@numba.njit(cache=True, nogil=True, parallel=True)
def _bfs_fields(neighbours, goals, out, unreachable):
    """``out[i]``: BFS hop counts from every cell to ``goals[i]`` (``unreachable`` where
    none); the goals in parallel, one queue per thread."""
    n = neighbours.shape[0]
    for i in numba.prange(goals.size):
        row = out[i]
        row[:] = unreachable
        queue = np.empty(n, dtype=np.int32)
        queue[0] = goals[i]
        row[goals[i]] = 0
        head, tail = 0, 1
        while head < tail:
            v = queue[head]
            head += 1
            d = row[v] + 1
            for j in range(4):
                u = neighbours[v, j]
                if u >= 0 and row[u] == unreachable:
                    row[u] = d
                    queue[tail] = u
                    tail += 1


def bfs_fields(graph: Graph, goals: np.ndarray) -> np.ndarray:
    """``(len(goals), graph.size)`` hop counts to each goal (compact indices, see
    :func:`field_dtype`); the exact engine."""
    dtype = field_dtype(graph.size)
    out = np.empty((len(goals), graph.size), dtype=dtype)
    if len(goals):
        _bfs_fields(graph.neighbours, np.asarray(goals, np.int32), out, np.iinfo(dtype).max)
    return out


def neural_fields(free: np.ndarray, graph: Graph, goals: np.ndarray) -> np.ndarray:
    """:func:`bfs_fields` computed by the oscillatory neural field, one per goal.

    The field is run until its wave has died out (``NeuralField.quiet``); a neuron then
    holds ``lta = tick - D`` (D its hop distance, 4-connected) and an unreached one 0.
    """
    from neurofield.core._field import NeuralField

    dtype = field_dtype(graph.size)
    out = np.empty((len(goals), graph.size), dtype=dtype)
    rows, cols = graph.cells[:, 0], graph.cells[:, 1]
    for i, g in enumerate(goals):
        field = NeuralField(free, goal=tuple(int(v) for v in graph.cells[g]), metric="manhattan")
        limit = field.tick_limit()
        while not field.quiet and field.tick < limit:
            field.step()
        lta = field.lta[rows, cols]
        out[i] = np.where(lta > 0, field.tick - lta, np.iinfo(dtype).max)
    return out


@dataclass(frozen=True)
class DistanceFields:
    """One distance field per goal on a grid's free cells.

    ``compact[i, k]``: moves from free cell ``k`` (row-major order of the free cells) to
    goal ``i``; ``unreachable`` where there is no way. :meth:`grid` gives one as a
    ``(H, W)`` int64 array, ``-1`` on obstacles and unreachable cells.
    """

    graph: Graph
    compact: np.ndarray

    @property
    def unreachable(self) -> int:
        return int(np.iinfo(self.compact.dtype).max)

    @property
    def nbytes(self) -> int:
        return int(self.compact.nbytes)

    def grid(self, i: int) -> np.ndarray:
        out = np.full(self.graph.shape, -1, dtype=np.int64)
        d = self.compact[i].astype(np.int64)
        d[d == self.unreachable] = -1
        out[self.graph.cells[:, 0], self.graph.cells[:, 1]] = d
        return out


def distance_fields(free, goals, *, engine: str = "exact") -> DistanceFields:
    """Distance fields (4-connected moves) to each of ``goals`` on the bool grid ``free``.

    Parameters
    ----------
    free : bool (H, W) array, True = free, indexed ``(row, col)`` with (0, 0) top-left.
    goals : list of ``(row, col)`` free cells.
    engine : ``"exact"`` (breadth-first search, compiled, all goals in one call) or
        ``"field"`` (the oscillatory neural field, one wave per goal; slow, the same numbers).

    Returns
    -------
    DistanceFields; memory ``len(goals) * n_free * (2 or 4)`` bytes (see the module).

    Examples
    --------
    >>> free = np.array([[True, True, True], [False, False, True]])
    >>> f = distance_fields(free, [(0, 0), (1, 2)])
    >>> f.grid(0).tolist(), f.grid(1).tolist(), f.compact.dtype.name
    ([[0, 1, 2], [-1, -1, 3]], [[3, 2, 1], [-1, -1, 0]], 'uint16')
    """
    if engine not in FIELD_ENGINES:
        raise ValueError(f"engine must be one of {FIELD_ENGINES}, got {engine!r}")
    graph = graph_of(free)
    g = check_cells(graph, goals, "goals", distinct=False)
    if engine == "exact":
        return DistanceFields(graph, bfs_fields(graph, g))
    return DistanceFields(graph, neural_fields(np.asarray(free, dtype=bool), graph, g))
