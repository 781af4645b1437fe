"""The engines ``plan`` can climb (docs/design.md §2): one small function each, in one table.

An engine gets the checked :class:`~core._problem.Problem`, the robot's cell and a per-plan
``memo`` (shared across replans) and returns a :class:`Reading`: the LTA the controller
climbs, on the padded flat layout of the problem's lattice, and the ticks it took.  An
engine that routes by itself (e.g. A*) may return ``path``/``cost`` and ``lta=None``
instead; then the controller does not run.  Adding an engine = one function + one row in
``ENGINE_TABLE`` + its name in ``_constants.ENGINES`` (and in ``DYNAMICS_ENGINES`` or
``ROUTING_ENGINES`` if it hosts the field's noise or finds the path by itself).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ._astar import astar_path
from ._closed_form import closed_form_lta
from ._exact import bfs_hops, cost_field_padded
from ._field import NeuralField
from ._jps import jps_applies, jps_path
from ._problem import Problem
from ._relax import relax_compiled
from ._result import UNREACHABLE


@dataclass
class Reading:
    """What an engine hands the controller for one run."""

    lta: np.ndarray | None  # flat padded float64 (ghosts meaningless)
    ticks: int | None
    warnings: list[str] = field(default_factory=list)
    failure: str | None = None  # no LTA could be read for this cell: the walk ends here
    path: np.ndarray | None = None  # (k, ndim) cells, for engines that route by themselves
    cost: float | None = None
    prefix: np.ndarray | None = None  # (k,) cost of the path up to each of its cells


@dataclass(frozen=True)
class Engine:
    """An engine and what it supports (``plan`` checks requests against it)."""

    run: Callable[[Problem, tuple, dict], Reading]
    any_metric: bool  # False: only what the field realises (whole-tick conduction delays)
    # one reading for many cells (``plan_many``): the LTA every one of them can climb
    run_many: Callable[[Problem, list, dict], Reading] | None = None


def hops_to(problem: Problem, memo: dict, cell) -> np.ndarray:
    """Flat padded hop counts from the goals, labelled at least as far as ``cell``."""
    lat = problem.lat
    hops = memo.get("hops")
    if hops is None or (hops[lat.index(cell)] < 0 and not memo.get("hops_full")):
        partial = hops is None  # the first search stops at the start (all the field needs)
        target = lat.index(cell) if partial else -1
        hops = bfs_hops(lat.pfree, lat.canon, lat.wrap, *lat.table(), problem.sources, target)
        memo["hops"] = hops
        memo["hops_full"] = not partial or hops[lat.index(cell)] < 0
    return hops


def cost_to(problem: Problem, memo: dict) -> np.ndarray:
    """Flat padded cost to the nearest goal under the metric and the per-cell costs (inf
    unreachable)."""
    if "dist" not in memo:
        memo["dist"] = cost_field_padded(
            problem.lat, problem.sources, problem.kernel, problem.pcost
        )
    return memo["dist"]


def reachable(problem: Problem, memo: dict, cell=None) -> bool:
    """Whether ``cell`` (default the start) can reach a goal (cheapest first search, kept
    in ``memo``)."""
    cell = problem.start if cell is None else cell
    if problem.sources.size == 0:
        return False
    p = problem.lat.index(cell)
    if problem.hops:
        return bool(hops_to(problem, memo, cell)[p] >= 0)
    return bool(np.isfinite(cost_to(problem, memo)[p]))


def make_field(problem: Problem) -> NeuralField:
    """The oscillatory network of ``problem`` at rest (costs as conduction delays)."""
    kwargs = problem.options.field_kwargs()
    if not problem.options.state_noise:  # readout LTA noise: the controller adds it
        kwargs.update(lta_noise_bits=None, lta_noise_model="state")
    kwargs.update(
        inhibition=problem.inhibition,
        periodic=problem.lat.periodic,
        seed=problem.rng,
        metric=problem.kernel,
        cost=problem.cost,
    )
    return NeuralField(problem.free, list(problem.goals), **kwargs)


def run_field(problem: Problem, cell, memo: dict) -> Reading:
    """The oscillatory network (Eq. 4-5), run from rest until ``cell``'s neuron fires."""
    fld = make_field(problem)
    limit = fld.tick_limit()
    ok = fld.run_until_active(cell, max_ticks=limit)
    _lat, lta = fld.lta_padded()
    failure = None if ok else f"the robot's neuron {cell} did not activate within {limit} ticks"
    return Reading(lta, fld.tick, list(fld.warnings), failure)


def run_field_many(problem: Problem, cells, memo: dict) -> Reading:
    """One wave for many robots: run until every reachable cell's neuron has fired (the
    LTA ``n - D`` of every fired neuron then holds for each climb)."""
    fld = make_field(problem)
    limit = fld.tick_limit()
    for cell in cells:
        if fld.has_fired(cell) or not reachable(problem, memo, cell):
            continue
        if not fld.run_until_active(cell, max_ticks=max(0, limit - fld.tick)):
            failure = f"the robot's neuron {cell} did not activate within {limit} ticks"
            return Reading(fld.lta_padded()[1], fld.tick, list(fld.warnings), failure)
    _lat, lta = fld.lta_padded()
    return Reading(lta, fld.tick, list(fld.warnings))


def run_relaxation(problem: Problem, cell, memo: dict) -> Reading:
    """The section-4 network (synchronous Eq. 6) to its fixpoint; the same for every run."""
    if "relaxed" not in memo:
        memo["relaxed"] = relax_compiled(
            problem.lat, problem.sources, problem.kernel, problem.pcost
        )
    w, sweeps = memo["relaxed"]
    return Reading(w.copy(), sweeps)


def run_exact(problem: Problem, cell, memo: dict) -> Reading:
    """BFS/Dijkstra.  Hop metric: the field's own LTA ``max(0, n - hops)``, ``n`` the tick
    the robot's neuron fires (so ``lta`` and ``ticks`` equal the field's); else ``-cost``."""
    if problem.hops:
        hops = hops_to(problem, memo, cell)
        n = int(hops[problem.lat.index(cell)]) + 1
        return Reading(closed_form_lta(hops, n), n)
    return Reading(-cost_to(problem, memo), None)


def run_astar(problem: Problem, cell, memo: dict) -> Reading:
    """A* from ``cell`` to the nearest goal: a path, no LTA (jump point search in the case
    it covers: MovingAI's rule, no per-cell costs).  Chebyshev ``ticks`` are the field's
    (hops + 1), as the exact engine reports them."""
    lat = problem.lat
    if problem.cost is None and jps_applies(lat, problem.costs, len(problem.goals)):
        path, cost = jps_path(lat, cell, problem.goals[0])
    else:
        path, cost = astar_path(lat, cell, problem.goals, problem.costs, problem.cost)
    if path is None:
        return Reading(None, None, failure=UNREACHABLE)
    ticks = round(cost[-1]) + 1 if problem.hops else None
    return Reading(None, ticks, path=path, cost=float(cost[-1]), prefix=cost)


def run_exact_many(problem: Problem, cells, memo: dict) -> Reading:
    """:func:`run_exact` for many robots: the field's LTA when the farthest one fires."""
    if not problem.hops:
        return run_exact(problem, cells[0], memo)
    lat = problem.lat
    hops = None
    for cell in cells:  # label every reachable cell up to the farthest robot
        hops = hops_to(problem, memo, cell)
    idx = lat.indices(cells)
    reached = hops[idx][hops[idx] >= 0]
    n = int(reached.max()) + 1 if reached.size else 1
    return Reading(closed_form_lta(hops, n), n)


ENGINE_TABLE: dict[str, Engine] = {
    "field": Engine(run_field, any_metric=False, run_many=run_field_many),
    "relaxation": Engine(run_relaxation, any_metric=True),
    "exact": Engine(run_exact, any_metric=True, run_many=run_exact_many),
    "astar": Engine(run_astar, any_metric=True),
}
