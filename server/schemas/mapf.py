"""Request and response bodies of ``POST /api/mapf`` and ``/api/scenarios`` (pydantic only).

Cells travel as ``[row, col]`` with (0, 0) top-left; a path is a list of cells, one per
tick, from the agent's start to its goal.
"""

from __future__ import annotations

from typing import Annotated, Literal

from neurofield.server.schemas.common import OnMap, _Body, whole
from pydantic import BaseModel, ConfigDict, Field

#: ``core.mapf.SOLVERS`` (tests/server/test_mapf_live.py checks they agree).
MapfSolver = Literal["lacam", "lacam*", "pibt"]
#: Agents of one request.
MAX_AGENTS = 4096

Cell2 = Annotated[
    list[whole(ge=-(2**31), le=2**31 - 1)],
    Field(min_length=2, max_length=2, description="[row, col], (0, 0) top-left", examples=[[0, 0]]),
]


class MapfAgent(_Body):
    start: Cell2
    goal: Cell2


class MapfRequest(OnMap):
    """Agents with a start and a goal each (``agents``), or the first ``agents_count`` of a
    stored scenario (``scenario``), on ``grid`` or the library map ``map``."""

    agents: list[MapfAgent] | None = Field(None, min_length=1, max_length=MAX_AGENTS)
    scenario: str | None = Field(
        None,
        min_length=1,
        max_length=64,
        description="a stored scenario (PUT /api/scenarios/{name}) instead of agents",
    )
    agents_count: whole(ge=1, le=MAX_AGENTS) | None = Field(
        None,
        description="with scenario: its first agents_count agents (default: all of them)",
    )
    solver: MapfSolver = Field(
        "lacam",
        description="lacam: complete, the first plan; lacam*: improves it until time_limit "
        "or optimal (sum of loss); pibt: fastest, incomplete",
    )
    time_limit: float | None = Field(
        None, gt=0, allow_inf_nan=False, description="seconds (default and most: the server's)"
    )
    seed: whole(ge=0, le=2**32 - 1) = Field(0, description="tie-breaking of random choices")
    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={
            "examples": [
                {
                    "grid": {"rows": ["...", "#.#"]},
                    "agents": [
                        {"start": [0, 0], "goal": [0, 2]},
                        {"start": [0, 2], "goal": [0, 0]},
                    ],
                }
            ]
        },
    )


class MapfResponse(BaseModel):
    """A plan: ``paths[i][t]`` is agent ``i``'s ``[row, col]`` at tick ``t`` (it stays on
    its goal after its path ends); costs count ticks until an agent is home for good."""

    solved: bool
    paths: list[list[list[int]]]
    sum_of_costs: int | None
    makespan: int | None
    lower_bound: int = Field(description="sum of the agents' own shortest distances")
    gap: float | None = Field(description="sum_of_costs / lower_bound - 1")
    costs: list[int]
    solver: MapfSolver
    time: float = Field(description="seconds the solver took, distance fields included")
    optimal: bool
    nodes: int
    reason: str | None = None


class ScenarioInfo(BaseModel):
    """A stored MovingAI scenario: the map file and size its lines name, and its agents."""

    name: str
    map: str = Field(description="the map file its lines name, e.g. random-32-32-20.map")
    height: int
    width: int
    agents: int = Field(description="its lines: a k-agent instance is the first k")
    updated: float = Field(description="unix time of the last save [s]")
