"""``POST /api/plan`` and ``POST /api/plan/many``: stateless plans."""

from __future__ import annotations

from typing import Any, Literal

from neurofield.server.schemas.common import (
    EXAMPLE_ROWS,
    Cell,
    CostLayer,
    Goal,
    Grid,
    MapName,
    Metres,
    Periodic,
    PlanOptions,
    WorldPoint,
)
from pydantic import BaseModel, ConfigDict, Field


class PlanRequest(PlanOptions):
    """A stateless planning request on a grid of any ndim (``start``/``goal``: one index
    per axis)."""

    grid: Grid | None = Field(None, description="the map (or give a stored map's name as map)")
    map: MapName | None = Field(
        None,
        description="a stored map in place of grid: its grid, start, goal, cost layer and "
        "world frame (resolution and origin) unless the request gives them",
    )
    start: Cell | None = Field(None, description="one index per axis (or start_xy)")
    goal: Goal | None = Field(None, description="a cell or a list of cells (or goal_xy)")
    start_xy: WorldPoint | None = Field(None, description="the start in metres (needs a frame)")
    goal_xy: WorldPoint | None = Field(None, description="the goal in metres (needs a frame)")
    resolution: float | None = Field(
        None,
        gt=0,
        le=1e6,
        allow_inf_nan=False,
        description="[m/cell] a 2-D grid's world frame (ROS map_server convention: cell (row, "
        "col) centre at x = ox + (col + 0.5) * res, y = oy + (H - row - 0.5) * res); then "
        "the answer has path_xy",
    )
    origin: list[Metres] | None = Field(
        None,
        min_length=2,
        max_length=3,
        description="[m] (ox, oy[, yaw]) the lower-left corner of the grid (default 0, 0)",
    )
    cost: CostLayer | None = None
    periodic: Periodic = False
    include_lta: bool = Field(
        False,
        description="add the LTA map (nested lists of floats, one level per axis); without "
        "it engine auto routes a noise-free plan with A* (no LTA computed)",
    )
    lta_encoding: Literal["json", "base64"] = Field(
        "json",
        description="with include_lta: json = nested lists; base64 = little-endian float32, "
        "C order (4 bytes a cell: use it for big grids)",
    )
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"grid": {"rows": EXAMPLE_ROWS}, "start": [0, 0], "goal": [3, 3]},
                {
                    "grid": {"rows": EXAMPLE_ROWS},
                    "start": [0, 0],
                    "goal": [3, 3],
                    "metric": "octile",
                    "corner_cutting": False,
                    "noise": {"selection_bits": 2, "seed": 1},
                    "include_lta": True,
                },
            ]
        },
    )


class PlanResponse(BaseModel):
    """What the planner found."""

    reached: bool = Field(description="the robot got to the goal")
    path: list[list[int]] = Field(
        description="cells (one index per axis) from start to where it ended"
    )
    cost: float | None = Field(description="path cost under the metric (null: infinite)")
    ticks: int | None = Field(description="field ticks until the start fired (null: no field)")
    engine: str = Field(description="engine that produced the LTA (astar: routed the path, no LTA)")
    replans: int
    stop: list[int] | None = Field(description="cell where the robot stopped")
    reason: str | None = Field(description="why it did not reach the goal (null: reached)")
    early_stops: list[list[int]] = Field(default_factory=list)
    warnings: list[str] = Field(
        default_factory=list,
        description="why the result may not be what the theorem promises (e.g. inhibition "
        "below the period-2 bound)",
    )
    engine_reason: str = Field(description="why this engine was used")
    lta: list[Any] | str | None = Field(
        None,
        description="only with include_lta: nested lists (one level per axis), or the "
        "base64 of float32 with lta_encoding=base64",
    )
    lta_encoding: Literal["base64"] | None = Field(None, description="with lta_encoding=base64")
    lta_dtype: Literal["<f4"] | None = Field(None, description="with lta_encoding=base64")
    path_xy: list[list[float]] | None = Field(
        None, description="with a world frame: the path's cell centres [x, y] in metres"
    )
    exact_cost: float | None = Field(
        None, description="a session's path with check: the exact distance from the start"
    )
    model_config = ConfigDict(extra="allow")


MAX_STARTS = 4096


class PlanManyRequest(PlanOptions):
    """Many robots, one goal: a path from each of ``starts`` on one grid with one wave
    (``core.plan_many``: the engine runs once, every robot climbs the same LTA)."""

    grid: Grid | None = Field(None, description="the map (or give a stored map's name as map)")
    map: MapName | None = Field(
        None, description="a stored map in place of grid: its grid, goal, cost and world frame"
    )
    starts: list[Cell] | None = Field(
        None, min_length=1, max_length=MAX_STARTS, description="one cell per robot (or starts_xy)"
    )
    starts_xy: list[WorldPoint] | None = Field(
        None, min_length=1, max_length=MAX_STARTS, description="the starts in metres (a frame)"
    )
    goal: Goal | None = Field(None, description="a cell or a list of cells (or goal_xy)")
    goal_xy: WorldPoint | None = Field(None, description="the goal in metres (needs a frame)")
    resolution: float | None = Field(
        None, gt=0, le=1e6, allow_inf_nan=False, description="[m/cell] as /api/plan's"
    )
    origin: list[Metres] | None = Field(
        None, min_length=2, max_length=3, description="[m] (ox, oy[, yaw]) as /api/plan's"
    )
    cost: CostLayer | None = None
    periodic: Periodic = False
    include_lta: bool = Field(False, description="add the shared LTA map (as /api/plan does)")
    lta_encoding: Literal["json", "base64"] = "json"
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"grid": {"rows": EXAMPLE_ROWS}, "starts": [[0, 0], [3, 0]], "goal": [3, 3]}
            ]
        },
    )


class PlanManyResponse(BaseModel):
    """One plan per start, in order, and the shared wave's engine (and LTA if asked)."""

    results: list[PlanResponse]
    engine: str
    engine_reason: str
    ticks: int | None = Field(description="the shared wave's ticks (null: no field)")
    lta: list[Any] | str | None = None
    lta_encoding: Literal["base64"] | None = None
    lta_dtype: Literal["<f4"] | None = None
