"""Compile (or load from numba's cache) the kernels a program is about to need.

Every kernel is ``numba.njit(cache=True)``: the first call in a process compiles it, or
loads it from ``__pycache__`` (``NUMBA_CACHE_DIR``) when an earlier process compiled it
with the same signature.  Either costs far more than the call itself (tens of seconds to
compile all of them on a busy machine, about a second to load them), so a server runs
:func:`warm_up` at start-up instead of letting a user's first plan pay.

The calls below are ordinary public calls on tiny grids, one per kernel signature a user
reaches: every metric preset with and without corner cutting (A*, jump point search, the
BFS and both Dijkstras), whole-number and fractional cell costs, a periodic grid, a 3-D
grid, multi-agent path finding (``core.mapf``: every solver, with both distance dtypes),
and the field itself (what sessions tick).  Grid size does not change a signature,
so the big grids users send find these kernels ready.
"""

from __future__ import annotations

import time

import numpy as np
from neurofield.core._constants import METRIC_PRESETS

#: The groups of :func:`warm_up`, in the order a server needs them: ``plan``, what
#: ``/api/plan`` and the page's plan button reach with their defaults (chebyshev and
#: MovingAI's octile without corner cutting, path only or with the LTA); ``more``, the
#: other metrics, cell costs, several goals, periodic and 3-D grids, MAPF (``/api/mapf``);
#: ``field``, what a session ticks and streams.
GROUPS = ("plan", "more", "field")


def _grid():
    free = np.ones((6, 6), dtype=bool)
    free[2, 1:5] = False
    return free


def _plan_calls():
    from neurofield.core._plan import plan

    free, start, goal = _grid(), (0, 0), (5, 5)
    for metric, cut in (("chebyshev", True), ("octile", False), ("octile", True)):
        plan(free, start, goal, metric=metric, corner_cutting=cut, need_lta=False)
        plan(free, start, goal, metric=metric, corner_cutting=cut)


def _more_calls():
    from neurofield.core._plan import plan

    free, start, goal = _grid(), (0, 0), (5, 5)
    for metric in METRIC_PRESETS:
        for cut in (True, False):
            # path only (engine auto -> astar, jump point search for octile without cuts)
            plan(free, start, goal, metric=metric, corner_cutting=cut, need_lta=False)
            # with the LTA (auto -> exact: BFS hops or a Dijkstra)
            plan(free, start, goal, metric=metric, corner_cutting=cut)
            plan(free, start, goal, metric=metric, corner_cutting=cut, engine="astar")
    whole = np.where(free, 2.0, 1.0)
    frac = np.where(free, 1.5, 1.25)
    for cost in (whole, frac):
        for engine in ("astar", "exact"):
            plan(free, start, goal, metric="octile", cost=cost, engine=engine)
    plan(free, start, [goal, (0, 5)], engine="astar")
    plan(free, start, goal, periodic=True, need_lta=False)
    plan(free, start, goal, periodic=True)
    cube = np.ones((3, 3, 3), dtype=bool)
    plan(cube, (0, 0, 0), (2, 2, 2), need_lta=False)
    plan(cube, (0, 0, 0), (2, 2, 2))
    _mapf_calls()


def _mapf_calls():
    from neurofield.core.mapf import solve

    free = _grid()
    starts, goals = [(0, 0), (5, 5), (0, 5)], [(5, 5), (0, 0), (3, 0)]
    for solver in ("lacam", "pibt"):
        solve(free, starts, goals, solver=solver)
    solve(free, starts[:2], goals[:2], solver="lacam*")  # two agents: its search ends soon
    # 65,535 free cells or more: the distance fields are uint32, the kernels' other signature
    wide = np.ones((256, 256), dtype=bool)
    for solver in ("lacam", "pibt"):
        solve(wide, [(0, 0), (0, 1)], [(0, 1), (0, 0)], solver=solver)


def _field_calls():
    from neurofield.core._exact import exact_distance
    from neurofield.core._field import NeuralField
    from neurofield.core._plan import plan

    free = _grid()
    for cut in (True, False):
        plan(free, (0, 0), (5, 5), corner_cutting=cut, engine="field")
        exact_distance(free, (5, 5), metric="chebyshev", corner_cutting=cut)
    plan(free, (0, 0), (5, 5), engine="field", sta_noise_bits=8, seed=0)
    plan(free, (0, 0), (5, 5), engine="relaxation")
    plan(free, (0, 0), (5, 5), periodic=True, engine="field")
    for cut in (True, False):  # what a session ticks and streams
        field = NeuralField(free, (5, 5), corner_cutting=cut)
        field.run(3)
        field.step()
        _ = (field.active, field.sta, field.lta, field.reached, field.active_packed())
        field.lta_block_max(2)  # the 3-D scene's heights, before and after a paint
        painted = free.copy()
        painted[3, 3] = False
        field.edit(free=painted)
        field.step()
        field.lta_block_max(2)
        field.active_packed()  # the frames after a paint
        # a cost paint: the field goes on with conduction delays (core._field_living)
        field.edit(cost=np.where(free, 3.0, 1.0))
        field.run(2)
        field.edit(free=free)
        field.run(2)
        _ = (field.sta, field.lta, field.active_packed())
        field.run(60)  # followed to the end: the plain delayed kernel goes on
        field.run_until_active((0, 0))


_CALLS = {"plan": _plan_calls, "more": _more_calls, "field": _field_calls}


def warm_up(groups=GROUPS) -> dict[str, float]:
    """Run the warm-up calls of ``groups`` (see :data:`GROUPS`); seconds per group.

    >>> sorted(warm_up(("plan",)))
    ['plan']
    """
    seconds = {}
    for group in groups:
        if group not in _CALLS:
            raise ValueError(f"groups: unknown group {group!r} (one of {', '.join(GROUPS)})")
        t = time.perf_counter()
        _CALLS[group]()
        seconds[group] = time.perf_counter() - t
    return seconds
