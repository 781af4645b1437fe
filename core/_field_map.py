"""The map a :class:`~core.NeuralField` runs on, as one value its engines read.

A field's map is its cells, its per-cell costs, its goals and its coupling (metric kernel,
corner rule, wrapped axes); from them follow the conduction delays, the lattice of the
compiled kernels and the arrays of the numpy reference (rate constants, coupling masks,
delays), built on first use.  An edit makes a new map (:meth:`FieldMap.edited`) and hands
it to the engine; a map is never changed in place.
"""

from __future__ import annotations

import functools

import numpy as np

from ._controller import break_tie
from ._coupling import coupling_masks
from ._delays import delay_arrays, max_delay
from ._lattice import Lattice, moves
from ._metrics import is_chebyshev, move_costs
from ._validate import check_cost, check_free, check_goals, check_not_blocked


def goals_on_free(goals, free: np.ndarray):
    """``goals`` (checked against the grid) if each is on a ``free`` cell (finite cost),
    else a ``ValueError`` naming the goal."""
    for i, g in enumerate(goals):
        check_not_blocked(g, free, "goal" if len(goals) == 1 else f"goal[{i}]")
    return goals


class FieldMap:
    """One map of a field (see the module docstring): every argument already checked.

    ``obstacles`` is the grid as given (``True`` free), ``cost`` the per-cell costs or
    ``None``; :attr:`free` is ``obstacles`` without the infinite costs (read-only)."""

    def __init__(self, obstacles, cost, free, goals, kernel, longest, periodic, corner_cutting):
        self.obstacles = obstacles.copy()
        self.cost = cost
        self.free = free.copy()
        self.free.flags.writeable = False
        self.goals = goals
        self.kernel = kernel
        self.max_delay = longest
        self.periodic = periodic
        self.corner_cutting = corner_cutting
        self.shape = self.free.shape
        self.ndim = self.free.ndim
        self.allowed = np.isfinite(move_costs(kernel))
        # the paper's field: every move couples with a delay of one tick
        self.delayed = not (is_chebyshev(kernel) and longest == 1)
        self.lat = Lattice(self.free, periodic, corner_cutting)

    def edited(self, *, free=None, goal=None, cost=None) -> FieldMap:
        """The map with ``free`` (the whole grid), ``goal`` and/or ``cost`` (the whole layer)
        replaced; ``None`` keeps what there is.  Raises before anything is built."""
        obstacles = self.obstacles if free is None else check_free(free)
        if obstacles.shape != self.shape:
            raise ValueError(f"free must have shape {self.shape}, got {obstacles.shape}")
        cost = self.cost if cost is None else check_cost(cost, obstacles)
        new_free = obstacles if cost is None else obstacles & np.isfinite(cost)
        goals = self.goals if goal is None else check_goals(goal, obstacles)
        goals_on_free(goals, new_free)
        longest = max_delay(self.kernel, cost, new_free, field=True)  # refuses what it cannot
        return FieldMap(
            obstacles,
            cost,
            new_free,
            goals,
            self.kernel,
            longest,
            self.periodic,
            self.corner_cutting,
        )

    # -- what the engines read, built on first use -----------------------------------------
    @functools.cached_property
    def lam(self) -> np.ndarray:
        """Rate constants lambda (1.0 free, 0.0 obstacle)."""
        return self.free.astype(np.float64)

    @functools.cached_property
    def masks(self) -> np.ndarray:
        """Who hears whom: the coupling, minus the moves the metric forbids."""
        masks = coupling_masks(self.free, self.corner_cutting, periodic=self.periodic)
        masks[~self.allowed] = False
        return masks

    @functools.cached_property
    def delays(self) -> np.ndarray:
        """The conduction delay of every coupling, in ticks (``core._delays``)."""
        return delay_arrays(self.kernel, self.cost, self.masks, self.periodic)

    @property
    def base(self) -> np.ndarray:
        """The costs of the allowed moves."""
        return move_costs(self.kernel)[self.allowed]

    def pcost(self) -> np.ndarray:
        """The per-cell costs on the lattice's flat padded layout (1 off the free cells)."""
        if self.cost is None:
            return np.ones(self.lat.size)
        return self.lat.pad(np.where(self.free, self.cost, 1.0), fill=1.0)

    def best_move(self, cell, lta_at, *, avoid=None, aside=False, came_from=None):
        """``NeuralField.climb`` on this map, the LTA read by ``lta_at(cell)``."""
        cell = tuple(int(v) for v in cell)
        lat = self.lat
        p = lat.index(cell)
        here = lta_at(cell)
        if here <= 0.0 and not aside:
            return None
        base = move_costs(self.kernel)
        wait = -np.inf if aside else here - float(base[self.allowed].min())
        legal, scores = [], []
        for j, d in enumerate(moves(self.ndim)):
            if not self.allowed[j]:
                continue
            q = p + int(lat.offsets[j])
            if not lat.pfree[q]:
                continue
            sides = lat.side_offsets[lat.side_start[j] : lat.side_start[j + 1]]
            if not all(lat.pfree[p + int(s)] for s in sides):
                continue
            m = tuple(
                (v + dv) % n if wrap else v + dv
                for v, dv, n, wrap in zip(cell, d, self.shape, self.periodic, strict=True)
            )
            if avoid is not None and m in avoid:
                continue
            step = float(base[j]) * (1.0 if self.cost is None else float(self.cost[m]))
            legal.append((j, m, step))
            scores.append(lta_at(m) - step)
        if not legal or (not aside and all(lta_at(m) <= here for _, m, _ in legal)):
            return None  # nothing uphill: not reached yet, a goal, or a spurious maximum
        best = max(max(scores), wait)  # waiting wins when no move ties the best
        prev = -1 if came_from is None else self._move_index(came_from, cell)
        choice = break_tie(scores, best, legal, prev, self.goals, self.shape, self.periodic)
        return None if choice is None else legal[choice][1]

    def _move_index(self, a, b) -> int:
        """The index in ``moves(ndim)`` of the move from cell ``a`` to its neighbour ``b``
        (wrapped on periodic axes), -1 when ``b`` is no neighbour of ``a``."""
        d = []
        for u, v, n, wrap in zip(a, b, self.shape, self.periodic, strict=True):
            dv = int(v) - int(u)
            if wrap and abs(dv) == n - 1:
                dv = -1 if dv > 0 else 1
            d.append(dv)
        hits = np.flatnonzero((np.asarray(moves(self.ndim)) == np.asarray(d)).all(axis=1))
        return int(hits[0]) if hits.size else -1
