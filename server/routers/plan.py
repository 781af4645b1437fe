"""Stateless planning: grid, start and goal in, path out."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response
from neurofield.server import costs, grids, planning, wire, world
from neurofield.server.bodies import openapi_body, parse, read_raw
from neurofield.server.deps import grid_to_free
from neurofield.server.errors import NotFound, error_responses
from neurofield.server.offload import in_its_lane, json_bytes, json_response, planned
from neurofield.server.schemas import PlanManyRequest, PlanManyResponse, PlanRequest, PlanResponse

from neurofield import core

router = APIRouter(prefix="/api", tags=["plan"])
_PARAM_KEYS = frozenset(planning.DEFAULT_PARAMS) & frozenset(PlanRequest.model_fields)


def _problem(body, settings, starts: list, world_in=None) -> tuple:
    """What a plan request's body asks, checked: ``(free, starts, goal, core.PlanOptions,
    cost, work)``; ``starts``: ``(field name, cell)`` pairs; ``work``: ``planning.check_work``.
    ``world_in``: the ``(free, goal, cost)`` already resolved (a stored map, metres), else
    the body's."""
    if world_in is None:
        free = grid_to_free(body.grid, settings)
        goal_in, cost_in = body.goal, body.cost
    else:
        free, goal_in, cost_in = world_in
    cells = [grids.check_cell(name, cell, free) for name, cell in starts]
    goals = costs.check_goals(goal_in, free)
    cost = costs.cost_from_json(cost_in, free.shape)
    periodic = grids.check_periodic(body.periodic, free.shape)
    # the dump has every key the request has, defaults filled in (noise whole): a shallow
    # merge over the defaults is merge_params without its deep copies
    params = {
        **planning.DEFAULT_PARAMS,
        "noise": dict(planning.DEFAULT_NOISE),
        **body.model_dump(include=_PARAM_KEYS),
    }
    options = planning.plan_options(params, periodic=periodic, need_lta=body.include_lta)
    work = planning.check_work(free.size, len(cells), params, settings)
    goal = goals[0] if len(goals) == 1 else list(goals)
    return free, cells, goal, options, cost, work


class NeedsLibrary(LookupError):
    """A request naming a stored map, planned where no library is at hand (the fast
    path hands it to the route)."""


def _xy_cell(field: str, xy, frame) -> list:
    """The cell of the point ``xy`` [m] in the world ``frame`` (``field`` names it)."""
    if frame is None:
        raise ValueError(
            f"{field}: metres need the map's world frame: give resolution (and origin) "
            "with the grid, or a stored map imported from ROS (map)"
        )
    return list(frame.to_cell(field, xy))


def _pick(name: str, cell, xy, stored, frame):
    """A request's ``name`` (cells) or ``name_xy`` (metres), else the stored map's."""
    if cell is not None and xy is not None:
        raise ValueError(f"{name}: give {name} (cells) or {name}_xy (metres), not both")
    if xy is not None:
        return _xy_cell(f"{name}_xy", xy, frame)
    if cell is None and stored is None:
        raise ValueError(f"{name}: required: a cell (one index per axis), or {name}_xy in metres")
    return cell if cell is not None else stored


def _plan_world(body, settings, library):
    """``(free, start, goal, cost, frame)`` of a plan request: its grid or the stored map
    ``map``, cells or metres (``server.world``)."""
    free, stored, frame = _map_of(body, settings, library)
    start = _pick("start", body.start, body.start_xy, stored.get("start"), frame)
    goal = _pick("goal", body.goal, body.goal_xy, stored.get("goal"), frame)
    cost = body.cost if "cost" in body.model_fields_set else stored.get("cost")
    return free, start, goal, cost, frame


def _map_of(body, settings, library):
    """``(free, stored, frame)``: the request's grid or its stored map (``stored``: the map's
    start, goal, cost, frame), and the world frame (the body's, else the map's)."""
    if (body.grid is None) == (body.map is None):
        raise ValueError("grid: give exactly one of `grid` and `map`")
    stored = {}
    if body.grid is not None:
        free = grid_to_free(body.grid, settings)
    else:
        if library is None:
            raise NeedsLibrary(body.map)
        try:
            got = library.get(body.map)
        except KeyError:
            raise NotFound(f"map: no map named {body.map!r}") from None
        free = got["free"]
        goals = [list(g) for g in got["goals"]]
        stored = {
            "start": got["start"],
            "goal": goals if len(goals) > 1 else got["goal"],
            "cost": got["cost"],
            "frame": world.frame_of_meta(got["meta"] or {}, free.shape),
        }
    if body.resolution is not None or body.origin is not None:
        frame = world.frame_of(body.resolution, body.origin, free.shape)
    else:
        frame = stored.get("frame")
    return free, stored, frame


def _plan_json(raw: bytes, settings, library=None) -> bytes | list[bytes]:
    body = parse(PlanRequest, raw)  # here, in the plan's worker: one thread hop per plan
    if body.map is None:  # the stored map brings its own start and goal
        if body.start is None and body.start_xy is None:
            raise ValueError("start: required: a cell (one index per axis), or start_xy in metres")
        if body.goal is None and body.goal_xy is None:
            raise ValueError("goal: required: a cell or a list of cells, or goal_xy in metres")
    if body.grid is not None and body.map is None and body.start_xy is body.goal_xy is None:
        problem = _problem(body, settings, [("start", body.start)])
        free, (start,), goal, options, cost, work = problem
        frame = (
            None
            if body.resolution is None and body.origin is None
            else world.frame_of(body.resolution, body.origin, free.shape)
        )
    else:
        free, start_in, goal_in, cost_in, frame = _plan_world(body, settings, library)
        free, (start,), goal, options, cost, work = _problem(
            body, settings, [("start", start_in)], (free, goal_in, cost_in)
        )

    def run() -> bytes | list[bytes]:
        with planning.wire_errors():
            result = core.plan(free, start, goal, options, cost=cost)
        # Already plain JSON types (result_json): encode once here instead of FastAPI's
        # generic encoder, which costs more than the plan on big paths; a JSON LTA in
        # pieces (wire.with_lta). The schema is still PlanResponse (schemathesis checks).
        pieced = body.include_lta and body.lta_encoding == "json" and result.lta is not None
        data = planning.result_json(
            result, include_lta=body.include_lta and not pieced, lta_encoding=body.lta_encoding
        )
        if frame is not None:
            data["path_xy"] = frame.to_xy(data["path"])
        head = json_bytes(data)
        return wire.with_lta(head, result.lta) if pieced else head

    return in_its_lane(work, settings, run)


@router.post(
    "/plan",
    response_model=PlanResponse,
    response_model_exclude_unset=True,
    responses=error_responses(404, 413, 422),
    openapi_extra=openapi_body(PlanRequest),
)
async def plan(request: Request) -> Response:
    """Plan a path on ``grid`` (or the stored map ``map``) from ``start`` to ``goal`` (a
    cell, or a list of cells: the cheapest; or ``start_xy`` / ``goal_xy`` in metres, with
    the map's world frame) with the oscillatory field, on per-cell ``cost`` when given;
    with a frame the answer adds ``path_xy``.

    An unreachable goal is not an error: ``reached`` is false and ``reason`` says why.
    A plan of more work than NEUROFIELD_MAX_PLAN_WORK (cells x 1 + max_replans) is a 413;
    one over NEUROFIELD_BIG_PLAN_WORK waits for its turn in the big plans' lane (small
    plans go on meanwhile) and stops once its client goes.
    """
    # the settings straight from the app's state: a dependency costs FastAPI a second
    # round of dependency solving on the loop, per request
    raw = await read_raw(request)
    state = request.app.state
    data = await planned(request, _plan_json, raw, state.settings, state.library)
    return json_response(data)


def _plan_many_json(raw: bytes, settings, library=None) -> bytes:
    body = parse(PlanManyRequest, raw)
    if (body.starts is None) == (body.starts_xy is None):
        raise ValueError("starts: give exactly one of `starts` (cells) and `starts_xy` (metres)")
    free, stored, frame = _map_of(body, settings, library)
    if body.starts_xy is not None:
        starts_in = [_xy_cell(f"starts_xy[{i}]", xy, frame) for i, xy in enumerate(body.starts_xy)]
    else:
        starts_in = body.starts
    goal_in = _pick("goal", body.goal, body.goal_xy, stored.get("goal"), frame)
    cost_in = body.cost if "cost" in body.model_fields_set else stored.get("cost")
    named = [(f"starts[{i}]", cell) for i, cell in enumerate(starts_in)]
    free, starts, goal, options, cost, work = _problem(
        body, settings, named, (free, goal_in, cost_in)
    )
    return in_its_lane(
        work, settings, lambda: _plan_many_run(body, free, starts, goal, options, cost, frame)
    )


def _plan_many_run(body, free, starts, goal, options, cost, frame) -> bytes | list[bytes]:
    with planning.wire_errors():
        results = core.plan_many(free, starts, goal, options, cost=cost)
    each = [planning.result_json(r) for r in results]
    if frame is not None:
        for data in each:
            data["path_xy"] = frame.to_xy(data["path"])
    out = {
        "results": each,
        "engine": each[0]["engine"],
        "engine_reason": each[0]["engine_reason"],
        "ticks": each[0]["ticks"],
    }
    lta = results[0].lta if body.include_lta else None
    if lta is not None and body.lta_encoding == "base64":
        out.update(lta=wire.lta_base64(lta), lta_encoding="base64", lta_dtype="<f4")
    head = json_bytes(out)
    if lta is None or body.lta_encoding == "base64":
        return head
    return wire.with_lta(head, lta)  # in pieces


@router.post(
    "/plan/many",
    response_model=PlanManyResponse,
    response_model_exclude_unset=True,
    responses=error_responses(404, 413, 422),
    openapi_extra=openapi_body(PlanManyRequest),
)
async def plan_many(request: Request) -> Response:
    """Plan from each of ``starts`` to ``goal`` on one grid (or the stored map ``map``) with
    one wave (many robots, one goal): the paths and costs of separate ``/api/plan`` calls, the
    engine run once. ``starts_xy`` / ``goal_xy`` in metres with a world frame (the body's
    ``resolution`` and ``origin``, or the map's); with a frame each result adds ``path_xy``.
    Its work is cells x starts x (1 + max_replans) engine runs (limits as ``/api/plan``)."""
    raw = await read_raw(request)
    state = request.app.state
    data = await planned(request, _plan_many_json, raw, state.settings, state.library)
    return json_response(data)
