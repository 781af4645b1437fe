"""Dependencies of the route handlers, as ``Annotated`` aliases."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import Depends, Request
from neurofield.server import grids
from neurofield.server.library import MapLibrary
from neurofield.server.schemas import Grid
from neurofield.server.sessions import SessionManager
from neurofield.server.settings import Settings


# async on purpose: FastAPI calls an async dependency on the loop, a plain one in a worker
# thread (one more thread hop per request, as costly as a small request's own work).
async def get_app_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_sessions(request: Request) -> SessionManager:
    return request.app.state.sessions


async def get_library(request: Request) -> MapLibrary:
    return request.app.state.library


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
SessionsDep = Annotated[SessionManager, Depends(get_sessions)]
LibraryDep = Annotated[MapLibrary, Depends(get_library)]


def grid_to_free(grid: Grid, settings: Settings, *, field: str = "grid") -> np.ndarray:
    """The bool grid of a request's ``grid`` within the settings' limits (``server.grids``)."""
    return grids.free_from_grid(
        grid, max_cells=settings.max_cells, max_ndim=settings.max_ndim, field=field
    )
