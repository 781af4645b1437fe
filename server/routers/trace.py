"""``POST /api/plan/trace``: the field's wave beside A*'s and Dijkstra's expansions, cell by
cell, for the compare view (``/compare``)."""

from __future__ import annotations

import time

import numpy as np
from fastapi import APIRouter, Request, Response
from neurofield.server import costs, grids, planning
from neurofield.server.constants import WIRE_NAMES
from neurofield.server.deps import grid_to_free
from neurofield.server.errors import NotFound, TooLarge, error_responses, on_wire
from neurofield.server.offload import json_bytes, json_response, planned
from neurofield.server.schemas import TraceRequest, TraceResponse

from neurofield import core

router = APIRouter(prefix="/api", tags=["plan"])

# why the field cannot run under a metric or cost layer: what would work instead
NO_FIELD = (
    "the field realises move costs as conduction delays of whole ticks, so it runs only "
    "when every move cost (times the cell cost) is a whole number: chebyshev, manhattan, "
    "diagonal or a whole-number kernel or cost layer ({problem})"
)


def _world(body: TraceRequest, settings, library):
    """``(free, start, goal, cost)`` of the request: its grid or the stored map ``map``."""
    if (body.grid is None) == (body.map is None):
        raise ValueError("grid: give exactly one of `grid` and `map`")
    if body.grid is not None:
        free, stored = grid_to_free(body.grid, settings), {}
    else:
        try:
            stored = library.get(body.map)
        except KeyError:
            raise NotFound(f"map: no map named {body.map!r}") from None
        free = stored["free"]
    if free.size > settings.max_trace_cells:
        raise TooLarge(
            f"grid: {free.size} cells is over the trace limit of {settings.max_trace_cells} "
            "(NEUROFIELD_MAX_TRACE_CELLS): a smaller map, or /api/plan for the path alone"
        )
    start = body.start if body.start is not None else stored.get("start")
    goal = body.goal if body.goal is not None else stored.get("goal")
    if start is None:
        raise ValueError("start: required: a cell (one index per axis)")
    if goal is None:
        raise ValueError("goal: required: a cell or a list of cells")
    cost = body.cost if "cost" in body.model_fields_set else stored.get("cost")
    return free, start, goal, cost


def _trace_json(body: TraceRequest, settings, library) -> bytes:
    free, start_in, goal_in, cost_in = _world(body, settings, library)
    start = grids.check_cell("start", start_in, free)
    goals = costs.check_goals(goal_in, free)
    cost = costs.cost_from_json(cost_in, free.shape)
    periodic = grids.check_periodic(body.periodic, free.shape)
    goal = goals[0] if len(goals) == 1 else list(goals)
    options = planning.plan_options(
        {
            **planning.DEFAULT_PARAMS,
            "noise": dict(planning.DEFAULT_NOISE),
            "metric": body.metric,
            "corner_cutting": body.corner_cutting,
        },
        periodic=periodic,
    )
    searches = []
    for algorithm in dict.fromkeys(body.algorithms):  # each once, in the order asked
        t0 = time.perf_counter()
        with planning.wire_errors():
            t = core.search_trace(free, start, goal, options, algorithm=algorithm, cost=cost)
        seconds = time.perf_counter() - t0
        sizes = t.open_sizes()
        searches.append(
            {
                "algorithm": algorithm,
                "reached": t.path is not None,
                "cost": None if t.path is None else t.cost,
                "path": [] if t.path is None else t.path.tolist(),
                "expanded": t.expanded,
                "order": np.ravel_multi_index(tuple(t.order.T), free.shape).tolist()
                if t.expanded
                else [],
                "g": t.g.tolist(),
                "opened": t.opened.ravel().tolist(),
                "closed": t.closed.ravel().tolist(),
                "open_sizes": sizes.tolist(),
                "max_open": int(sizes.max()),
                "seconds": seconds,
            }
        )
    out = {
        "shape": list(free.shape),
        "start": list(start),
        "goal": [list(g) for g in goals],
        "field": None,
        "searches": searches,
    }
    t0 = time.perf_counter()
    try:
        wave = core.wave_trace(free, start, goal, options, cost=cost)
    except core.OptionError as exc:
        if exc.field not in ("metric", "cost"):
            raise on_wire(exc, WIRE_NAMES) from None
        out["field_reason"] = NO_FIELD.format(problem=exc.wire)
        return json_bytes(out)
    seconds = time.perf_counter() - t0
    out["field"] = _wave_json(wave, seconds)
    return json_bytes(out)


def _wave_json(wave, seconds: float) -> dict:
    ticks = wave.ticks or 0
    fire = wave.fire[wave.fire > 0]
    fired_by = np.cumsum(np.bincount(fire, minlength=ticks + 1)[: ticks + 1])
    # active at t: fired at f <= t with t - f even (period 2)
    active_by = [int(((fire <= t) & ((t - fire) % 2 == 0)).sum()) for t in range(ticks + 1)]
    result = wave.result
    finite = result.reached and np.isfinite(result.cost)
    return {
        "ticks": wave.ticks,
        "fire": wave.fire.ravel().tolist(),
        "fired": wave.fired,
        "fired_by_tick": fired_by.tolist(),
        "active_by_tick": active_by,
        "reached": bool(result.reached),
        "cost": float(result.cost) if finite else None,
        "path": np.asarray(result.path).tolist(),
        "seconds": seconds,
    }


@router.post(
    "/plan/trace",
    response_model=TraceResponse,
    response_model_exclude_unset=True,
    responses=error_responses(404, 413, 422),
)
async def plan_trace(request: Request, body: TraceRequest) -> Response:
    """What each planner did on ``grid`` (or the stored map ``map``) from ``start`` to
    ``goal``, cell by cell: the field's wave (the tick each neuron first fired, until the
    start fires; by the theorem LTA = max(0, n - D) that is each cell's distance + 1) and
    core's A* and Dijkstra (the order cells were closed, their g, and when each entered the
    open set), with both costs and the time each took.

    Per-cell arrays are flat in C order over ``shape``. Grids over
    NEUROFIELD_MAX_TRACE_CELLS cells are a 413. A metric whose move costs are not whole
    numbers (octile) has no field trace: ``field`` is null and ``field_reason`` says why.
    """
    app = request.app
    data = await planned(request, _trace_json, body, app.state.settings, app.state.library)
    return json_response(data)
