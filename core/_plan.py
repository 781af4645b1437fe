"""``plan``: check, choose an engine, read its LTA, climb it, build the result (docs/design.md §6).

Each step is a small function: :func:`make_problem`, :func:`choose`, :func:`walk`
(engine run + readout noise + controller, repeated on replans) and
:func:`~core._result.build_result`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ._ascent_fast import ascend_compiled
from ._cancel import checkpoint
from ._constants import ROUTING_ENGINES
from ._controller import Ascent, ascend
from ._delays import max_delay
from ._engines import ENGINE_TABLE, Engine, reachable
from ._goals import nearest_reachable_cell, squared_distances, within_tolerance
from ._options import EngineChoice, PlanOptions, choose_engine, make_options
from ._problem import Problem, make_problem
from ._result import UNREACHABLE, PlanResult, Walk, build_result

__all__ = ["PlanOptions", "PlanResult", "plan"]


def plan(
    free, start, goal, options: PlanOptions | None = None, *, cost=None, **kwargs
) -> PlanResult:
    """Plan a path from ``start`` to ``goal`` by climbing a neural field's LTA.

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
        ``True`` = free space; 2-D grids are indexed ``(row, col)`` with (0, 0) top-left.
    start : tuple of ints
        A free cell, one int per axis.
    goal : tuple of ints, or a list of them
        One goal cell or several (one disturbance each): the robot walks to the cheapest.
    options : PlanOptions, optional
        How to plan (metric, engine, controller, noise); see :class:`PlanOptions` for
        every field and its default.
    **kwargs
        Fields of :class:`PlanOptions` (``metric=``, ``engine=``,
        ``selection_noise_bits=``, ...): they build the options, or replace those of
        ``options``.  ``engine="auto"`` picks the field when dynamics noise (STA noise or
        ``state`` LTA noise) needs it, else A* when ``need_lta`` is false and nothing
        needs an LTA (no noise, argmax), else exact; ``PlanResult.engine_reason`` says
        which and why.
    cost : array_like of ``free``'s shape, or None
        Per-cell costs ``>= 1``, ``inf`` = blocked: a move from ``k`` into ``m`` costs the
        metric's move cost times ``cost[m]`` (docs/design.md §10.4), in the engines, the
        controller and ``PlanResult.cost``.

    Returns
    -------
    PlanResult

    Examples
    --------
    >>> free = np.array([[True, True, True], [False, False, True], [True, True, True]])
    >>> r = plan(free, start=(0, 0), goal=(2, 0))
    >>> r.reached, r.cost, r.path.tolist()
    (True, 4.0, [[0, 0], [0, 1], [1, 2], [2, 1], [2, 0]])
    >>> plan(free, (0, 0), (2, 0), engine="field").ticks
    5
    >>> plan(np.ones(8, dtype=bool), (1,), (6,), periodic=True).path.tolist()
    [[1], [0], [7], [6]]
    >>> r = plan(free, (0, 0), (2, 0), need_lta=False)
    >>> r.engine, r.cost, r.lta is None
    ('astar', 4.0, True)
    """
    options = make_options(options, **kwargs)
    problem = make_problem(free, start, goal, options, cost)
    return plan_problem(problem, choose(problem), {})


def plan_problem(problem: Problem, choice: EngineChoice, memo: dict, first=None) -> PlanResult:
    """Walk ``problem`` with the engine ``choice`` names (``first``: a reading shared by
    many starts)."""
    engine = ENGINE_TABLE[choice.name]
    routes = choice.name in ROUTING_ENGINES
    if (not routes or problem.nearest_reachable) and not reachable(problem, memo):
        if problem.nearest_reachable:  # a routing engine finds out by itself otherwise
            return walk_to_nearest(problem, choice)
        return build_result(Walk(problem.start, ticks=None, reason=UNREACHABLE), choice)
    return build_result(walk(problem, engine, memo, first), choice)


def walk_to_nearest(problem: Problem, choice: EngineChoice) -> PlanResult:
    """``nearest_reachable``: the walk to the reachable cell nearest to a goal."""
    target, note = nearest_reachable_cell(problem)
    retargeted = replace(
        problem,
        goals=(target,),
        sources=problem.lat.indices([target]),
        goal_tolerance=0.0,
        nearest_reachable=False,
    )
    out = walk(retargeted, ENGINE_TABLE[choice.name], {})
    if out.reached and within_tolerance(problem, target):
        out.warnings = [*out.warnings, f"goal_tolerance: {note}, within the tolerance"]
    elif out.reached:
        out.reached, out.reason = False, note
    else:
        out.reason = f"{note}; {out.reason}"
    return build_result(out, choice)


def choose(problem: Problem) -> EngineChoice:
    """The engine the options pick (:func:`~core._options.choose_engine`), checked against
    what the grid needs of it (the field: whole-tick conduction delays)."""
    choice = choose_engine(problem.options, hops=problem.hops)
    if not ENGINE_TABLE[choice.name].any_metric:
        # whole-tick conduction delays only (OptionError naming metric or cost otherwise)
        max_delay(problem.kernel, problem.cost, problem.free)
    return choice


def walk(problem: Problem, engine: Engine, memo: dict, first=None) -> Walk:
    """Run the engine from where the robot stands, climb its LTA; replan on early stops.
    ``first``, if given, is the first run's reading (one wave shared by many starts)."""
    out = Walk(problem.start)
    cell = problem.start
    steps_left = problem.max_steps
    while True:
        if first is not None and out.replans == 0:
            reading = first
        else:
            checkpoint("before running the engine")
            reading = engine.run(problem, cell, memo)
        if reading.ticks is None or out.ticks is None:
            out.ticks = None
        else:
            out.ticks += reading.ticks
        out.warnings = reading.warnings
        grid_lta = None if reading.lta is None else problem.lat.view(reading.lta)
        if reading.failure is not None:
            out.reason, out.lta = reading.failure, grid_lta
            return out
        if reading.path is not None:  # an engine that routes by itself: no controller
            return _routed(problem, out, reading, steps_left)
        w, grid_lta = _readout_noise(problem, reading.lta, grid_lta)
        out.lta = grid_lta
        run = _climb(problem, w, grid_lta, cell, steps_left)
        out.add(run.path)
        out.cost += run.cost
        steps_left -= run.steps
        cell = out.here()
        if run.status == "reached":
            out.reached = True
            return out
        if run.status == "steps":
            out.reason = f"step limit of {problem.max_steps} steps reached"
            return out
        if problem.options.replan and out.replans < problem.options.max_replans:
            out.early_stops.append(cell)
            out.replans += 1
            continue
        what = (
            "a spurious maximum of the LTA"
            if run.status == "spurious"
            else "a cell where waiting beats every move"
        )
        out.reason = f"stopped early at {what}"
        if problem.options.replan:
            out.reason += f" after {out.replans} replans"
        return out


def _routed(problem: Problem, out: Walk, reading, steps_left: int) -> Walk:
    """The walk along a path an engine found by itself, cut at the step limit when the
    engine says what each prefix costs (``reading.prefix``)."""
    path, cost = reading.path, reading.cost
    if problem.goal_tolerance > 0 and reading.prefix is not None:  # end at the first close cell
        lat = problem.lat
        near = squared_distances(path, problem.goals, lat.shape, lat.periodic) <= problem.tolerance2
        if near.any():
            first = int(np.argmax(near))
            path, cost = path[: first + 1], float(reading.prefix[first])
    if reading.prefix is not None and len(path) - 1 > steps_left:
        path, cost = path[: steps_left + 1], float(reading.prefix[steps_left])
        out.reason = f"step limit of {problem.max_steps} steps reached"
    out.add(path)
    out.cost += cost
    out.reached = out.reason is None and within_tolerance(problem, out.here())
    if not out.reached and out.reason is None:
        out.reason = "the engine's route ends before the goal"
    return out


def _readout_noise(problem: Problem, w: np.ndarray, grid: np.ndarray):
    """The ``readout`` LTA noise, added once as the robot reads the LTA (free cells)."""
    if problem.options.lta_noise_bits is None or problem.options.lta_noise_model != "readout":
        return w, grid
    amp = 2.0 ** (-problem.options.lta_noise_bits)
    noise = problem.rng.uniform(-amp, amp, size=problem.free.shape)
    noisy = np.where(problem.free & np.isfinite(grid), grid + noise, grid)
    padded = problem.lat.pad(noisy)
    return padded, problem.lat.view(padded)


def _climb(problem: Problem, w: np.ndarray, grid: np.ndarray, cell, steps: int) -> Ascent:
    """The controller: compiled when noise-free argmax, else the Python reference."""
    lat = problem.lat
    if problem.options.selection == "argmax" and problem.options.selection_noise_bits is None:
        path, cost, status, done = ascend_compiled(
            w, lat, problem.goals, cell, problem.costs, steps, problem.pcost, problem.tolerance2
        )
        return Ascent(path, cost, status, done)
    return ascend(
        grid,
        problem.free,
        problem.goals,
        cell,
        problem.costs,
        lat.corner_cutting,
        lat.periodic,
        rng=problem.rng,
        selection=problem.options.selection,
        selection_noise_bits=problem.options.selection_noise_bits,
        max_steps=steps,
        cell_cost=None if problem.cost is None else problem.cost,
        tolerance2=problem.tolerance2,
    )
