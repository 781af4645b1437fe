"""The map library: named maps kept in SQLite under the data directory."""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request, Response
from fastapi.responses import StreamingResponse
from neurofield.server import costs, grids, pieces
from neurofield.server.bodies import openapi_body, read_body
from neurofield.server.constants import NAME_PATTERN
from neurofield.server.deps import LibraryDep, SettingsDep, grid_to_free
from neurofield.server.errors import NotFound, error_responses
from neurofield.server.offload import heavy, json_bytes, json_response
from neurofield.server.schemas import MapInfo, MapOut, MapPut
from starlette.concurrency import run_in_threadpool

router = APIRouter(prefix="/api/maps", tags=["maps"])

Name = Annotated[
    str,
    Path(
        pattern=NAME_PATTERN, description="letters, digits, '_', '.', '-'", examples=["warehouse-1"]
    ),
]


GridForm = Annotated[
    Literal["rows", "packed"] | None,
    Query(
        alias="grid",
        description="how the grid comes: rows (2-D only) or packed; default rows for 2-D "
        "maps, packed for the others",
    ),
]


def _out(stored: dict, form: str | None = None, later: list | None = None) -> dict:
    if later is not None and pieces.rows_later(stored["free"], form):
        later.append(("rows", stored["free"]))
        grid = {"rows": list(pieces.ROWS_LATER)}  # before meta: with_rows takes the first
    else:
        grid = grids.grid_json(stored["free"], form)
    cost = stored["cost"]
    if cost is not None and later is not None and cost.size > pieces.STREAM_CELLS:
        later.append(("cost", cost))
        cost = costs.cost_placeholder(cost)
    else:
        cost = costs.cost_json(cost)
    return {
        "name": stored["name"],
        "shape": stored["shape"],
        "height": stored["height"],
        "width": stored["width"],
        "grid": grid,
        "start": None if stored["start"] is None else list(stored["start"]),
        "goal": None if stored["goal"] is None else list(stored["goal"]),
        "goals": [list(g) for g in stored["goals"]],
        "cost": cost,
        "meta": stored["meta"],
        "created": stored["created"],
        "updated": stored["updated"],
        "builtin": stored["builtin"],
    }


def _get(library, name: str) -> dict:
    try:
        return library.get(name)
    except KeyError:
        raise NotFound(f"map: no map named {name!r}") from None


@router.get("", response_model=list[MapInfo])
def list_maps(library: LibraryDep) -> list[dict]:
    """Every stored map (name, size, last save), sorted by name."""
    return library.list()


@router.put(
    "/{name}",
    response_model=MapInfo,
    responses=error_responses(409, 413, 422),
    openapi_extra=openapi_body(MapPut),
)
async def put_map(name: Name, request: Request, library: LibraryDep, settings: SettingsDep) -> dict:
    """Store a map under ``name`` (replaces an existing user map; built-in maps: 409)."""
    body = await read_body(request, MapPut)
    return await run_in_threadpool(_put, library, name, body, settings)


def _put(library, name: str, body: MapPut, settings) -> dict:
    free = grid_to_free(body.grid, settings)
    start = grids.check_cell("start", body.start, free)
    goals = () if body.goal is None else costs.check_goals(body.goal, free)
    cost = costs.cost_from_json(body.cost, free.shape)
    return library.save(
        name,
        free,
        start=start,
        goal=goals[0] if goals else None,
        goals=goals[1:],
        cost=cost,
        meta=body.meta,
    )


@router.get("/{name}", response_model=MapOut, responses=error_responses(404, 422))
async def get_map(
    name: Name, library: LibraryDep, request: Request, form: GridForm = None
) -> Response:
    """One stored map with its grid (rows for 2-D maps, packed for the others, or as
    ``?grid=`` asks)."""
    return await heavy(request, _map_answer, library, name, form)


def _map_answer(library, name: str, form: str | None) -> Response:
    later: list = []
    body = json_bytes(_out(_get(library, name), form, later), MapOut)
    if not later:
        return json_response(body)
    return StreamingResponse(pieces.with_later(body, later), media_type="application/json")


@router.delete("/{name}", status_code=204, responses=error_responses(404, 409, 422))
def delete_map(name: Name, library: LibraryDep) -> Response:
    """Delete a stored map (built-in maps: 409)."""
    try:
        library.delete(name)
    except KeyError:
        raise NotFound(f"map: no map named {name!r}") from None
    return Response(status_code=204)
