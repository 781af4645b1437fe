"""Incremental exact distances: the distance field repaired in place after cells change,
instead of planning it again from scratch.

The field kept is what :func:`~core.exact_distance` answers: the cost of the cheapest path
from every cell to the nearest goal, under the metric kernels, corner rule, wrapped axes
and per-cell costs ``core`` uses (docs/design.md §3, §10.4), on the padded flat layout of
:class:`~core._lattice.Lattice` (one move table for every engine).

The repair has two phases, each touching only the cells whose distance changes and their
neighbours (the raise/lower split of Stentz's D*, with the support rule of
``core._field_living`` in place of D*'s back-pointers):

1. **raise** — a cell ``v`` keeps its value ``g[v]`` while some allowed move ``v -> m``
   *supports* it: ``g[m] + c(v, m) <= g[v]`` with ``m`` free and not itself invalidated (a
   goal supports itself).  The cells next to an edit are checked; one without support has
   lost the way its value came by and is invalidated (``g = inf``), and the cells that
   relied on it (``g[k] >= g[v] + c(k, v)``) are checked in turn (one scan of its
   neighbours finds its support, its dependants and the valid cells it moves to).  Move
   costs are > 0, so support is acyclic: every value left has a chain of supports down to
   a goal, i.e. it is the cost of a real path on the new map, at least the new distance.
   With ``<=`` (not ``==``) a cell a cheaper way reaches is not invalidated; phase 2
   lowers it.
2. **lower** — Dijkstra from the values left, seeded with the new goals (0), the edited
   cells still valid (a cost changed: they offer it to their neighbours), the freed cells
   (without corner cutting also a freed cell's neighbours, which may move past it now)
   that a valid neighbour reaches for less than they hold, at that one-step look-ahead
   (an upper bound), and the valid cells an invalidated cell moves to, at their own value
   (phase 1 collected them: their pops offer it to the invalidated cells, which need no
   look-ahead of their own).  Before the edit no move improved any value; after phase 1 a
   move can only improve one where a seed starts, so once the queue is empty ``g`` solves
   the Bellman equation: the exact distance.

Phase 2's queue: where every move costs the same (chebyshev, manhattan, no per-cell
costs) a BFS queue, merged with the seeds sorted by value (each sorted by construction, so
cells leave in the order of their values); else the bucket queue of
:func:`~core._exact.dijkstra_buckets` (buckets just narrower than the cheapest move, a
popped cell is final; here doubly linked lists, so a lowered cell moves) whenever the
search from scratch uses one (the dearest move at most ``BUCKET_MAX_RATIO`` cheapest: every
preset, costmaps up to 64), and the indexed binary heap of
:func:`~core._exact.dijkstra_heap` otherwise.  The arithmetic is the search's (``g[m] +
base * cost[m]``), and the Bellman fixpoint with positive costs is unique, so the repaired
values are the same floats as a search from scratch; tests check every repair, on each
queue, against ``exact_distance``.

Cost: phase 1 scans each checked cell's neighbours once, phase 2 each settled cell's (and
each freed cell's); an edit changing the distances of a fraction ``f`` of the cells costs
some ``2 f`` neighbourhood scans a cell.  A BFS visit costs about 16 ns at 1024², a support
check some 65-85 ns (it does three things with each neighbour, and the queue's order is
data-dependent), a settled cell some 20 ns: an edit must change under a fiftieth of the
distances for a repair to beat a BFS by 10x; against a Dijkstra search (octile, costs: some
100 ns a cell) a repair wins whenever it changes less than about half the map
(``benchmarks/bench_repair.py``: the ``changed`` column).  Past ``repair_limit``, or once
it projects it will be far past it, the repair gives up and searches from scratch.  Blocked
cells hold ``-inf`` inside (so no test needs ``pfree``;
:attr:`IncrementalDistance.distance` shows ``inf``).
"""

from __future__ import annotations

import numpy as np

from ._exact import BUCKET_MAX_RATIO, NO_CELL_COST, cost_field_padded, dijkstra_heap
from ._lattice import _wrap_ghosts, check_lattice_args
from ._metrics import metric_kernel, move_costs, uniform_cost
from ._repair_kernels import (
    _apply_cost,
    _diff_grid,
    _lower_buckets,
    _lower_fifo,
    _lower_heap,
    _mark_blocked,
    _raise,
    _seeds,
)
from ._validate import check_cost, check_free, check_goals, check_not_blocked

__all__ = ["IncrementalDistance"]

_INF = np.inf
#: A repair whose first phase checks more cells than this fraction of the free cells (or
#: an edit changing half as many) gives up and searches from scratch.  Measured at 1024²
#: (benchmarks/bench_repair.py): a support check and a settled cell cost some 6 visits of
#: a BFS (where every move costs the same) and about 1.3 visits of a Dijkstra search, so
#: past these a repair no longer wins.
REPAIR_LIMIT = {"bfs": 1 / 6, "dijkstra": 2 / 3}
REPAIR_FLOOR = 256  # ... plus this many visits (small maps always repair)
#: Every ``REPAIR_STEP`` of the free cells checked (at least ``REPAIR_STEP_MIN`` checks)
#: the first phase projects its total (``_raise``: the queued cells' invalidation carried
#: on to the largest distance) and gives up when that passes ``REPAIR_EARLY`` times the
#: limit: an edit that cuts off much of the map costs a search and 1/32 of it, not a search
#: and the limit's worth (a repair checking fewer than 1/32 of the cells never projects).
REPAIR_STEP = 1 / 32
REPAIR_STEP_MIN = 1024
REPAIR_EARLY = 1.5


class DistanceRepair:
    """The distances ``g`` on one lattice and the two phases that repair them (module
    docstring): the move tables, phase 1's scratch and phase 2's three queues.

    The owner (:class:`IncrementalDistance`) changes the lattice's cells and the arrays
    ``pcost`` (flat padded per-cell costs) and ``isgoal`` it hands in, then asks for a
    :meth:`search` or a :meth:`repair`."""

    def __init__(self, lat, kernel, pcost: np.ndarray, percell: bool, isgoal: np.ndarray):
        self.lat = lat
        self.kernel = kernel
        costs = move_costs(kernel)
        self.off, self.side_start, self.side_off = lat.table(np.isfinite(costs))
        self.cost = np.ascontiguousarray(costs[np.isfinite(costs)])
        # phase 1's neighbours: the Moore moves a cell or its neighbour may make (the
        # reverse of Moore move d is move -1 - d), with the costs both ways
        back = costs[::-1]
        near = np.isfinite(costs) | np.isfinite(back)
        self.nbr, self.nside_start, self.nside_off = lat.table(near)
        self.fcost, self.bcost = costs[near].copy(), back[near].copy()
        self.pcost = pcost
        self.percell = percell
        self.isgoal = isgoal
        idx = np.int32 if lat.size < 2**31 else np.int64
        self.ring = np.empty(lat.size, dtype=idx)
        self.bnd = np.empty(lat.size, dtype=idx)
        self.inq = np.zeros(lat.size, dtype=np.bool_)
        self.seen = np.zeros(lat.size, dtype=np.int32)
        self.stamp = 0
        self._queues: dict[str, np.ndarray] = {}
        # one move cost everywhere: phase 2 is a BFS
        unit = uniform_cost(kernel)
        self.unit = unit if unit is not None and not percell else None
        self.g = np.zeros(0)

    def _scratch(self, *names: str) -> tuple[np.ndarray, ...]:
        """Phase 2's queue arrays (made when first needed; ``pos`` all -1, ``queued`` all
        False between repairs)."""
        size = self.lat.size
        if names[0] not in self._queues:
            for name in names:
                if name == "queued":
                    self._queues[name] = np.zeros(size, dtype=np.bool_)
                else:
                    self._queues[name] = np.full(size, -1, dtype=self.ring.dtype)
        return tuple(self._queues[name] for name in names)

    def search(self, sources: np.ndarray) -> None:
        """Distances from scratch to the padded cells ``sources``, as ``exact_distance``
        searches them (BFS, bucket or heap Dijkstra: the sums the repair adds), except that
        equal non-whole move costs are added up (Dijkstra) rather than multiplied by the
        hops.  Blocked cells (and the ghosts of non-periodic axes) hold -inf, the repair's
        sentinel."""
        lat = self.lat
        unit = uniform_cost(self.kernel)
        if unit is not None and unit != round(unit) and not self.percell:
            tables = (self.off, self.side_start, self.side_off, self.cost)
            common = (lat.pfree, lat.canon, lat.wrap)
            self.g = dijkstra_heap(*common, *tables, sources, self.pcost, self.percell)
        else:
            pcost = self.pcost if self.percell else None
            self.g = cost_field_padded(lat, sources, self.kernel, pcost)
        _mark_blocked(self.g, lat.pfree)
        self.inq.fill(False)

    def queue(self, highest: float) -> tuple[str, float, float]:
        """Phase 2's queue (module docstring): ``"bfs"``, ``"buckets"`` or ``"heap"``, with
        the buckets' inverse width (0 if none; also what the seeds are sorted by) and the
        dearest move, ``highest`` the dearest cost of a free cell."""
        cmin = float(self.cost.min()) if self.cost.size else 1.0
        cmax = float(self.cost.max()) * highest if self.cost.size else 1.0
        if cmax > BUCKET_MAX_RATIO * cmin:
            return "heap", 0.0, cmax
        return "bfs" if self.unit is not None else "buckets", 1.0 / (cmin * (1.0 - 1e-6)), cmax

    def repair(self, cells, added, highest, limit, early, step) -> tuple[int, int]:
        """Phase 1 then phase 2 after the padded cells ``cells`` changed (``added``: the
        goals new among them), phase 1 giving up past ``limit`` checks or a projection past
        ``early`` (every ``step`` checks).  Returns ``(checks, settled)``: phase 1's
        support checks (``-checks`` when it gave up) and the cells phase 2 settled (-1 when
        it gave up or did not run)."""
        lat = self.lat
        self.stamp += 2  # phase 1 marks cells with stamp - 1, the seeds with stamp
        if self.stamp >= np.iinfo(np.int32).max - 1:
            self.seen.fill(0)
            self.stamp = 2
        common = (lat.pfree, lat.canon, lat.wrap)
        # the hot kernels are compiled apart for a flat grid (canon None), without per-cell
        # costs (pcost None) and with corner cutting (sides None): no such tests inside
        bare = (lat.pfree, lat.canon if lat.wrap else None)
        pcost = self.pcost if self.percell else None
        moves = (self.off, self.side_start, self.side_off, self.cost)
        sides = self.nside_off if self.nside_off.size else None
        fast_sides = self.side_off if self.side_off.size else None
        near = (self.nbr, self.fcost, self.bcost, self.nside_start, sides)
        checks, _, nb = _raise(
            *bare, lat.offsets, *near, pcost, self.isgoal, self.g, cells, self.ring,
            self.inq, self.bnd, self.seen, self.stamp - 1, limit, early, step,
            1.0 / (float(self.cost.min()) if self.cost.size else 1.0),
        )  # fmt: skip
        if checks < 0:
            return checks, -1
        queue, inv, cmax = self.queue(highest)
        seeds = _seeds(
            *common, lat.offsets, *moves, self.pcost, self.percell, self.g, cells, added,
            self.bnd, nb, self.seen, self.stamp, inv,
        )  # fmt: skip
        if queue == "bfs":
            fifo = (self.off, self.side_start, fast_sides, self.unit, self.g, seeds)
            return checks, _lower_fifo(*bare, *fifo, self.ring)
        if queue == "buckets":
            lists = self._scratch("nxt", "prv", "queued")
            fast = (self.off, self.side_start, fast_sides, self.cost, pcost, self.g)
            return checks, _lower_buckets(*bare, *fast, seeds, inv, cmax, *lists)
        heap = self._scratch("heap", "pos")
        costs = (self.pcost, self.percell, self.g, seeds)
        return checks, _lower_heap(*common, *moves, *costs, *heap)


class IncrementalDistance:
    """The exact distance field to ``goal``, repaired in place after edits.

    Parameters as :func:`~core.exact_distance` (``free``, ``goal``, ``metric``,
    ``corner_cutting``, ``periodic``, ``cost``).  The repair (module docstring) first
    invalidates the cells whose way to the goal an edit cut or made dearer, then lowers
    every value it can from the cells around them, the edited cells and the new goals.

    Attributes
    ----------
    distance : float64 ndarray of the grid's shape
        What ``exact_distance`` answers for the current cells, cost and goals (a copy).
    popped : int
        The last :meth:`update`'s work: the cells its first phase checked for support
        plus the cells its second phase settled (0 for an edit changing nothing); the
        free cells when it searched from scratch instead.  A search visits every
        reachable cell once, so ``popped`` over the free cells is about the repair's cost
        over a search's.
    searched : bool
        Whether the last :meth:`update` gave up repairing and searched from scratch.
    repair_limit : float
        A repair whose first phase checks more than this fraction of the free cells (plus
        ``REPAIR_FLOOR``), or an edit changing half as many, gives up and searches from scratch
        (default from :data:`REPAIR_LIMIT`: 1/6 where every move costs the same, 2/3 where
        the search is Dijkstra; 0 = always search, inf = never).  It also gives up early
        when a projection of its first phase's total (every :data:`REPAIR_STEP` of the
        free cells checked) passes :data:`REPAIR_EARLY` times that.
    wasted : int
        The support checks the last :meth:`update` did before it gave up (0 if it did
        not, or gave up before checking any).
    repair_step_min : int
        The fewest support checks between two of those projections (default
        :data:`REPAIR_STEP_MIN`; a small one makes a small map project, and give up early).
    queue : str
        Phase 2's queue for the current costs (``"bfs"``, ``"buckets"`` or ``"heap"``).

    The defaults are the class's ``REPAIR_LIMIT``, ``REPAIR_STEP`` and ``REPAIR_STEP_MIN``
    (the module's constants).

    Examples
    --------
    >>> free = np.ones((1, 5), dtype=bool)
    >>> field = IncrementalDistance(free, (0, 0))
    >>> field.distance.tolist()
    [[0.0, 1.0, 2.0, 3.0, 4.0]]
    >>> free[0, 2] = False
    >>> field.update(free=free)
    2
    >>> field.distance.tolist()
    [[0.0, 1.0, inf, inf, inf]]
    >>> field.set_cells([(0, 2)], blocked=False)
    3
    >>> field.distance.tolist()
    [[0.0, 1.0, 2.0, 3.0, 4.0]]
    >>> field.update(goal=(0, 4))
    9
    >>> field.distance.tolist()
    [[4.0, 3.0, 2.0, 1.0, 0.0]]
    """

    REPAIR_LIMIT = REPAIR_LIMIT
    REPAIR_STEP = REPAIR_STEP
    REPAIR_STEP_MIN = REPAIR_STEP_MIN

    def __init__(
        self, free, goal, *, metric="chebyshev", corner_cutting=True, periodic=False, cost=None
    ):
        obstacles = check_free(free)
        cost = check_cost(cost, obstacles)
        self.kernel = metric_kernel(metric, obstacles.ndim)
        cells = obstacles if cost is None else obstacles & np.isfinite(cost)
        self._lat = lat = check_lattice_args(cells, periodic, corner_cutting)
        self._percell = cost is not None
        self._pcost = NO_CELL_COST.copy() if cost is None else np.ones(lat.size)
        self._obstacles = obstacles.copy()
        self._cell_cost = None if cost is None else cost.copy()
        # the free cells as the distances see them (C order, whole words: compared a word
        # at a time against the next grid)
        self._grid_words = np.zeros(-(-obstacles.size // 8), dtype=np.uint64)
        self._grid = self._grid_words.view(np.bool_)[: obstacles.size].reshape(lat.shape)
        self._grid[...] = cells
        self._highest = 1.0  # the dearest cost of a free cell
        if self._percell:
            self._write_pcost()
        self.goals = self._check_goals(goal)
        isgoal = np.zeros(lat.size, dtype=np.bool_)
        isgoal[lat.indices(self.goals)] = True
        self._changes = np.empty(lat.size, dtype=np.int64)
        self._phases = DistanceRepair(lat, self.kernel, self._pcost, self._percell, isgoal)
        self._phases.search(lat.indices(self.goals))
        self.popped = 0
        self.searched = True
        self.repair_limit = REPAIR_LIMIT["bfs" if self._phases.unit is not None else "dijkstra"]
        self.wasted = 0
        self.repair_step_min = REPAIR_STEP_MIN

    # -- state ---------------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, ...]:
        return self._lat.shape

    @property
    def free(self) -> np.ndarray:
        """The cells the distances are over (obstacles and infinite costs blocked; a copy)."""
        return self._grid.copy()

    @property
    def distance(self) -> np.ndarray:
        return np.abs(self._lat.unpad(self._phases.g))  # blocked cells: -inf inside, inf outside

    def distance_at(self, cell) -> float:
        """The distance of one cell (no copy of the field)."""
        return abs(float(self._phases.g[self._lat.index(tuple(cell))]))

    def _effective_free(self) -> np.ndarray:
        if self._cell_cost is None:
            return self._obstacles
        return self._obstacles & np.isfinite(self._cell_cost)

    def _write_pcost(self) -> None:
        lat = self._lat
        free = self._effective_free()
        self._pcost.reshape(lat.pshape)[lat.interior] = np.where(free, self._cell_cost, 1.0)
        self._highest = float(self._cell_cost[free].max()) if free.any() else 1.0

    def _check_goals(self, goal):
        goals = check_goals(goal, self._obstacles)
        free = self._effective_free()
        for i, g in enumerate(goals):
            check_not_blocked(g, free, "goal" if len(goals) == 1 else f"goal[{i}]")
        return goals

    # -- edits ---------------------------------------------------------------------------
    def update(self, *, free=None, cost=None, goal=None) -> int:
        """Change the cells (``free``, the whole grid), the per-cell ``cost`` (only on a
        field made with costs) and/or the ``goal``, and repair the distances.

        Returns :attr:`popped`: the cells the repair visited, or the free cells when it
        searched from scratch instead (``searched``).  Nothing changes when an argument is
        rejected.  Finding what changed is one pass over the grid (a word at a time);
        :meth:`set_cells` skips it.
        """
        lat = self._lat
        new_obstacles = self._obstacles if free is None else check_free(free)
        if new_obstacles.shape != lat.shape:
            raise ValueError(f"free must have shape {lat.shape}, got {new_obstacles.shape}")
        if cost is not None and not self._percell:
            raise ValueError("cost: this field was made without per-cell costs (cost=None)")
        new_cost = self._cell_cost
        if self._percell and (cost is not None or free is not None):
            # freed obstacles take their cost from the grid, so it is checked again
            new_cost = check_cost(self._cell_cost if cost is None else cost, new_obstacles)
        new_free = new_obstacles if new_cost is None else new_obstacles & np.isfinite(new_cost)
        goals = self.goals if goal is None else check_goals(goal, new_obstacles)
        for i, g in enumerate(goals):
            check_not_blocked(g, new_free, "goal" if len(goals) == 1 else f"goal[{i}]")
        # every argument is good: change the state
        n = 0
        if free is not None or cost is not None:
            n = self._take_grid(new_free)
        if self._percell and (cost is not None or n):
            starts, length = lat.runs()
            n = _apply_cost(
                self._pcost, lat.pfree, starts, length, new_cost.reshape(-1), self._changes, n
            )
            self._cell_cost = new_cost.copy()
            self._highest = float(new_cost[new_free].max()) if lat.n_free else 1.0
        if free is not None:
            if self._percell:
                self._obstacles = new_obstacles.copy()
            else:
                self._obstacles = self._grid  # the same cells; _take_grid wrote them
        return self._repair(self._changes[:n], goals)

    def _take_grid(self, new_free: np.ndarray) -> int:
        """Make ``new_free`` the lattice's cells; the padded indices of those that changed
        go to ``_changes``.  Returns their count."""
        lat = self._lat
        new8 = np.ascontiguousarray(new_free).reshape(-1).view(np.uint8)
        words = self._grid_words.size if new8.size % 8 == 0 else new8.size // 8
        n, delta = _diff_grid(
            self._grid.reshape(-1).view(np.uint8),
            new8,
            self._grid_words[:words],
            new8[: 8 * words].view(np.uint64),
            *lat.runs(),
            lat.pfree,
            self._changes,
        )
        lat.n_free += delta
        if n and lat.wrap:
            _wrap_ghosts(lat.pfree.reshape(lat.pshape), lat.periodic)
        return n

    def set_cells(self, cells, *, blocked: bool) -> int:
        """Block (or free) a few cells and repair: :meth:`update` without a whole grid (on
        a field without costs at a cost independent of the grid's size)."""
        lat = self._lat
        arr = np.asarray(cells, dtype=np.int64).reshape(-1, lat.ndim)
        outside = ((arr < 0) | (arr >= np.array(lat.shape))).any(axis=1)
        if outside.any():
            bad = tuple(int(v) for v in arr[outside][0])
            raise ValueError(f"cells: {bad} is outside the grid {lat.shape}")
        if self._percell:
            free = self._obstacles.copy()
            free[tuple(arr.T)] = not blocked
            return self.update(free=free)
        if blocked:
            for i, g in enumerate(self.goals):
                if (arr == g).all(axis=1).any():
                    name = "goal" if len(self.goals) == 1 else f"goal[{i}]"
                    raise ValueError(f"{name} {g!r} is on a blocked cell")
        idx = lat.indices(arr)
        changed = np.unique(idx[lat.pfree[idx] == blocked])
        lat.pfree[changed] = not blocked
        lat.n_free += -changed.size if blocked else changed.size
        self._grid[tuple(arr.T)] = not blocked
        if changed.size and lat.wrap:
            _wrap_ghosts(lat.pfree.reshape(lat.pshape), lat.periodic)
        return self._repair(changed, self.goals)

    @property
    def queue(self) -> str:
        """Phase 2's queue for the current costs: ``"bfs"`` (every move costs the same),
        ``"buckets"`` or ``"heap"`` (module docstring)."""
        return self._phases.queue(self._highest)[0]

    def _repair(self, changed: np.ndarray, goals) -> int:
        """Repair after the cells ``changed`` (padded indices) changed and the goals became
        ``goals`` (the two phases of the module docstring)."""
        lat = self._lat
        edited = [changed]
        added = np.zeros(0, dtype=np.int64)
        if goals != self.goals:
            old = lat.indices(self.goals)
            new = lat.indices(goals)
            added = np.setdiff1d(new, old)
            edited += [np.setdiff1d(old, new), added]
            self._phases.isgoal[old] = False
            self._phases.isgoal[new] = True
            self.goals = goals
        cells = np.concatenate(edited).astype(np.int64)
        self.searched = False
        self.popped = self.wasted = 0
        if not cells.size:
            return 0
        floor = REPAIR_FLOOR if self.repair_limit > 0 else 0
        limit = self.repair_limit * lat.n_free + floor
        early = REPAIR_EARLY * self.repair_limit * lat.n_free + floor
        big = np.iinfo(np.int64).max
        limit = big if limit >= 2**62 else int(limit)
        early = float(big) if early >= 2**62 else early
        step = max(int(REPAIR_STEP * lat.n_free), self.repair_step_min)
        checks, settled = 0, -1
        # each edited cell queues about two checks: past the limit, search at once
        if 2 * cells.size <= limit:
            checks, settled = self._phases.repair(cells, added, self._highest, limit, early, step)
            self.wasted = max(-checks, 0)
        if settled < 0:
            self._phases.search(lat.indices(self.goals))
            self.searched = True
            self.popped = lat.n_free
        else:
            self.popped = checks + settled
        return self.popped
