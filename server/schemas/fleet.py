"""A session's fleet: ``PUT /api/sessions/{id}/fleet`` and the summary's ``fleet``
(pydantic only)."""

from __future__ import annotations

from typing import Literal

from neurofield.server.schemas.common import whole
from neurofield.server.schemas.mapf import MapfAgent, MapfSolver
from pydantic import BaseModel, ConfigDict, Field

#: ``server.sessions._fleet.MAX_FLEET_AGENTS`` (tests/server/test_fleet_live.py checks).
MAX_FLEET_AGENTS = 1024


class FleetPut(BaseModel):
    """Agents with a start and a goal each (``agents``), or the first ``agents_count`` of a
    stored scenario (``scenario``), planned together on the session's grid."""

    agents: list[MapfAgent] | None = Field(None, min_length=1, max_length=MAX_FLEET_AGENTS)
    scenario: str | None = Field(
        None,
        min_length=1,
        max_length=64,
        description="a stored scenario (PUT /api/scenarios/{name}) instead of agents",
    )
    agents_count: whole(ge=1, le=MAX_FLEET_AGENTS) | None = Field(
        None,
        description="with scenario: its first agents_count agents (default: all of them)",
    )
    solver: MapfSolver = Field("lacam", description="as POST /api/mapf's")
    time_limit: float | None = Field(
        None,
        gt=0,
        allow_inf_nan=False,
        description="seconds a (re)plan may take (default 1; at most the server's MAPF limit)",
    )
    seed: whole(ge=0, le=2**32 - 1) = Field(0, description="tie-breaking of random choices")
    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={
            "examples": [
                {
                    "agents": [
                        {"start": [0, 0], "goal": [0, 2]},
                        {"start": [0, 2], "goal": [0, 0]},
                    ]
                }
            ]
        },
    )


class FleetAgentOut(BaseModel):
    start: list[int] = Field(description="where it was put")
    goal: list[int]
    cell: list[int] = Field(description="where it stands now")


class FleetOut(BaseModel):
    """A session's fleet: its agents, where they stand and the plan they walk."""

    state: Literal["walking", "reached", "blocked"] = Field(
        description="blocked: no plan (reason says why); it replans on the next edit"
    )
    agents: list[FleetAgentOut]
    cells: list[list[int]] = Field(description="every agent's cell now, in agent order")
    step: int = Field(description="ticks walked along the current plan")
    steps: int = Field(description="ticks walked in all")
    replans: int = Field(description="edits of the map it replanned for")
    solver: MapfSolver
    time_limit: float
    solved: bool
    sum_of_costs: int | None = Field(description="of the current plan, from where it was made")
    makespan: int | None
    lower_bound: int
    plan_time: float = Field(description="seconds the last (re)plan took")
    reason: str | None = Field(description="why there is no plan")
    paths: list[list[list[int]]] = Field(
        description="the current plan: paths[i][t] is agent i's cell t ticks after it was made"
    )
