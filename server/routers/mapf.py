"""Multi-agent path finding: a grid (or a library map) and agents (or a stored scenario)
in, paths out."""

from __future__ import annotations

import re

from fastapi import APIRouter, Request, Response
from neurofield.core.mapf import solve
from neurofield.server.deps import grid_to_free
from neurofield.server.errors import NotFound, error_responses
from neurofield.server.offload import json_bytes, json_response, planned
from neurofield.server.scenarios import agents_of
from neurofield.server.schemas import MAX_AGENTS, MapfRequest, MapfResponse

router = APIRouter(prefix="/api", tags=["mapf"])
# core names agent i's cells starts[i] / goals[i]; the request calls them agents[i].start
_CORE_NAME = re.compile(r"\b(start|goal)s\[(\d+)\]")


def _free(body: MapfRequest, settings, library):
    if (body.grid is None) == (body.map is None):
        raise ValueError("grid: give exactly one of `grid` and `map`")
    if body.grid is not None:
        return grid_to_free(body.grid, settings)
    try:
        free = library.get(body.map)["free"]
    except KeyError:
        raise NotFound(f"map: no map named {body.map!r}") from None
    if free.ndim != 2:
        raise ValueError(f"map: {body.map!r} has {free.ndim} axes; MAPF needs a 2-D map")
    return free


def _mapf_json(body: MapfRequest, settings, library, scenarios) -> bytes:
    limit = settings.mapf_max_seconds
    time_limit = limit if body.time_limit is None else body.time_limit
    if time_limit > limit:
        raise ValueError(f"time_limit: at most {limit:g} s on this server, got {time_limit:g}")
    free = _free(body, settings, library)
    where = f"map {body.map!r}" if body.map is not None else "the grid"
    starts, goals, named = agents_of(body, free, scenarios, max_agents=MAX_AGENTS, where=where)
    try:
        r = solve(free, starts, goals, time_limit=time_limit, solver=body.solver, seed=body.seed)
    except ValueError as exc:
        raise ValueError(_CORE_NAME.sub(named, str(exc))) from None
    return json_bytes(
        {
            "solved": r.solved,
            "paths": r.paths,
            "sum_of_costs": r.sum_of_costs,
            "makespan": r.makespan,
            "lower_bound": r.lower_bound,
            "gap": r.gap,
            "costs": r.costs,
            "solver": r.solver,
            "time": r.time,
            "optimal": r.optimal,
            "nodes": r.nodes,
            "reason": r.reason,
        }
    )


@router.post(
    "/mapf",
    response_model=MapfResponse,
    responses=error_responses(404, 413, 422),
)
async def mapf(request: Request, body: MapfRequest) -> Response:
    """Plan collision-free paths for many agents (4-connected moves or waits, one tick
    each; no two agents on one cell or swapping along an edge): LaCAM by default.

    No plan within ``time_limit`` is not an error: ``solved`` is false and ``reason`` says
    why. Two agents on one start or goal, a cell off the map or on an obstacle, or a goal
    its agent cannot reach is a 422 naming ``agents[i]``.

    Instead of ``agents``, ``scenario`` (a stored MovingAI scenario, ``PUT
    /api/scenarios/{name}``) and ``agents_count`` take its first ``agents_count`` agents:
    404 for an unknown scenario, 422 for a count above its agents or a scenario for a map
    of another size.
    """
    app = request.app
    data = await planned(
        request, _mapf_json, body, app.state.settings, app.state.library, app.state.scenarios
    )
    return json_response(data)
