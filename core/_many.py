"""``plan_many``: one result per start from one wave (one distance field), the field's
natural strength: the LTA it builds for one robot is every robot's."""

from __future__ import annotations

from dataclasses import replace

from ._cancel import checkpoint
from ._engines import ENGINE_TABLE, reachable
from ._options import PlanOptions, make_options
from ._plan import choose, plan_problem
from ._problem import make_problem
from ._result import PlanResult
from ._validate import check_cell, check_free, check_not_blocked


def plan_many(
    free, starts, goal, options: PlanOptions | None = None, *, cost=None, **kwargs
) -> list[PlanResult]:
    """Plan from each of ``starts`` to ``goal`` with one wave: :func:`core.plan` for many
    robots.

    The engine runs once (the field until the farthest reachable start has fired, the
    exact engine one search from the goals) and every robot climbs the same LTA, so the
    paths and costs are those of separate ``plan`` calls; ``ticks`` is the shared wave's.
    Replans (noise) run the engine again for that robot alone.

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
    starts : sequence of cells
        Free cells, one int per axis each (``ValueError`` naming ``starts[i]``).
    goal : a cell or a list of cells
    options, cost, **kwargs
        As in :func:`core.plan` (the :class:`PlanOptions`, the per-cell costs, and
        fields of the options as keywords); ``need_lta`` is taken as True (one LTA for
        every robot is the point).

    Returns
    -------
    list of PlanResult
        One per start, in order.  Their ``lta`` arrays are one shared read-only array.

    Examples
    --------
    >>> free = np.ones((3, 4), dtype=bool)
    >>> [r.cost for r in plan_many(free, [(0, 0), (2, 0), (1, 3)], (1, 3))]
    [3.0, 3.0, 0.0]
    """
    if isinstance(starts, str | bytes) or not hasattr(starts, "__len__") or len(starts) == 0:
        raise ValueError("starts must be a non-empty list of cells")
    obstacles = check_free(free)
    # one wave for every robot: an LTA is always read (need_lta cannot route them by A*)
    options = make_options(options, **kwargs)
    if not options.need_lta:
        options = replace(options, need_lta=True)
    problem = make_problem(obstacles, starts[0], goal, options, cost)
    cells = []
    for i, s in enumerate(starts):
        cell = check_cell(s, obstacles, f"starts[{i}]")
        cells.append(check_not_blocked(cell, problem.free, f"starts[{i}]"))
    choice = choose(problem)
    spec = ENGINE_TABLE[choice.name]
    memo: dict = {}
    first = None
    if spec.run_many is not None:
        reach = [c for c in dict.fromkeys(cells) if reachable(problem, memo, c)]
        if reach:
            first = spec.run_many(problem, reach, memo)
            if first.lta is not None:
                first.lta.flags.writeable = False
    out = []
    for i, c in enumerate(cells):
        checkpoint(f"before starts[{i}]")
        out.append(plan_problem(replace(problem, start=c), choice, memo, first))
    return out
