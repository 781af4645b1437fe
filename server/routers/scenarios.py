"""MAPF scenarios beside the map library: MovingAI ``.scen`` files stored by name.

- ``PUT /api/scenarios/{name}``: the ``.scen`` text as the body (any content type; UTF-8);
  a 422 names the line that is not a MovingAI scenario line, or a second map in one file.
- ``GET /api/scenarios``: every stored scenario's info (map file and size, agents).
- ``GET /api/scenarios/{name}``: the ``.scen`` text as stored; ``DELETE`` removes it.

``POST /api/mapf`` takes ``"scenario": name, "agents_count": k`` for its first k agents.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path, Request, Response
from neurofield.server.constants import NAME_PATTERN
from neurofield.server.errors import NotFound, error_responses
from neurofield.server.schemas import ScenarioInfo
from starlette.concurrency import run_in_threadpool

router = APIRouter(prefix="/api/scenarios", tags=["mapf"])

Name = Annotated[
    str,
    Path(
        pattern=NAME_PATTERN,
        description="letters, digits, '_', '.', '-'",
        examples=["random-32-32-20-random-1"],
    ),
]
_SCEN_BODY = {
    "requestBody": {
        "required": True,
        "description": "a MovingAI MAPF .scen file (version 1, one agent a line)",
        "content": {
            "text/plain": {"schema": {"type": "string", "minLength": 1, "pattern": "^version 1"}}
        },
    }
}


def scenarios(request: Request):
    return request.app.state.scenarios


def _missing(name: str) -> NotFound:
    return NotFound(f"scenario: no scenario named {name!r}")


@router.get("", response_model=list[ScenarioInfo])
def list_scenarios(request: Request) -> list[dict]:
    """Every stored scenario (map file and size it names, agents), sorted by name."""
    return scenarios(request).list()


@router.put(
    "/{name}",
    response_model=ScenarioInfo,
    responses=error_responses(413, 422),
    openapi_extra=_SCEN_BODY,
)
async def put_scenario(name: Name, request: Request) -> dict:
    """Store a MovingAI ``.scen`` file under ``name`` (replacing one stored there)."""
    raw = await request.body()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"body: not UTF-8 text (byte {exc.start})") from None
    if not text.strip():
        raise ValueError("body: empty; send the .scen file's text")
    return await run_in_threadpool(scenarios(request).save, name, text)


@router.get(
    "/{name}",
    response_class=Response,
    responses={
        200: {"content": {"text/plain": {}}, "description": "the .scen text"},
        **error_responses(404, 422),
    },
)
def get_scenario(name: Name, request: Request) -> Response:
    """A stored scenario's ``.scen`` text, as it was stored."""
    try:
        text = scenarios(request).text(name)
    except KeyError:
        raise _missing(name) from None
    return Response(text, media_type="text/plain; charset=utf-8")


@router.delete("/{name}", status_code=204, responses=error_responses(404, 422))
def delete_scenario(name: Name, request: Request) -> Response:
    """Delete a stored scenario."""
    try:
        scenarios(request).delete(name)
    except KeyError:
        raise _missing(name) from None
    return Response(status_code=204)
