"""What each planner did, cell by cell: the search's expansion order beside the field's wave.

:func:`search_trace` runs core's own A* (``core._astar``, the heap or bucket-ring search
``plan(engine="astar")`` runs when jump point search does not apply) with its expansion
trace on: the order in which cells were closed, their ``g`` and ``h``, and when each cell
entered the open set, so the open set after any number of expansions can be drawn.
``algorithm="dijkstra"`` is the same search with the heuristic zero (uniform-cost search;
under a metric where every move costs 1, ``chebyshev`` or ``manhattan`` without cell
costs, it is breadth-first search, one ring of hops after another).

:func:`wave_trace` runs the field (``engine="field"``: Eq. 4-5 tick by tick) until the
start fires and reads from its LTA the tick each neuron first fired: by the theorem
(docs/design.md §1.3) ``LTA = max(0, n - D)`` after ``n`` ticks, so a neuron with LTA > 0
first fired at tick ``n - LTA + 1 = D + 1`` and toggles at every tick after; the neurons
with LTA 0 had not fired yet when the field stopped.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ._astar import astar_setup, astar_traced
from ._options import PlanOptions, make_options
from ._plan import plan
from ._problem import make_problem

ALGORITHMS = ("astar", "dijkstra")


@dataclass(frozen=True, eq=False)
class SearchTrace:
    """What :func:`search_trace` saw.

    Attributes
    ----------
    algorithm : str
        ``"astar"`` or ``"dijkstra"``.
    path : (k, ndim) int64 ndarray, or None
        The path found, start to goal (None: no goal reachable).
    cost : float
        Its cost (``inf`` when none).
    order : (E, ndim) int64 ndarray
        The cells closed (expanded), in order; the goal reached is the last.
    g, h : (E,) float64 ndarrays
        Each closed cell's cost from the start and heuristic (0 for Dijkstra); ``g + h``
        never decreases along ``order`` (the heuristic is consistent).
    opened : int64 ndarray of the grid's shape
        How many cells were closed when the cell first entered the open set (0: the start),
        -1 if it never did.
    closed : int64 ndarray of the grid's shape
        The cell's place in ``order``, -1 if it was never closed.
    """

    algorithm: str
    path: np.ndarray | None
    cost: float
    order: np.ndarray
    g: np.ndarray
    h: np.ndarray
    opened: np.ndarray
    closed: np.ndarray

    @property
    def expanded(self) -> int:
        """Cells closed."""
        return int(self.order.shape[0])

    def open_sizes(self) -> np.ndarray:
        """``(E + 1,)`` int64: the open set's size after ``s`` expansions, ``s = 0..E``
        (a cell is open after ``s`` when ``opened <= s`` and it is not closed before)."""
        e = self.expanded
        entered = np.bincount(self.opened[self.opened >= 0], minlength=e + 1)[: e + 1]
        left = np.bincount(self.closed[self.closed >= 0] + 1, minlength=e + 1)[: e + 1]
        return np.cumsum(entered) - np.cumsum(left)


def search_trace(
    free,
    start,
    goal,
    options: PlanOptions | None = None,
    *,
    algorithm: str = "astar",
    cost=None,
    **kwargs,
) -> SearchTrace:
    """A* (or Dijkstra) from ``start`` to the nearest goal, with its expansion trace.

    ``free``, ``start``, ``goal``, ``cost`` and the options (``metric``, ``corner_cutting``,
    ``periodic``; the others do not change a search) as :func:`core.plan` takes them.
    The path and cost are those of the same search untraced (``core._astar.astar_path``).

    >>> free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    >>> t = search_trace(free, (0, 0), (2, 0))
    >>> t.cost, t.order.tolist(), (t.g + t.h).tolist()
    (4.0, [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]], [2.0, 3.0, 4.0, 4.0, 4.0])
    >>> t.open_sizes().tolist()
    [1, 1, 2, 3, 3, 2]
    >>> search_trace(free, (0, 0), (2, 0), algorithm="dijkstra").expanded
    7
    """
    if algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm: expected one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    options = make_options(options, **kwargs)
    problem = make_problem(free, start, goal, options, cost)
    lat = problem.lat
    setup = astar_setup(lat, problem.costs, problem.cost)
    if algorithm == "dijkstra":
        setup = replace(setup, weights=np.zeros_like(setup.weights))
    goal_cells = np.asarray(problem.goals, dtype=np.int64).reshape(-1, lat.ndim)
    padded, along, seen = astar_traced(
        lat, setup, lat.index(problem.start), lat.indices(problem.goals), goal_cells
    )
    order = lat.cells(seen.order) if seen.order.size else np.zeros((0, lat.ndim), np.int64)
    return SearchTrace(
        algorithm=algorithm,
        path=lat.cells(padded) if padded.size else None,
        cost=float(along[-1]) if along.size else float("inf"),
        order=order,
        g=seen.g,
        h=_heuristic(order, goal_cells, lat.shape, lat.periodic, setup),
        opened=lat.unpad(seen.opened),
        closed=lat.unpad(seen.closed),
    )


def _heuristic(cells, goal_cells, shape, periodic, setup) -> np.ndarray:
    """The search's ``h`` at ``cells`` (``core._astar``'s, without its 1e-9 slack)."""
    gaps = np.abs(cells[:, None, :] - goal_cells[None, :, :])  # (E, goals, ndim)
    for axis, wraps in enumerate(periodic):
        if wraps:
            gaps[..., axis] = np.minimum(gaps[..., axis], shape[axis] - gaps[..., axis])
    gaps = -np.sort(-gaps, axis=-1)  # largest first
    h = (gaps * setup.weights).sum(axis=-1).min(axis=-1, initial=np.inf) * setup.scale
    return h if cells.shape[0] else np.zeros(0)


@dataclass(frozen=True, eq=False)
class WaveTrace:
    """What :func:`wave_trace` saw: ``fire`` (int64, the grid's shape) the tick each
    neuron first fired (-1: not by tick ``ticks``, or never: obstacles, unreached),
    ``ticks`` the tick the start fired (None: it never does; then nothing is traced),
    ``result`` the field's own plan."""

    fire: np.ndarray
    ticks: int | None
    result: object

    @property
    def fired(self) -> int:
        """Neurons that fired by tick ``ticks``."""
        return int((self.fire > 0).sum())

    def active(self, tick: int) -> np.ndarray:
        """The neurons active at ``tick`` (bool, the grid's shape): fired, at period 2."""
        return (self.fire > 0) & (self.fire <= tick) & ((tick - self.fire) % 2 == 0)


def wave_trace(
    free, start, goal, options: PlanOptions | None = None, *, cost=None, **kwargs
) -> WaveTrace:
    """The field's wave from ``goal`` until ``start`` fires (``plan(engine="field")``) and
    the tick each neuron first fired; arguments as :func:`core.plan` (no replanning; with
    STA noise the theorem, and so this reading, need not hold).

    >>> free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    >>> w = wave_trace(free, (0, 0), (2, 0))
    >>> w.ticks, w.fire.tolist()
    (5, [[5, 4, 4], [-1, -1, 3], [1, 2, 3]])
    """
    options = make_options(options, **kwargs)
    options = replace(options, engine="field", need_lta=True, replan=False)
    result = plan(free, start, goal, options, cost=cost)
    if result.ticks is None or result.lta is None:  # the start is never reached
        return WaveTrace(np.full(np.shape(free), -1, dtype=np.int64), None, result)
    lta = np.nan_to_num(result.lta, nan=0.0, neginf=0.0, posinf=0.0)
    fire = np.where(lta > 0, result.ticks - lta + 1, -1).astype(np.int64)
    return WaveTrace(fire=fire, ticks=int(result.ticks), result=result)
