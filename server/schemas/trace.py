"""Request and response bodies of ``POST /api/plan/trace``: what the field and the searches
did, cell by cell (the compare view, ``/compare``).

Per-cell arrays are flat, in C order over ``shape`` (2-D: index ``row * width + col``).
"""

from __future__ import annotations

from typing import Literal

from neurofield.server.constants import DEFAULT_PARAMS
from neurofield.server.schemas.common import (
    EXAMPLE_ROWS,
    Cell,
    CostLayer,
    Goal,
    Grid,
    MapName,
    Metric,
    Periodic,
)
from pydantic import BaseModel, ConfigDict, Field

#: The searches a trace can run (``core._trace.ALGORITHMS``; tests/server/test_trace_live.py
#: checks they agree).
Algorithm = Literal["astar", "dijkstra"]


class TraceRequest(BaseModel):
    """A grid (or a stored map), a start and a goal, as ``POST /api/plan`` takes them."""

    grid: Grid | None = Field(None, description="the map (or give a stored map's name as map)")
    map: MapName | None = Field(
        None, description="a stored map in place of grid: its grid, start, goal and cost layer"
    )
    start: Cell | None = Field(
        None, description="one index per axis (a stored map's own if left out)"
    )
    goal: Goal | None = Field(None, description="a cell or a list of cells (the nearest is found)")
    cost: CostLayer | None = None
    periodic: Periodic = False
    metric: Metric = Field(DEFAULT_PARAMS["metric"], description='preset name or {"kernel": 3x3}')
    corner_cutting: bool = Field(
        DEFAULT_PARAMS["corner_cutting"], description="diagonal moves past obstacle corners"
    )
    algorithms: list[Algorithm] = Field(
        ["astar", "dijkstra"],
        min_length=1,
        max_length=2,
        description="the searches to trace (Dijkstra: A* with h = 0; breadth-first search "
        "when every move costs 1)",
    )
    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={
            "examples": [{"grid": {"rows": EXAMPLE_ROWS}, "start": [0, 0], "goal": [3, 3]}]
        },
    )


class WaveTraceOut(BaseModel):
    """The field's wave from the goal until the start fired (Eq. 4-5, ``engine="field"``)."""

    ticks: int | None = Field(description="the tick the start fired (null: never)")
    fire: list[int] = Field(
        description="per cell, the tick it first fired (it toggles at every tick after: "
        "period 2), -1 if not by tick `ticks` (by the theorem: its distance + 1)"
    )
    fired: int = Field(description="neurons that fired by tick `ticks`")
    fired_by_tick: list[int] = Field(description="neurons fired by tick t, t = 0..ticks")
    active_by_tick: list[int] = Field(description="neurons active at tick t, t = 0..ticks")
    reached: bool = Field(description="the robot climbing the LTA reached the goal")
    cost: float | None = Field(description="its path's cost (null: none)")
    path: list[list[int]]
    seconds: float = Field(description="the field's run and the climb [s], on this server")


class SearchTraceOut(BaseModel):
    """One search's expansion trace (core's own A*, ``core.search_trace``)."""

    algorithm: Algorithm
    reached: bool
    cost: float | None = Field(description="the path's cost (null: no goal reachable)")
    path: list[list[int]]
    expanded: int = Field(description="cells closed (expanded), the goal included")
    order: list[int] = Field(description="the flat index of each cell closed, in order")
    g: list[float] = Field(description="each closed cell's cost from the start")
    opened: list[int] = Field(
        description="per cell, the cells closed when it entered the open set (-1: never)"
    )
    closed: list[int] = Field(description="per cell, its place in `order` (-1: not closed)")
    open_sizes: list[int] = Field(
        description="the open set's size after s expansions, s = 0..expanded"
    )
    max_open: int = Field(description="the open set's largest size")
    seconds: float = Field(description="the traced search [s], on this server")


class TraceResponse(BaseModel):
    """The field's wave and each search's expansions on one map."""

    shape: list[int]
    start: list[int]
    goal: list[list[int]] = Field(description="the goal cells")
    field: WaveTraceOut | None = Field(description="null when the field cannot run (field_reason)")
    field_reason: str | None = Field(None, description="why there is no field trace")
    searches: list[SearchTraceOut]
