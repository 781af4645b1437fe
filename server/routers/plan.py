"""Stateless planning: grid, start and goal in, path out."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response
from neurofield.server import costs, grids, planning
from neurofield.server.bodies import openapi_body, parse, read_raw
from neurofield.server.deps import grid_to_free
from neurofield.server.errors import error_responses
from neurofield.server.offload import json_bytes, json_response, planned
from neurofield.server.schemas import PlanManyRequest, PlanManyResponse, PlanRequest, PlanResponse

from neurofield import core

router = APIRouter(prefix="/api", tags=["plan"])
_PARAM_KEYS = frozenset(planning.DEFAULT_PARAMS) & frozenset(PlanRequest.model_fields)


def _problem(body, settings, starts: list) -> tuple:
    """What a plan request's body asks, checked: ``(free, starts, goal, core.PlanOptions,
    cost)``; ``starts``: ``(field name, cell)`` pairs."""
    free = grid_to_free(body.grid, settings)
    cells = [grids.check_cell(name, cell, free) for name, cell in starts]
    goals = costs.check_goals(body.goal, free)
    cost = costs.cost_from_json(body.cost, free.shape)
    periodic = grids.check_periodic(body.periodic, free.shape)
    # the dump has every key the request has, defaults filled in (noise whole): a shallow
    # merge over the defaults is merge_params without its deep copies
    params = {
        **planning.DEFAULT_PARAMS,
        "noise": dict(planning.DEFAULT_NOISE),
        **body.model_dump(include=_PARAM_KEYS),
    }
    options = planning.plan_options(params, periodic=periodic, need_lta=body.include_lta)
    goal = goals[0] if len(goals) == 1 else list(goals)
    return free, cells, goal, options, cost


def _plan_json(raw: bytes, settings) -> bytes:
    body = parse(PlanRequest, raw)  # here, in the plan's worker: one thread hop per plan
    free, (start,), goal, options, cost = _problem(body, settings, [("start", body.start)])
    with planning.wire_errors():
        result = core.plan(free, start, goal, options, cost=cost)
    # Already plain JSON types (result_json): encode once here instead of FastAPI's generic
    # encoder, which costs more than the plan on big paths. The schema is still PlanResponse
    # (schemathesis checks the answers against it).
    return json_bytes(
        planning.result_json(result, include_lta=body.include_lta, lta_encoding=body.lta_encoding)
    )


@router.post(
    "/plan",
    response_model=PlanResponse,
    response_model_exclude_unset=True,
    responses=error_responses(413, 422),
    openapi_extra=openapi_body(PlanRequest),
)
async def plan(request: Request) -> Response:
    """Plan a path on ``grid`` from ``start`` to ``goal`` (a cell, or a list of cells: the
    cheapest) with the oscillatory field, on per-cell ``cost`` when given.

    An unreachable goal is not an error: ``reached`` is false and ``reason`` says why.
    """
    # the settings straight from the app's state: a dependency costs FastAPI a second
    # round of dependency solving on the loop, per request
    raw = await read_raw(request)
    data = await planned(request, _plan_json, raw, request.app.state.settings)
    return json_response(data)


def _plan_many_json(raw: bytes, settings) -> bytes:
    body = parse(PlanManyRequest, raw)
    named = [(f"starts[{i}]", cell) for i, cell in enumerate(body.starts)]
    free, starts, goal, options, cost = _problem(body, settings, named)
    with planning.wire_errors():
        results = core.plan_many(free, starts, goal, options, cost=cost)
    each = [planning.result_json(r) for r in results]
    out = {
        "results": each,
        "engine": each[0]["engine"],
        "engine_reason": each[0]["engine_reason"],
        "ticks": each[0]["ticks"],
    }
    if body.include_lta and results[0].lta is not None:
        shared = planning.result_json(results[0], include_lta=True, lta_encoding=body.lta_encoding)
        for key in ("lta", "lta_encoding", "lta_dtype"):
            if key in shared:
                out[key] = shared[key]
    return json_bytes(out)


@router.post(
    "/plan/many",
    response_model=PlanManyResponse,
    response_model_exclude_unset=True,
    responses=error_responses(413, 422),
    openapi_extra=openapi_body(PlanManyRequest),
)
async def plan_many(request: Request) -> Response:
    """Plan from each of ``starts`` to ``goal`` on one grid with one wave (many robots, one
    goal): the paths and costs of separate ``/api/plan`` calls, the engine run once."""
    raw = await read_raw(request)
    data = await planned(request, _plan_many_json, raw, request.app.state.settings)
    return json_response(data)
