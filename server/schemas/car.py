"""Request and response bodies of ``POST /api/car/plan`` (pydantic only: a leaf module).

Poses are metres and radians in the map's frame (ROS map_server's: cell ``(row, col)`` has
its centre at ``x = ox + (col + 0.5) * resolution``, ``y = oy + (H - row - 0.5) *
resolution``, row 0 at the top; ``theta`` counter-clockwise from ``+x``).
"""

from __future__ import annotations

from typing import Annotated, Literal

from neurofield.server.schemas.common import CostLayer, OnMap, _Body, whole
from pydantic import BaseModel, ConfigDict, Field

Metres = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
CAR_ENGINES = ("auto", "exact", "astar", "field", "hybrid")


class Pose(_Body):
    """A pose: ``x``, ``y`` [m] and ``theta`` [rad, counter-clockwise from +x]."""

    x: Metres
    y: Metres
    theta: Metres = 0.0


#: The most vertices of a footprint polygon (``core.vehicle``'s ``MAX_VERTICES``).
MAX_VERTICES = 64
#: The most lattice states ``include_field`` sends (4 bytes each, as base64).
MAX_FIELD_STATES = 3_000_000

Vertex = Annotated[
    list[Annotated[float, Field(ge=-1e6, le=1e6, allow_inf_nan=False)]],
    Field(min_length=2, max_length=2, description="[x, y] in the vehicle's frame [m]"),
]


class CarVehicle(_Body):
    """The car: a ``length`` x ``width`` rectangle centred on its pose [m] or a polygon
    ``footprint``, its minimum turning radius [m], and whether it may reverse."""

    length: Positive | None = Field(None, description="the rectangle's length [m]")
    width: Positive | None = Field(None, description="the rectangle's width [m]")
    footprint: list[Vertex] | None = Field(
        None,
        min_length=3,
        max_length=MAX_VERTICES,
        description="instead of length and width: a simple polygon (convex or not) in the "
        "vehicle's frame, x along the heading, y to its left, the pose at [0, 0]",
        examples=[[[-0.25, -0.15], [0.2, -0.15], [0.3, 0.0], [0.2, 0.15], [-0.25, 0.15]]],
    )
    turning_radius: Positive
    reverse: bool = False
    headings: whole(ge=8, le=360, multiple_of=4) = Field(
        72, description="heading bins, a multiple of 4"
    )
    reverse_penalty: float = Field(1.0, ge=1.0, le=100.0, allow_inf_nan=False)
    direction_change_penalty: float = Field(0.0, ge=0.0, le=1e6, allow_inf_nan=False)


def _weight_field():
    return Field(
        None,
        ge=1.0,
        le=100.0,
        allow_inf_nan=False,
        description='engine "hybrid" only: A* keys g + weight * h, so the cost is at most '
        "weight times the lattice optimum (default 2)",
    )


def _analytic_field():
    return Field(
        None,
        description='engine "hybrid" only: shoot obstacle-free Dubins / Reeds-Shepp curves to '
        "the goal pose now and then, ending the path with the first free one the bound allows "
        "(default true)",
    )


class CarPlanRequest(OnMap):
    """Plan a car from ``start`` to ``goal`` on ``grid`` (or the stored map ``map``)."""

    resolution: Positive | None = Field(
        None, description="metres per cell; default: the stored map's own (ROS maps)"
    )
    origin: list[Metres] | None = Field(
        None,
        min_length=2,
        max_length=3,
        description="[x, y] (or [x, y, 0]) of the grid's lower-left corner [m]; default the "
        "stored map's own, else [0, 0]",
    )
    cost: CostLayer | None = Field(
        None,
        description="per-cell costs of the grid's shape, every value >= 1 (null or inf = "
        "blocked), at most 1000000: nested lists or packed {shape, dtype, data}; a move costs "
        "its centre's arc length weighted by the costs of the cells it passes; default: the "
        "stored map's cost layer, else none (a move costs its arc length)",
    )
    vehicle: CarVehicle
    start: Pose
    goal: Pose
    engine: Literal[CAR_ENGINES] = "auto"
    heuristic_weight: float | None = _weight_field()
    analytic_expansion: bool | None = _analytic_field()
    position_tolerance: float = Field(0.0, ge=0.0, le=1e6, allow_inf_nan=False)
    heading_tolerance: float = Field(0.0, ge=0.0, le=7.0, allow_inf_nan=False)
    nav_path: bool = Field(False, description="add the path as a ROS nav_msgs/Path (JSON)")
    include_field: bool = Field(
        False,
        description="add the lattice's field: the cost to the goal [m] of every state (row, "
        "col, heading bin) as base64 of little-endian float32 in C order, inf where the goal "
        f"cannot be reached (the LTA after n ticks is max(0, n - D)); at most "
        f"{MAX_FIELD_STATES} states (413)",
    )
    frame_id: str = Field("map", max_length=256)

    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={
            "examples": [
                {
                    "grid": {"rows": ["." * 40] * 30},
                    "resolution": 0.05,
                    "vehicle": {"length": 0.5, "width": 0.3, "turning_radius": 1.0},
                    "start": {"x": 0.4, "y": 0.4, "theta": 0.0},
                    "goal": {"x": 1.6, "y": 1.1, "theta": 1.5708},
                }
            ]
        },
    )


class Snap(BaseModel):
    """Where a pose snapped to on the lattice."""

    pose: list[float]
    state: list[int] = Field(description="[row, col, heading bin]")
    snapped: list[float] = Field(description="the state's pose [x, y, theta]")
    offset: float = Field(description="distance from the pose to the state's centre [m]")
    heading_offset: float = Field(description="|theta - the bin's heading| [rad]")


class Move(BaseModel):
    start: int
    end: int
    dx: int
    dy: int
    word: str
    reverse: bool
    length: float
    analytic: bool = Field(
        False,
        description="a segment of the obstacle-free curve the hybrid engine ended with "
        "(start / end: the heading bins nearest its ends; dx / dy: the cells between them)",
    )


class CarPathOut(BaseModel):
    """A plan on the heading lattice (docs/design.md §11.3): ``poses`` densely sampled from the
    start's lattice state to the goal's, ``reverse`` per pose."""

    reached: bool
    cost: float | None = Field(
        description="metres (weighted by the cell costs with a cost layer) plus penalties; "
        "null when not reached"
    )
    length: float
    poses: list[list[float]]
    reverse: list[bool]
    states: list[list[int]]
    primitives: list[Move]
    cusps: int
    engine: str
    expansions: int
    ticks: int | None
    start: Snap
    goal: Snap
    reason: str | None
    warnings: list[str]
    optimal: bool = Field(
        True, description="the cost is the lattice optimum (every engine but hybrid)"
    )
    weight: float = Field(1.0, description="the cost is at most weight times the lattice optimum")
    analytic_tries: int = Field(0, description="hybrid: obstacle-free curves to the goal tried")


class CarPlanResponse(CarPathOut):
    """A plan on the heading lattice (docs/design.md §11.3): ``poses`` densely sampled from the
    start's lattice state to the goal's, ``reverse`` per pose."""

    resolution: float
    origin: list[float]
    time: float = Field(
        description="seconds the plan took: the lattice (unless cached for this map and "
        "vehicle) and the search, not the field of include_field"
    )
    nav_path: dict | None = Field(
        None,
        description="with nav_path: a nav_msgs/Path as JSON (header.frame_id, poses[i].pose"
        " .position and .orientation as a quaternion about z)",
    )
    field: str | None = Field(
        None,
        description="with include_field: base64 of float32 (H, W, headings), little-endian, "
        "C order: the cost to the goal [m] per state, inf unreachable or blocked",
    )
    field_shape: list[int] | None = Field(None, description="with include_field: [H, W, headings]")
    field_encoding: Literal["base64"] | None = None
    field_dtype: Literal["<f4"] | None = None


CAR_STATES = ("planning", "driving", "reached", "blocked")


class CarPut(_Body):
    """A car on a session: the vehicle, its start and goal poses [m, m, rad] in the
    session's world frame, and how it plans (as ``POST /api/car/plan``'s)."""

    vehicle: CarVehicle
    start: Pose
    goal: Pose
    engine: Literal[CAR_ENGINES] = "auto"
    heuristic_weight: float | None = _weight_field()
    analytic_expansion: bool | None = _analytic_field()
    position_tolerance: float = Field(0.0, ge=0.0, le=1e6, allow_inf_nan=False)
    heading_tolerance: float = Field(0.0, ge=0.0, le=7.0, allow_inf_nan=False)
    resolution: Positive | None = Field(
        None,
        description="metres per cell, for a session without a world frame (one with a "
        "frame plans in its own)",
    )
    origin: list[Metres] | None = Field(
        None,
        min_length=2,
        max_length=2,
        description="with resolution: [x, y] of the grid's lower-left corner [m], default [0, 0]",
    )

    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={
            "examples": [
                {
                    "vehicle": {"length": 0.5, "width": 0.3, "turning_radius": 1.0},
                    "start": {"x": 0.4, "y": 0.4, "theta": 0.0},
                    "goal": {"x": 1.6, "y": 1.1, "theta": 1.5708},
                    "resolution": 0.05,
                }
            ]
        },
    )


class CarOut(BaseModel):
    """A session's car: where it is, what it drives and the plan it walks."""

    state: Literal[CAR_STATES] = Field(
        description="planning: a (re)plan is under way; driving: it walks its path a pose a "
        "tick while the session plays; reached: at the path's end; blocked: no path (reason "
        "says why), it replans on the next edit"
    )
    reason: str | None = Field(description="why it is blocked")
    pose: list[float] = Field(description="[x, y, theta] [m, m, rad] now")
    reverse: bool = Field(description="it drives backwards at this pose")
    index: int = Field(description="the pose's index in path.poses")
    steps: int = Field(description="ticks driven in all")
    replans: int = Field(description="edits of the map it replanned for")
    vehicle: CarVehicle
    start: Pose = Field(description="where it was put")
    goal: Pose
    engine: Literal[CAR_ENGINES]
    heuristic_weight: float | None = Field(description='engine "hybrid": as put (null: 2)')
    analytic_expansion: bool | None = Field(description='engine "hybrid": as put (null: true)')
    position_tolerance: float
    heading_tolerance: float
    resolution: float
    origin: list[float]
    states: int = Field(description="lattice states of its configuration space")
    plan_time: float = Field(description="seconds the last (re)plan took, the C-space included")
    path: CarPathOut | None = Field(
        description="the current plan, from the lattice state it was made at (null: blocked)"
    )


class CarSceneOut(BaseModel):
    """A configuration-space scene the server opened (``POST /api/car/scene``)."""

    id: str = Field(description="the scene's id (DELETE /api/car/scene/{id} stops it)")
    url: str = Field(
        description="the viser page of the scene, on 127.0.0.1 (a browser on the server's machine)"
    )
    port: int
    reached: bool = Field(description="the plan reached the goal (else: voxels, no path)")
    reason: str | None
    voxels: int = Field(description="voxels drawn (the blocked states' surface)")
    factor: int = Field(description="states per voxel side (1: every state)")
    poses: int = Field(description="poses of the path the car drives along (0: no path)")
    open: int = Field(description="scenes open now")
    limit: int = Field(description="the most scenes open at once (car_scenes)")
    closed: list[str] = Field(description="ids of the oldest scenes stopped to stay at limit")
