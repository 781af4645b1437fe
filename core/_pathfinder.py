"""``PathFinder``: many start-goal queries on one map, the map prepared once (docs/design.md §10.6).

``plan(engine="astar")`` checks the grid, pads it and sets A* up on every call: on a
MovingAI map that fixed cost is larger than the search.  A ``PathFinder`` does it once,
on its own copy of the grid, and each query only checks its start and goal and searches.
It answers what ``plan(free, start, goal, engine="astar", ...)`` answers with the same
options (the same :class:`~core.PlanResult`, path for path), and under MovingAI's rule
(octile, no corner cutting, 2-D, no per-cell costs, one goal) it uses jump point search
with two inputs prepared for the map (see ``core._jps``):

* jump tables, built with the finder (a few passes over the grid; maps up to
  ``TABLE_MAX_CELLS`` cells, bigger ones scan cell by cell);
* landmarks: exact distances from ``LANDMARKS`` cells chosen far apart.  They cost about
  ``LANDMARKS`` Dijkstra fields to build, which pays when queries search much of the map
  (mazes); with ``landmarks="auto"`` they are built once the queries so far have expanded
  ``AUTO_AFTER`` times as many jump points as the map has free cells.
"""

from __future__ import annotations

import dataclasses
import threading

import numpy as np

from ._astar import _scratch, astar_run, astar_setup, quantum
from ._errors import OptionError
from ._exact import cost_field_padded
from ._jps import (
    NO_LANDMARKS,
    NO_TABLES,
    SQRT2,
    jps_applies,
    jps_search,
    jump_tables,
    landmark_slack,
)
from ._lattice import check_lattice_args
from ._metrics import is_chebyshev, metric_kernel, move_costs
from ._options import PlanOptions, choose_engine, make_options
from ._result import UNREACHABLE, PlanResult, Walk, build_result
from ._validate import check_cell, check_cost, check_free, check_goals, check_int, check_not_blocked

LANDMARKS = 8
AUTO_AFTER = 4.0  # jump points expanded per free cell before "auto" builds landmarks
LANDMARK_MAX_CELLS = 1 << 21  # padded cells; bigger maps get none (8 B per cell and landmark)
TABLE_MAX_CELLS = 1 << 23  # padded cells; bigger maps scan without jump tables (16 B per cell)


class PathFinder:
    """Cheapest paths between many start-goal pairs on one map (A*, prepared once).

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
        ``True`` = free space; 2-D grids are indexed ``(row, col)``.  The finder keeps its
        own copy: later changes to the array do not reach it (make a new finder).
    options : PlanOptions, optional
        As in :func:`core.plan`; a finder uses the metric, corner cutting and periodic
        axes (``OptionError`` for an engine other than ``"auto"``/``"astar"``, noise,
        MAXNET, ``max_steps``, ``goal_tolerance`` or ``nearest_reachable``: it finds
        the path as ``engine="astar"`` does, without an LTA or a controller).
    cost
        As in :func:`core.plan`; copied too.
    **kwargs
        Fields of :class:`PlanOptions` (``metric=``, ``corner_cutting=``, ``periodic=``).
    landmarks : "auto" or int >= 0
        Landmarks for jump point search (MovingAI's rule only; ignored otherwise):
        ``"auto"`` builds ``LANDMARKS`` of them once queries have expanded ``AUTO_AFTER``
        jump points per free cell (maps up to ``LANDMARK_MAX_CELLS`` cells), an int builds
        that many now (0 = never).

    Examples
    --------
    >>> free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    >>> finder = PathFinder(free, metric="octile", corner_cutting=False)
    >>> r = finder.plan((0, 0), (2, 0))
    >>> r.engine, r.cost, r.path.tolist()
    ('astar', 6.0, [[0, 0], [0, 1], [0, 2], [1, 2], [2, 2], [2, 1], [2, 0]])
    >>> finder.plan((2, 2), (2, 2)).path.tolist()
    [[2, 2]]
    """

    def __init__(
        self,
        free,
        options: PlanOptions | None = None,
        *,
        cost=None,
        landmarks="auto",
        **kwargs,
    ) -> None:
        options = finder_options(make_options(options, **kwargs))
        self.options = options
        self._choice = choose_engine(options, hops=False)
        obstacles = np.array(check_free(free), dtype=bool)  # a copy: the caller may edit theirs
        cost = check_cost(cost, obstacles)
        if cost is not None:
            cost = np.array(cost, dtype=np.float64)
        grid = obstacles if cost is None else obstacles & np.isfinite(cost)
        obstacles.flags.writeable = False
        grid.flags.writeable = False
        self._obstacles = obstacles
        self.free = grid
        kernel = metric_kernel(options.metric, grid.ndim)
        self._lat = lat = check_lattice_args(grid, options.periodic, options.corner_cutting)
        self._costs = move_costs(kernel)
        if cost is not None and np.all(cost[grid] == 1.0):
            cost = None  # as plan: unit cell costs change nothing
        self._cost = cost
        self._hops = is_chebyshev(kernel) and cost is None  # ticks = hops + 1, as plan's
        self._jps = cost is None and jps_applies(lat, self._costs, 1)
        # plain A*'s tables (a jump point search finder needs them for several goals only)
        self._setup = None if self._jps else astar_setup(lat, self._costs, cost)
        self._tables = NO_TABLES
        self._landmarks = NO_LANDMARKS
        self._lm_slack = 0.0
        self._auto = False
        self._expanded = 0
        self._lock = threading.Lock()
        if self._jps:
            if lat.size <= TABLE_MAX_CELLS:
                self._tables = jump_tables(lat.pfree, *lat.shape)
            self._inv_quantum = 1.0 / quantum(1.0, lat.n_free, SQRT2)
            if isinstance(landmarks, str) and landmarks == "auto":
                self._auto = lat.size <= LANDMARK_MAX_CELLS
            else:
                count = check_int(landmarks, "landmarks", minimum=0)
                if count:
                    self._use_landmarks(build_landmarks(lat, kernel, count))
        elif not (isinstance(landmarks, str) and landmarks == "auto"):
            check_int(landmarks, "landmarks", minimum=0)
        self._kernel = kernel

    def _use_landmarks(self, landmarks: np.ndarray) -> None:
        self._lm_slack = landmark_slack(landmarks)  # set first: a reader sees both or none
        self._landmarks = landmarks

    @property
    def jump_tables(self) -> bool:
        """Whether jump point search reads precomputed jump tables (maps up to
        ``TABLE_MAX_CELLS`` cells; bigger ones scan for jump points)."""
        return self._tables.shape[0] > 0

    @property
    def landmarks(self) -> int:
        """Landmarks built so far (jump point search's heuristic uses them)."""
        return int(self._landmarks.shape[1])

    def plan(self, start, goal) -> PlanResult:
        """The cheapest path from ``start`` to ``goal`` (a cell or a list of cells: the
        nearest), as ``core.plan(engine="astar")`` finds it on this map.

        Returns
        -------
        PlanResult
            ``engine="astar"``, ``lta=None``; ``reached=False`` with ``reason`` when no
            goal is reachable.
        """
        lat = self._lat
        start = check_not_blocked(check_cell(start, self._obstacles, "start"), self.free, "start")
        goals = check_goals(goal, self._obstacles)
        for i, g in enumerate(goals):
            check_not_blocked(g, self.free, "goal" if len(goals) == 1 else f"goal[{i}]")
        if self._jps and len(goals) == 1:
            path, along = self._jump(lat.index(start), lat.index(goals[0]))
        else:
            if self._setup is None:
                self._setup = astar_setup(lat, self._costs, self._cost)
            padded, along = astar_run(
                lat,
                self._setup,
                lat.index(start),
                lat.indices(goals),
                np.asarray(goals, dtype=np.int64).reshape(-1, lat.ndim),
            )
            path = lat.cells(padded) if along.size else None
        out = Walk(start)
        if path is None or along.size == 0:
            out.reason = UNREACHABLE
            out.ticks = None
            return build_result(out, self._choice)
        out.add(path)
        out.cost = float(along[-1])
        out.ticks = round(out.cost) + 1 if self._hops else None
        out.reached = True
        return build_result(out, self._choice)

    def _jump(self, start: int, goal: int):
        """Jump point search between padded cells: ``(cells, g along)`` or ``(None, [])``."""
        lat = self._lat
        scratch = _scratch(lat.size)
        cells, along, expanded = jps_search(
            lat.pfree,
            int(lat.strides[0]),
            start,
            goal,
            scratch.stamp,
            scratch.next_gen(),
            scratch.g,
            scratch.move,
            scratch.parent(),
            self._inv_quantum,
            self._tables,
            self._landmarks,
            self._lm_slack,
        )
        if self._auto:
            self._expanded += int(expanded)
            if self._expanded >= AUTO_AFTER * max(lat.n_free, 1):
                with self._lock:
                    if self._auto:
                        self._use_landmarks(build_landmarks(lat, self._kernel, LANDMARKS))
                        self._auto = False
        return (cells if along.size else None), along


def finder_options(options: PlanOptions) -> PlanOptions:
    """``options`` for A* (``engine="astar"``), refusing what a finder does not do."""
    for name in ("max_steps", "goal_tolerance"):
        if getattr(options, name) is not None:
            raise OptionError(name, f"{name}: a PathFinder does not take it; use plan")
    if options.nearest_reachable:
        raise OptionError(
            "nearest_reachable", "nearest_reachable: a PathFinder does not take it; use plan"
        )
    if options.engine not in ("auto", "astar"):
        raise OptionError(
            "engine", f"engine: a PathFinder runs A* ('astar'), not {options.engine!r}"
        )
    return dataclasses.replace(options, engine="astar")  # refuses noise and MAXNET


def build_landmarks(lat, kernel: np.ndarray, count: int) -> np.ndarray:
    """``(cells, count)`` float64 exact distances (inf unreachable) from ``count`` free
    cells chosen far apart (farthest-point: each the cell farthest from those before it,
    within the part of the map reachable from the first, which is the far end of the
    component holding the free cell nearest the middle of the flat layout)."""
    free_cells = np.flatnonzero(lat.pfree)
    out = np.empty((lat.size, count))
    if free_cells.size == 0 or count == 0:
        out[:] = np.inf
        return out
    seed = free_cells[free_cells.size // 2]
    dist = cost_field_padded(lat, np.array([seed]), kernel)
    reach = np.isfinite(dist)
    nearest = np.full(lat.size, np.inf)  # distance to the closest landmark so far
    pick = int(np.argmax(np.where(reach, dist, -1.0)))
    for k in range(count):
        dist = cost_field_padded(lat, np.array([pick]), kernel)
        out[:, k] = dist
        np.minimum(nearest, dist, out=nearest)
        pick = int(np.argmax(np.where(reach, nearest, -1.0)))
    return out
