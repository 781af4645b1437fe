"""Stateless planning: grid, start and goal in, path out."""

from __future__ import annotations

from fastapi import APIRouter

import core
from server import planning
from server.deps import SettingsDep, grid_to_free
from server.errors import error_responses
from server.schemas import PlanRequest, PlanResponse

router = APIRouter(prefix="/api", tags=["plan"])


@router.post(
    "/plan",
    response_model=PlanResponse,
    response_model_exclude_unset=True,
    responses=error_responses(413, 422),
)
def plan(body: PlanRequest, settings: SettingsDep) -> dict:
    """Plan a path on ``grid`` from ``start`` to ``goal`` with the oscillatory field.

    An unreachable goal is not an error: ``reached`` is false and ``reason`` says why.
    """
    free = grid_to_free(body.grid, settings)
    start = planning.check_cell("start", body.start, free)
    goal = planning.check_cell("goal", body.goal, free)
    params = planning.merge_params(None, body.model_dump(include=set(planning.DEFAULT_PARAMS)))
    planning.check_params(params)
    result = core.plan(free, start, goal, **planning.plan_kwargs(params))
    return planning.result_json(result, include_lta=body.include_lta)
