"""Liveness and the page's configuration."""

from __future__ import annotations

from fastapi import APIRouter, Request

from neurofield import __version__
from server.deps import SettingsDep
from server.schemas import Config, Health, Limits

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", response_model=Health)
def health() -> Health:
    """The service is up."""
    return Health(status="ok", version=__version__)


@router.get("/config", response_model=Config)
def config(request: Request, settings: SettingsDep) -> Config:
    """Version, the 3-D scene's port (null when no scene runs) and the limits."""
    scene = getattr(request.app.state, "scene", None)
    return Config(
        version=__version__,
        viser_port=getattr(scene, "port", None),
        limits=Limits(
            max_cells=settings.max_cells,
            max_sessions=settings.max_sessions,
            max_body_bytes=settings.max_body_bytes,
        ),
    )
