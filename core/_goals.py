"""Goals as robots use them: a tolerance around the goals, and the nearest reachable cell
when no goal can be reached (docs/design.md §10.4)."""

from __future__ import annotations

import numpy as np

from ._exact import bfs_hops
from ._problem import Problem


def squared_distances(cells: np.ndarray, goals, shape, periodic) -> np.ndarray:
    """Squared Euclidean distance of each of ``cells`` (``(k, ndim)``) to the nearest of
    ``goals``, wrapped on periodic axes (int64)."""
    best = None
    size = np.asarray(shape, dtype=np.int64)
    for g in goals:
        d = np.abs(cells - np.asarray(g, dtype=np.int64))
        wrap = np.asarray(periodic, dtype=bool)
        d[:, wrap] = np.minimum(d[:, wrap], size[wrap] - d[:, wrap])
        total = (d * d).sum(axis=1)
        best = total if best is None else np.minimum(best, total)
    return best


def within_tolerance(problem: Problem, cell) -> bool:
    """Whether ``cell`` is a goal or within ``goal_tolerance`` of one."""
    cell = tuple(int(v) for v in cell)
    if cell in problem.goals:
        return True
    if problem.goal_tolerance <= 0:
        return False
    here = np.asarray([cell], dtype=np.int64)
    d2 = squared_distances(here, problem.goals, problem.lat.shape, problem.lat.periodic)
    return bool(d2[0] <= problem.tolerance2)


def reachable_from(problem: Problem, cell) -> np.ndarray:
    """Hop counts (grid-shaped int32, ``< 0`` = unreachable) of the cells the robot can walk
    to from ``cell`` under the metric's allowed moves."""
    lat = problem.lat
    # the BFS finds who can move *to* its source; with every move reversed (moves(ndim)
    # is symmetric in order: move j and move M-1-j are opposite) it finds where the source
    # can move to
    backwards = np.isfinite(problem.costs)[::-1]
    off, start, sides = lat.table(backwards)
    source = lat.indices([cell])
    return lat.unpad(bfs_hops(lat.pfree, lat.canon, lat.wrap, off, start, sides, source, -1))


def nearest_reachable_cell(problem: Problem) -> tuple[tuple[int, ...], str]:
    """The cell the robot can reach that lies nearest (Euclidean, wrapped) to a goal (ties:
    fewer moves from the start, then C order), and the reason text of the detour."""
    hops = reachable_from(problem, problem.start)
    cells = np.argwhere(hops >= 0)
    d2 = squared_distances(cells, problem.goals, problem.lat.shape, problem.lat.periodic)
    order = np.lexsort((hops[tuple(cells.T)], d2))
    target = tuple(int(v) for v in cells[order[0]])
    distance = float(np.sqrt(d2[order[0]]))
    what = f"goal {problem.goals[0]} is" if len(problem.goals) == 1 else "no goal is"
    note = (
        f"{what} not reachable from start; walked to the reachable cell {target} nearest "
        f"to it ({distance:.3g} cells away)"
    )
    return target, note
