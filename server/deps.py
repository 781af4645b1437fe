"""Dependencies of the route handlers (``Annotated`` aliases) and input helpers."""

from __future__ import annotations

from typing import Annotated

import numpy as np
from fastapi import Depends, Request

from core.maps import parse_rows
from server.errors import TooLarge
from server.library import MapLibrary
from server.schemas import Grid
from server.sessions import MAX_SIDE, SessionManager
from server.settings import Settings


def get_app_settings(request: Request) -> Settings:
    return request.app.state.settings


def get_sessions(request: Request) -> SessionManager:
    return request.app.state.sessions


def get_library(request: Request) -> MapLibrary:
    return request.app.state.library


SettingsDep = Annotated[Settings, Depends(get_app_settings)]
SessionsDep = Annotated[SessionManager, Depends(get_sessions)]
LibraryDep = Annotated[MapLibrary, Depends(get_library)]


def grid_to_free(grid: Grid, settings: Settings, *, field: str = "grid") -> np.ndarray:
    """The bool grid of ``grid`` (413 when over the cell limit, 422 naming the row)."""
    rows = grid.rows
    h, w = len(rows), len(rows[0])
    if h * w > settings.max_cells:
        raise TooLarge(
            f"{field}: {h}x{w} = {h * w} cells is over the limit of {settings.max_cells} cells"
        )
    if h > MAX_SIDE or w > MAX_SIDE:
        raise TooLarge(f"{field}: {h}x{w} has a side over {MAX_SIDE} cells")
    free = rows_to_free(rows)
    if free is not None:
        return free
    try:
        return parse_rows(rows)
    except ValueError as exc:
        raise ValueError(f"{field}.{exc}") from None


_CODES = np.zeros(256, dtype=np.int8)  # 1 = free, 0 = obstacle, -1 = not allowed
_CODES[:] = -1
_CODES[ord(".")] = 1
_CODES[ord("#")] = 0
_CODES[ord("@")] = 0


def rows_to_free(rows: list[str]) -> np.ndarray | None:
    """Fast path of ``core.maps.parse_rows`` for well-formed rows (one numpy pass instead
    of a Python loop per row); None when anything is off, so that ``parse_rows`` (the
    reference) produces the error message."""
    width = len(rows[0])
    if width == 0 or any(len(r) != width for r in rows):
        return None
    try:
        data = "".join(rows).encode("ascii")
    except UnicodeEncodeError:
        return None
    codes = _CODES[np.frombuffer(data, dtype=np.uint8)]
    if (codes < 0).any():
        return None
    return (codes == 1).reshape(len(rows), width)
