"""Arms (``core.cspace``; docs/design.md §10.3): ``POST /api/arm/plan`` and arm sessions."""

from __future__ import annotations

from typing import Annotated

from neurofield.server.constants import DEFAULT_PARAMS
from neurofield.server.schemas.common import Engine, MetricPreset, SessionParams, _Body, whole
from pydantic import BaseModel, ConfigDict, Field

Finite = Annotated[float, Field(allow_inf_nan=False, ge=-1e6, le=1e6)]
Circle = Annotated[
    list[Finite],
    Field(
        min_length=3,
        max_length=3,
        description="[x, y, r] in the arm's base frame [m], r >= 0",
        examples=[[1.2, 0.5, 0.3]],
    ),
]
Point = Annotated[list[Finite], Field(min_length=2, max_length=2, description="[x, y] [m]")]
Polygon = Annotated[
    list[Point], Field(min_length=3, max_length=64, description="vertices [[x, y], ...] [m]")
]
JointLimit = Annotated[list[Finite], Field(min_length=2, max_length=2)] | None
Angles = Annotated[
    list[Finite], Field(min_length=1, max_length=16, description="joint angles [rad]")
]
ARM_EXAMPLE = {
    "links": [1.0, 0.8],
    "circles": [[1.2, 0.5, 0.3]],
    "resolution": 180,
    "start": [-0.5, 0.5],
    "goal": [2.0, -0.5],
}


class ArmFields(_Body):
    """An arm and its workspace (every field optional: a PATCH sends any subset)."""

    links: list[Annotated[float, Field(gt=0, le=1e6, allow_inf_nan=False)]] | None = Field(
        None, min_length=1, max_length=16, description="link lengths [m] (> 0), base at (0, 0)"
    )
    circles: list[Circle] | None = Field(None, max_length=100_000)
    polygons: list[Polygon] | None = Field(None, max_length=100_000)
    thickness: float | None = Field(
        None, ge=0, le=1e6, allow_inf_nan=False, description="link diameter [m] (0: segments)"
    )
    joint_limits: list[JointLimit] | None = Field(
        None, description="per joint [lo, hi] [rad] or null (turns fully); null: none limited"
    )
    resolution: whole(ge=3, le=65535) | None = Field(
        None, description="C-space cells per joint (limit: settings)"
    )


class ArmPlanRequest(_Body):
    """A stateless arm plan: the C-space of ``links`` among the obstacles, then ``plan``."""

    links: list[Annotated[float, Field(gt=0, le=1e6, allow_inf_nan=False)]] = Field(
        min_length=1, max_length=16, description="link lengths [m] (> 0), base at (0, 0)"
    )
    circles: list[Circle] = Field(default_factory=list, max_length=100_000)
    polygons: list[Polygon] = Field(default_factory=list, max_length=100_000)
    thickness: float = Field(0.0, ge=0, le=1e6, allow_inf_nan=False)
    joint_limits: list[JointLimit] | None = None
    resolution: whole(ge=3, le=65535) = Field(description="C-space cells per joint")
    start: Angles
    goal: Angles
    metric: MetricPreset = DEFAULT_PARAMS["metric"]
    corner_cutting: bool = DEFAULT_PARAMS["corner_cutting"]
    engine: Engine = DEFAULT_PARAMS["engine"]
    include_cspace: bool = Field(False, description="add the C-space as a packed grid")
    model_config = ConfigDict(
        extra="forbid", strict=True, json_schema_extra={"examples": [ARM_EXAMPLE]}
    )


class PackedGrid(BaseModel):
    """A grid as bits (docs/design.md §10.2): base64 of
    ``np.packbits(free.ravel(), bitorder="little")``, C order, bit 1 = free."""

    shape: list[int]
    packed: str


class ArmPlanResponse(BaseModel):
    """An arm plan: joint angles, tip points and the C-space cells visited."""

    reached: bool
    path: list[list[float]] = Field(
        description="joint angles [rad] from the start (as given) to the goal (shifted by "
        "whole turns to follow the path), unwrapped: no jump at the seam"
    )
    tip: list[list[float]] = Field(description="[x, y] of the tip at each pose of path [m]")
    cells: list[list[int]] = Field(description="C-space cells visited (the plan's grid path)")
    cost: float | None = Field(description="path cost in cell moves under the metric")
    ticks: int | None
    engine: str
    engine_reason: str
    reason: str | None
    warnings: list[str] = Field(default_factory=list)
    resolution: int
    periodic: list[bool] = Field(description="per joint: the axis wraps (no limits)")
    origins: list[float] = Field(description="where each axis starts [rad]")
    cspace: PackedGrid | None = Field(None, description="only with include_cspace")


ArmResolution = Annotated[whole(ge=3, le=65535), Field(description="C-space cells per joint")]
SessionLinks = Annotated[
    list[Annotated[float, Field(gt=0, le=1e6, allow_inf_nan=False)]],
    Field(
        min_length=2,
        max_length=2,
        description="2 link lengths [m] (> 0), base at (0, 0): a session's C-space is a sheet",
    ),
]


class ArmSessionCreate(ArmFields):
    """A new arm session: 2 links, its field runs on the C-space torus."""

    links: SessionLinks
    resolution: ArmResolution
    start: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    goal: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    params: SessionParams | None = None
    model_config = ConfigDict(
        extra="forbid", strict=True, json_schema_extra={"examples": [ARM_EXAMPLE]}
    )


class ArmSessionPatch(ArmFields):
    """Change an arm session's arm, obstacles, resolution or poses; the C-space is rebuilt
    and the wave restarts (``reset`` event, reason ``arm``). ``links`` and ``resolution``
    may be left out, not null (an arm has both)."""

    links: SessionLinks = None  # not nullable; the default only marks it as optional
    resolution: ArmResolution = None
    start: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    goal: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={"examples": [{"circles": [[0.9, 0.9, 0.25]]}, {"goal": [2.0, 0.3]}]},
    )


class ArmOut(BaseModel):
    """An arm session's arm: its workspace and poses (``free``: the pose's cell is free)."""

    links: list[float]
    resolution: int
    circles: list[list[float]]
    polygons: list[list[list[float]]]
    thickness: float
    joint_limits: list[list[float] | None] | None
    start: list[float] | None = Field(description="start pose [rad]")
    goal: list[float] | None = Field(description="goal pose [rad]")
    start_free: bool = Field(description="the start pose's cell is free (else no start cell)")
    goal_free: bool = Field(description="the goal pose's cell is free (else no goal cell)")
    periodic: list[bool]
    origins: list[float]
