"""``plan``: check, choose an engine, read its LTA, climb it, build the result (docs/design.md §6).

Each step is a small function: :func:`make_problem`, :func:`choose_engine`, :func:`walk`
(engine run + readout noise + controller, repeated on replans) and
:func:`~core._result.build_result`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ._ascent_fast import ascend_compiled
from ._constants import ENGINES
from ._controller import Ascent, ascend
from ._delays import max_delay
from ._engines import ENGINE_TABLE, Engine, reachable
from ._goals import nearest_reachable_cell, squared_distances, within_tolerance
from ._problem import Problem, make_problem
from ._result import UNREACHABLE, PlanResult, Walk, build_result
from ._validate import check_bool, check_choice

__all__ = ["ENGINES", "PlanResult", "plan"]


def plan(
    free,
    start,
    goal,
    *,
    metric="chebyshev",
    corner_cutting=True,
    periodic=False,
    engine="auto",
    selection="argmax",
    selection_noise_bits=None,
    lta_noise_bits=None,
    lta_noise_model="state",
    sta_noise_bits=None,
    seed=None,
    replan=False,
    max_replans=10,
    max_steps=None,
    inhibition=None,
    disturbance=1.0,
    need_lta=True,
    cost=None,
    goal_tolerance=None,
    nearest_reachable=False,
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
    metric : str or (3,) * ndim array_like
        Move costs, see :func:`metric_kernel`.
    corner_cutting : bool
        When false a move changing several axes needs every cell on the way free (in 2-D:
        a diagonal needs both orthogonally adjacent cells).
    periodic : bool or sequence of bool
        Wrap every axis, or the flagged axes (each needs >= 3 cells).
    engine : {"auto", "field", "relaxation", "exact", "astar"}
        ``"field"``: the oscillatory network (move and cell costs as conduction delays of
        whole ticks: chebyshev, ``diagonal``, integer kernels, integer ``cost``);
        ``"relaxation"``: the Eq. 6 network (any metric); ``"exact"``: BFS/Dijkstra;
        ``"astar"``: A* from the start (path only, ``lta=None``; no selection or LTA
        noise); ``"auto"``: the field when dynamics noise (STA noise or ``state`` LTA
        noise) needs it, else astar when ``need_lta`` is false and nothing needs an LTA
        (no noise, argmax), else exact.
    selection : {"argmax", "maxnet"}
        Winner-take-all of the controller.  Ties between equally scored moves go to the
        cell nearest the goal in a straight line, then to the move that repeats the last
        one (see ``core._controller``).
    selection_noise_bits, lta_noise_bits, sta_noise_bits : float or None
        Noise dynamic ranges in bits (amplitude ``2**-bits``); ``None`` = none. STA noise
        is gated (only on neurons that carry a current; see ``NeuralField``), so from 0
        bits up it cannot change the wave, by construction.
    lta_noise_model : {"state", "state_positive", "readout"}
        Where LTA noise enters: every tick, zero-mean ``U[-a, a]`` (``"state"``) or the
        paper's positive ``U[0, a]`` (``"state_positive"``); or once at readout.
    seed : None, int or numpy Generator
        Seeds every noise source.
    replan, max_replans : bool, int
        Re-run the field from where the robot stopped early, at most ``max_replans`` times.
    max_steps : int or None
        Controller step limit over all runs (default ``10 * free cells``).
    inhibition, disturbance : float
        ``A`` and ``y`` of the field engine (``inhibition=None``: ``2 * 3**ndim``).
    cost : array_like of ``free``'s shape, or None
        Per-cell costs ``>= 1``, ``inf`` = blocked: a move from ``k`` into ``m`` costs the
        metric's move cost times ``cost[m]`` (docs/design.md §10.4), in the engines, the
        controller and ``PlanResult.cost``.
    goal_tolerance : float or None
        The walk ends (reached) once the robot is within this Euclidean distance [cells]
        of a goal (wrapped on periodic axes); ``None`` = on the goal.
    nearest_reachable : bool
        When no goal can be reached (or a goal lies on an obstacle), walk to the reachable
        cell nearest (Euclidean) to a goal instead: ``reached=False`` and a ``reason``
        saying so (``reached=True`` if that cell is within ``goal_tolerance``).
    need_lta : bool
        Whether the result must carry the LTA (default True); False lets ``"auto"`` route
        a noise-free plan with A*, which touches far fewer cells.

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
    problem = make_problem(
        free,
        start,
        goal,
        metric=metric,
        corner_cutting=corner_cutting,
        periodic=periodic,
        selection=selection,
        selection_noise_bits=selection_noise_bits,
        lta_noise_bits=lta_noise_bits,
        lta_noise_model=lta_noise_model,
        sta_noise_bits=sta_noise_bits,
        seed=seed,
        replan=replan,
        max_replans=max_replans,
        max_steps=max_steps,
        inhibition=inhibition,
        disturbance=disturbance,
        cost=cost,
        goal_tolerance=goal_tolerance,
        nearest_reachable=nearest_reachable,
    )
    return plan_problem(problem, choose_engine(problem, engine, need_lta=need_lta), {})


def plan_problem(problem: Problem, name: str, memo: dict, first=None) -> PlanResult:
    """Walk ``problem`` with engine ``name`` (``first``: a reading shared by many starts)."""
    routes = ENGINE_TABLE[name].routes  # a routing engine finds out by itself
    if (not routes or problem.nearest_reachable) and not reachable(problem, memo):
        if problem.nearest_reachable:
            return walk_to_nearest(problem, name)
        return build_result(Walk(problem.start, ticks=None, reason=UNREACHABLE), name)
    return build_result(walk(problem, ENGINE_TABLE[name], memo, first), name)


def walk_to_nearest(problem: Problem, name: str) -> PlanResult:
    """``nearest_reachable``: the walk to the reachable cell nearest to a goal."""
    target, note = nearest_reachable_cell(problem)
    retargeted = replace(
        problem,
        goals=(target,),
        sources=problem.lat.indices([target]),
        goal_tolerance=0.0,
        nearest_reachable=False,
    )
    out = walk(retargeted, ENGINE_TABLE[name], {})
    if out.reached and within_tolerance(problem, target):
        out.warnings = [*out.warnings, f"goal_tolerance: {note}, within the tolerance"]
    elif out.reached:
        out.reached, out.reason = False, note
    else:
        out.reason = f"{note}; {out.reason}"
    return build_result(out, name)


def choose_engine(problem: Problem, engine, *, need_lta: bool = True) -> str:
    """The engine to run: ``engine`` checked against what the request needs."""
    engine = check_choice(engine, "engine", ENGINES)
    need_lta = check_bool(need_lta, "need_lta")
    if engine == "auto":
        if problem.dynamics_noise:
            engine = "field"
        elif need_lta or _climbs(problem):
            engine = "exact"
        else:
            engine = "astar"
    spec = ENGINE_TABLE[engine]
    if not spec.any_metric:
        # whole-tick conduction delays only (ValueError naming metric or cost otherwise)
        max_delay(problem.kernel, problem.cost, problem.free)
    if not spec.dynamics_noise and problem.sta_noise_bits is not None:
        raise ValueError(f"sta_noise_bits: STA noise needs engine='field', not {engine!r}")
    if not spec.dynamics_noise and problem.state_noise:
        raise ValueError(
            f"lta_noise_model: {problem.lta_noise_model!r} LTA noise needs engine='field', "
            f"not {engine!r} (use lta_noise_model='readout')"
        )
    if spec.routes:
        _check_routable(problem, engine)
    return engine


def _climbs(problem: Problem) -> bool:
    """Whether the request needs a controller climbing an LTA (noise or MAXNET)."""
    return (
        problem.selection_noise_bits is not None
        or problem.lta_noise_bits is not None
        or problem.selection != "argmax"
    )


def _check_routable(problem: Problem, engine: str) -> None:
    """A routing engine has no LTA: refuse what only acts on one, naming it."""
    why = f"engine {engine!r} finds the path without an LTA to climb; use engine='exact'"
    if problem.selection_noise_bits is not None:
        raise ValueError(f"selection_noise_bits: {why}")
    if problem.lta_noise_bits is not None:
        raise ValueError(f"lta_noise_bits: {why}")
    if problem.selection != "argmax":
        raise ValueError(f"selection: {problem.selection!r} picks moves on an LTA; {why}")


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
        if problem.replan and out.replans < problem.max_replans:
            out.early_stops.append(cell)
            out.replans += 1
            continue
        what = (
            "a spurious maximum of the LTA"
            if run.status == "spurious"
            else "a cell where waiting beats every move"
        )
        out.reason = f"stopped early at {what}"
        if problem.replan:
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
    if problem.lta_noise_bits is None or problem.lta_noise_model != "readout":
        return w, grid
    amp = 2.0 ** (-problem.lta_noise_bits)
    noise = problem.rng.uniform(-amp, amp, size=problem.free.shape)
    noisy = np.where(problem.free & np.isfinite(grid), grid + noise, grid)
    padded = problem.lat.pad(noisy)
    return padded, problem.lat.view(padded)


def _climb(problem: Problem, w: np.ndarray, grid: np.ndarray, cell, steps: int) -> Ascent:
    """The controller: compiled when noise-free argmax, else the Python reference."""
    lat = problem.lat
    if problem.selection == "argmax" and problem.selection_noise_bits is None:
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
        selection=problem.selection,
        selection_noise_bits=problem.selection_noise_bits,
        max_steps=steps,
        cell_cost=None if problem.cost is None else problem.cost,
        tolerance2=problem.tolerance2,
    )
