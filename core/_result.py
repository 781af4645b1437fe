"""``PlanResult``: what ``plan`` found, built in one place (:func:`build_result`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

UNREACHABLE = "goal is not reachable from start"


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What ``plan`` found.

    Attributes
    ----------
    reached : bool
        The robot ended on the goal.
    path : (k, ndim) int64 ndarray
        Visited cells from the start to where it stopped (waits omitted); in 2-D
        ``(row, col)``.
    cost : float
        Summed move costs of ``path`` under the metric.
    ticks : int or None
        Field ticks (or relaxation sweeps) over all runs; ``None`` when nothing iterated.
    engine : str
        The engine that produced the LTA: ``"field"``, ``"relaxation"`` or ``"exact"``;
        or ``"astar"``, which routes the path itself (then ``lta`` is None).
    replans : int
        Extra runs after early stops.
    stop : tuple of ints
        Where the robot stopped.
    reason : str or None
        Why it did not reach the goal (``None`` when it did).
    lta : float64 ndarray of the grid's shape, or None
        The LTA the robot climbed last (noise included). Chebyshev field-equivalent runs
        hold ``max(0, n - hops)``; other metrics hold ``-cost`` (``-inf`` unreachable).
    early_stops : list of tuples
        Cells where the robot stopped early before each replan.
    warnings : list of str
        Why the result may not be what the theorem promises (the field's own warnings,
        e.g. inhibition below the period-2 bound); empty normally.
    engine_reason : str
        Why this engine ran: it was asked for, or what ``engine="auto"`` saw
        (``core._options.choose_engine``).  Not part of :meth:`to_dict`.
    """

    reached: bool
    path: np.ndarray
    cost: float
    ticks: int | None
    engine: str
    replans: int
    stop: tuple[int, ...]
    reason: str | None
    lta: np.ndarray | None
    early_stops: list[tuple[int, ...]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    engine_reason: str = ""

    def to_dict(self, include_lta: bool = False) -> dict:
        """JSON-ready plain Python types (non-finite LTA values become ``None``)."""
        out = {
            "reached": bool(self.reached),
            "path": self.path.tolist(),
            "cost": float(self.cost),
            "ticks": None if self.ticks is None else int(self.ticks),
            "engine": self.engine,
            "replans": int(self.replans),
            "stop": [int(v) for v in self.stop],
            "reason": self.reason,
            "early_stops": [[int(v) for v in c] for c in self.early_stops],
            "warnings": list(self.warnings),
        }
        if include_lta:
            if self.lta is None:
                out["lta"] = None
            else:
                lta = self.lta.astype(object)
                lta[~np.isfinite(self.lta)] = None
                out["lta"] = lta.tolist()
        return out


@dataclass
class Walk:
    """The robot's walk over all runs, as ``plan``'s steps leave it: ``start`` plus the
    cells of each run after its first (``add``)."""

    start: tuple[int, ...]
    cost: float = 0.0
    ticks: int | None = 0
    replans: int = 0
    reason: str | None = None
    lta: np.ndarray | None = None  # the grid-shaped LTA climbed last
    early_stops: list[tuple[int, ...]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    reached: bool = False
    runs: list = field(default_factory=list)  # (k, ndim) arrays or lists of cells
    first: np.ndarray | None = None  # the first run as added, start included

    def add(self, cells) -> None:
        """Append one run's cells (its first cell is where the walk stands)."""
        arr = np.asarray(cells, dtype=np.int64).reshape(-1, len(self.start))
        self.first = arr if not self.runs else None  # a one-run walk is that run
        self.runs.append(arr[1:])

    def here(self) -> tuple[int, ...]:
        """The cell the robot stands on."""
        for run in reversed(self.runs):
            if len(run):
                return tuple(int(v) for v in run[-1])
        return self.start

    def cells(self) -> np.ndarray:
        """Every visited cell, start first, as a ``(k, ndim)`` int64 array."""
        if len(self.runs) == 1 and self.first is not None:
            return self.first
        first = np.array([self.start], dtype=np.int64)
        return np.concatenate([first, *self.runs]) if self.runs else first


def build_result(walk: Walk, choice) -> PlanResult:
    """The one place a :class:`PlanResult` is made (``choice``: the
    :class:`~core._options.EngineChoice` that ran)."""
    path = walk.cells()
    return PlanResult(
        reached=walk.reached,
        path=path,
        cost=float(walk.cost),
        ticks=walk.ticks,
        engine=choice.name,
        replans=walk.replans,
        stop=tuple(path[-1].tolist()),
        reason=walk.reason,
        lta=walk.lta,
        early_stops=list(walk.early_stops),
        warnings=list(walk.warnings),
        engine_reason=choice.reason,
    )
