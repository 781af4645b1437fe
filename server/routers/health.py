"""Liveness and the page's configuration."""

from __future__ import annotations

from fastapi import APIRouter, Request
from fastapi.responses import JSONResponse
from neurofield.server import __version__
from neurofield.server.config import public_config
from neurofield.server.deps import SettingsDep
from neurofield.server.schemas import Config, Health

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", response_model=Health, responses={503: {"model": Health}})
async def health(request: Request) -> JSONResponse:
    """The service is up and its plan kernels are compiled (answered on the event loop: no
    worker thread needed).  While they still compile at start-up (``warm_up``) the answer
    is 503 with ``status: "warming"`` and ``Retry-After``; the page and the rest of the API
    already answer then."""
    state = request.app.state
    warm = getattr(state, "warm_up", None)
    seconds = {} if warm is None else dict(warm.seconds)
    lanes = (("small", "plan_pool"), ("big", "big_plan_pool"))
    plans = {name: getattr(state, key).counts() for name, key in lanes if hasattr(state, key)}
    if warm is not None and not warm.ready("plan"):
        body = Health(status="warming", version=__version__, warm_up=seconds, plans=plans)
        return JSONResponse(body.model_dump(), status_code=503, headers={"retry-after": "1"})
    body = Health(status="ok", version=__version__, warm_up=seconds, plans=plans)
    return JSONResponse(body.model_dump())


@router.get("/config", response_model=Config)
async def config(request: Request, settings: SettingsDep) -> JSONResponse:
    """Limits, core's lists (metrics, engines, ...), the session defaults, the sliders'
    ranges, the inhibition bound, the map-name pattern and the 3-D scene's port."""
    scene = getattr(request.app.state, "scene", None)
    return JSONResponse(public_config(settings, viser_port=getattr(scene, "port", None)))
