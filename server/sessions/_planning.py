"""Planning on a session: the session's own field climbed, and the last plan its viewers saw.

With ``params.engine`` ``auto`` or ``field`` and the metric the session's field runs
(chebyshev: the wave the viewers watch), a plan climbs that field's LTA at the tick it has
reached (``core.plan_on_field``), the field running on until the start fires if it has not;
the answer says ``"engine": "field"``. Any other engine or metric plans with ``core.plan``
on the session's world (an immutable value: no lock held), and ``engine_reason`` says why
it is not the session's field. The session keeps the result (and broadcasts a ``path``
event) only while the world is the one planned in, and an edit forgets it
(:meth:`Planner.on_edit`).
"""

from __future__ import annotations

import time

import numpy as np
from neurofield.server import planning, wire
from neurofield.server.errors import Interrupted

from neurofield import core

RUN_TRIES = 3  # times the field is run on before the plan reads it (edits may interleave)


class Planner:
    """The session's planner: ``last`` is the plan of the current world (None: none yet).

    It keeps no reference to its session: :meth:`plan_on` and :meth:`keep` get it as
    ``host`` (its ``lock``, ``world``, ``field``, ``closed``, ``check_open()``, ``emit()``,
    ``touch()``, ``run()``, ``field_advanced()``) for the call."""

    def __init__(self) -> None:
        self.last = None

    def on_edit(self, event) -> None:
        self.last = None

    def plan_on(self, host):
        """``(result, engine_reason, figures)`` of a plan on ``host``'s world, kept
        (:meth:`keep`): the host's own field climbed when it is the plan's field, else
        :meth:`plan`; ``figures`` as :func:`plan_figures` gives them."""
        host.check_open()
        started = time.perf_counter()
        world = host.world  # an immutable value: plan without holding the lock
        if world.start is not None and world.goal is not None and field_plans(world, host.field):
            return self._plan_on_field(host, started)
        result = self.plan(world)
        reason = result.engine_reason
        if world.params["engine"] == "auto" and host.field is not None:
            metric = world.params["metric"]
            name = metric if isinstance(metric, str) else "custom"
            reason = (
                f"the session's field runs the chebyshev metric, not {name!r}, so its LTA "
                f"is not this metric's; {reason}"
            )
        figures = self._keep_why(host, world, result, reason, started)
        return result, reason, figures

    def _plan_on_field(self, host, started: float):
        """Run the host's field on until the start fires, then climb it (the run hands the
        lock over between chunks like ``run``; the climb holds it). The run stops at its
        next chunk once this thread's plan is cancelled (``core.cancel_when``: a big plan
        whose client went away) and raises ``Cancelled``."""
        cancel = core.cancel_event()
        for _ in range(RUN_TRIES):
            try:
                host.run(cancel=cancel)
            except Interrupted:  # an edit meanwhile: run on in the new world
                continue
            with host.lock:
                field, start = host.field, host.world.start
                if field is not None and field.settled and field.has_fired(start):
                    break
        with host.lock:
            host.check_open()
            world, field = host.world, host.field
            if field is None or not field_plans(world, field):
                changed = True  # the world changed meanwhile: plan on the new one
            else:
                changed = False
                tick = field.tick
                options = planning.plan_options(world.params, periodic=world.periodic)
                with planning.wire_errors():
                    result = core.plan_on_field(field, world.start, options)
                if field.tick != tick:  # it ran on under the lock (edits kept interrupting)
                    host.field_advanced()
                reason = field_reason(result, world.params)
                figures = self._keep_why(host, world, result, reason, started)
        return self.plan_on(host) if changed else (result, reason, figures)

    def _keep_why(self, host, world, result, reason: str, started: float) -> dict:
        body = planning.result_json(result)
        body["engine_reason"] = reason
        figures = plan_figures(world, result, time.perf_counter() - started)
        body.update(figures)
        self.keep(host, world, result, body)
        return figures

    def keep(self, host, world, result, body: dict, kept=None) -> None:
        """Keep ``result`` as ``last`` and send the ``path`` event ``body`` when ``world``
        is still ``host``'s (``kept()`` first: an arm session keeps its angles too)."""
        with host.lock:
            if world.version == host.world.version and not host.closed:
                self.last = result
                if kept is not None:
                    kept()
                host.emit(wire.path_event(body))
            host.touch()

    @staticmethod
    def plan(world):
        """``core.plan`` on ``world`` (ValueError without start or goal, or naming the
        parameter core refuses)."""
        if world.start is None:
            raise ValueError("start: the session has no start; set one first (PATCH start)")
        if world.goal is None:
            raise ValueError("goal: the session has no goal; set one first (PATCH goal)")
        options = planning.plan_options(world.params, periodic=world.periodic)
        with planning.wire_errors():
            return core.plan(world.free, world.start, world.core_goal(), options, cost=world.cost)


def field_plans(world, field) -> bool:
    """Whether a plan on ``world`` climbs the session's ``field`` (engine auto or field,
    and the metric the field runs)."""
    params = world.params
    if params["engine"] not in ("auto", "field") or field is None:
        return False
    kernel = core.metric_kernel(planning.core_metric(params["metric"]), world.free.ndim)
    return np.array_equal(kernel, field.kernel, equal_nan=True)


def field_reason(result, params: dict) -> str:
    """``engine_reason`` of a plan that climbed the session's own field."""
    asked = "engine 'field' was asked for" if params["engine"] == "field" else "auto"
    return (
        f"field, tick {result.ticks}: the session's own wave, its LTA climbed at the tick "
        f"it has reached ({asked}; POST /api/plan answers the same map with the fastest "
        "exact engine)"
    )


def exact_cost(world, free) -> float | None:
    """The exact distance from ``world``'s start on ``free`` (the session's grid less its
    movers) under its metric and cost layer (None: unreachable)."""
    params = world.params
    dist = core.exact_distance(
        free,
        world.core_goal(),
        metric=planning.core_metric(params["metric"]),
        corner_cutting=bool(params["corner_cutting"]),
        periodic=world.periodic,
        cost=world.cost,
    )
    value = float(dist[world.start])
    return value if np.isfinite(value) else None


def compared(cost, exact) -> str:
    """What the exact-distance check found."""
    if exact is None:
        return "the exact distance: the goal is not reachable"
    if cost is None or not np.isfinite(cost):
        return f"the exact distance is {exact:g}; this plan did not reach the goal"
    if abs(cost - exact) <= 1e-9 * max(1.0, abs(exact)):
        return "equal to the exact distance"
    return f"{cost - exact:g} above the exact distance {exact:g}"


def path_length(path, periodic) -> float:
    """The length of ``path`` (cells, one index per axis) in cells: the sum of its steps'
    straight-line lengths (a diagonal step is sqrt 2; a step across a wrapped axis is the
    short way round, one cell)."""
    cells = np.asarray(path, dtype=np.float64)
    if len(cells) < 2:
        return 0.0
    steps = np.abs(np.diff(cells, axis=0))
    steps = np.minimum(steps, 1.0)  # a wrapped axis' step (n - 1 apart) is one cell
    return float(np.sqrt((steps**2).sum(axis=1)).sum())


def plan_figures(world, result, seconds: float) -> dict:
    """What the page's Stats show of a session's plan besides its cost: ``length`` [cells]
    and, with a world frame, ``length_m`` [m] and ``path_xy``; ``seconds`` the plan took
    (the field's run on included); ``work``: the field's ticks (``unit`` "ticks"), or the
    cells an exact engine labelled with their distance (``unit`` "cells"; none for A*,
    which keeps no distance map)."""
    length = path_length(result.path, world.periodic)
    out = {"length": length, "seconds": float(seconds)}
    frame = world.frame
    if frame is not None:
        out["length_m"] = length * frame.resolution
        out["path_xy"] = frame.to_xy(result.path)
    if result.engine == "field" and result.ticks is not None:
        out["work"] = {"unit": "ticks", "count": int(result.ticks)}
    elif result.lta is not None:
        labelled = np.isfinite(result.lta) & world.free  # (walls hold no distance)
        out["work"] = {"unit": "cells", "count": int(labelled.sum())}
    return out
