"""Field sessions (``/api/sessions``): create, change, paint, run, the robot and movers, and
what they answer."""

from __future__ import annotations

from typing import Any, Literal

from neurofield.server.constants import DEFAULT_MAX_STEP_TICKS
from neurofield.server.schemas.arm import ArmOut
from neurofield.server.schemas.car import CarOut
from neurofield.server.schemas.common import (
    EXAMPLE_ROWS,
    Cell,
    CostLayer,
    CostPacked,
    Goal,
    Grid,
    MapName,
    Metres,
    ParamsOut,
    Periodic,
    SessionParams,
    WorldPoint,
    _Body,
    whole,
)
from neurofield.server.schemas.fleet import FleetOut
from neurofield.server.schemas.health import InhibitionBound
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr
from pydantic.json_schema import SkipJsonSchema


class SessionCreate(_Body):
    """A new session on ``grid`` or on the library map ``map`` (exactly one of them).

    Start, goal(s) and cost layer default to the library map's when ``map`` is given.
    """

    grid: Grid | None = None
    map: MapName | None = Field(None, description="name of a library map to copy")
    start: Cell | None = None
    goal: Goal | None = None
    start_xy: WorldPoint | None = Field(None, description="the start in metres (needs a frame)")
    goal_xy: WorldPoint | None = Field(None, description="the goal in metres (needs a frame)")
    resolution: float | None = Field(
        None,
        gt=0,
        le=1e6,
        allow_inf_nan=False,
        description="[m/cell] a 2-D grid's world frame (default: a stored ROS map's, else "
        "none: cells)",
    )
    origin: list[Metres] | None = Field(
        None, min_length=2, max_length=3, description="[m] the grid's lower-left corner"
    )
    cost: CostLayer | None = Field(None, description="per-cell costs (default: none, all 1)")
    periodic: Periodic | None = Field(
        None,
        description="wrap-around axes (default: none, or what the library map's meta says)",
    )
    params: SessionParams | None = None
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"grid": {"rows": EXAMPLE_ROWS}, "start": [0, 0], "goal": [3, 3]},
                {"map": "paper-demo"},
            ],
            # exactly one of `grid` and `map`
            "oneOf": [
                {"required": ["grid"], "not": {"required": ["map"]}},
                {"required": ["map"], "not": {"required": ["grid"]}},
            ],
        },
    )


class SessionPatch(_Body):
    """Change a session; every present key is applied (null clears start/goal/cost).

    Any change restarts the wave at tick 0 and sends a ``reset`` event to every viewer.
    """

    grid: Grid | SkipJsonSchema[None] = None  # (a null grid is refused: not in the schema)
    map: MapName | None = Field(
        None,
        description="a library map in place of the grid: its grid, start, goal(s), cost "
        "layer, wrapped axes, world frame and unknown cells (keys given beside it win)",
    )
    start: Cell | None = None
    goal: Goal | None = None
    start_xy: WorldPoint | None = Field(None, description="the start in metres (its frame)")
    goal_xy: WorldPoint | None = Field(None, description="the goal in metres (its frame)")
    cost: CostLayer | None = Field(
        None,
        description="per-cell costs; null clears them (a new grid of another shape "
        "clears them too)",
    )
    periodic: Periodic | None = None
    params: SessionParams | None = None
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {"goal": [3, 0]},
                {"params": {"noise": {"sta_bits": 3, "seed": 1}}},
                {"periodic": [False, True]},
            ]
        },
    )


class PaintRequest(_Body):
    """Paint cells as obstacles (``obstacle: true``) or free space, or give them a traversal
    ``cost`` (walls stay walls; ``cost: 1`` is plain ground); restarts the wave."""

    cells: list[Cell] = Field(max_length=1_000_000)
    obstacle: bool = True
    cost: float | None = Field(
        None,
        ge=1,
        le=1e6,
        allow_inf_nan=False,
        description="paint this cost into the session's cost layer instead of obstacles",
    )
    _cells: Any = PrivateAttr(None)  # the cells, when server.bodies parsed them

    def cell_array(self):
        """The cells as parsed: an int64 (k, 2) array from server.bodies, else the list."""
        return self.cells if self._cells is None else self._cells

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"cells": [[1, 1], [2, 1]], "obstacle": True}]},
    )


class InflateRequest(_Body):
    """Turn the session's obstacles into its cost layer with nav2's inflation layer and
    its parameters (``core.maps.inflate`` at the session's resolution, 1 m a cell when it
    has no world frame, then ``core.maps.traversal_cost``): a cell d metres from the
    nearest obstacle costs ``round(1 + factor * 252 * exp(-cost_scaling_factor * (d -
    inscribed_radius)))`` up to ``inflation_radius``; cells inside the inscribed radius
    are blocked (except the start's shortest ways out).  An inflation that would change
    no cell is a 422 saying why."""

    inflation_radius: float = Field(
        ge=0, le=1e6, allow_inf_nan=False, description="[m] how far the cost spreads"
    )
    inscribed_radius: float = Field(
        0.0, ge=0, le=1e6, allow_inf_nan=False, description="[m] the robot's inscribed radius"
    )
    cost_scaling_factor: float = Field(
        1.0, ge=0, le=1e3, allow_inf_nan=False, description="[1/m] decay rate"
    )
    factor: float = Field(
        0.05, ge=0, le=10, allow_inf_nan=False, description="traversal cost per costmap unit"
    )
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"inflation_radius": 4}]}
    )


class StepRequest(_Body):
    ticks: whole(ge=1, le=DEFAULT_MAX_STEP_TICKS) = Field(
        1,
        description="ticks to advance (NEUROFIELD_MAX_STEP_TICKS may lower the limit)",
    )
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"ticks": 5}]})


class PlayRequest(_Body):
    """Start the session's ticker: ``fps`` ticks a second for every viewer."""

    fps: float = Field(30.0, ge=1, le=120, allow_inf_nan=False)
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"fps": 60}]})


class RobotRequest(_Body):
    """Drive the session's robot: ``walk`` at ``speed`` cells a second (from the start if
    it was never placed; the field ticks while it walks, even paused), ``stop``, or
    ``place`` it on ``cell`` (or ``cell_xy`` in metres)."""

    action: Literal["walk", "stop", "place"]
    speed: float | None = Field(None, gt=0, le=120, allow_inf_nan=False)
    cell: Cell | None = None
    cell_xy: WorldPoint | None = Field(
        None, description="place: the cell in metres, in the session's world frame (or cell)"
    )
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"action": "walk", "speed": 5}, {"action": "place", "cell": [3, 4]}]
        },
    )


class MoverIn(_Body):
    """A rectangle (two corner cells, inclusive) moving ``velocity`` cells a move."""

    cells: list[Cell] = Field(min_length=2, max_length=2)
    velocity: list[whole(ge=-100, le=100)] = Field(
        default_factory=lambda: [0, 0], min_length=2, max_length=2
    )


class MoversRequest(_Body):
    """Replace the session's moving obstacles; they move every ``period`` ticks while the
    field ticks, bouncing off the grid's edges, the robot and the goals."""

    movers: list[MoverIn] = Field(max_length=64)
    period: whole(ge=1, le=1000) = Field(4, description="ticks between two moves")
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"movers": [{"cells": [[2, 3], [4, 5]], "velocity": [0, 1]}], "period": 4}]
        },
    )


class MoverOut(BaseModel):
    cells: list[list[int]] = Field(description="two corners [[r0, c0], [r1, c1]], inclusive")
    velocity: list[int]


class RobotOut(BaseModel):
    """The session's robot (null until placed or walked)."""

    cell: list[int]
    state: Literal["idle", "walking", "reached", "stopped", "blocked"]
    steps: int = Field(description="cells walked")
    replans: int = Field(description="edits of the map or goal it followed while walking")
    cost: float = Field(description="cost walked (1 a step, times the cost layer's cell)")
    speed: float = Field(description="cells a second")


class RunRequest(_Body):
    max_ticks: whole(ge=1, le=DEFAULT_MAX_STEP_TICKS) | None = Field(
        None,
        description="give up after this many ticks (default: once the start provably cannot "
        "fire); DELETE or reset stop a run",
    )
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"max_ticks": 1000}]})


class PathRequest(_Body):
    include_lta: bool = False
    check: bool = Field(
        False,
        description="add exact_cost (the exact distance from the start) and say in "
        "engine_reason whether the path's cost equals it",
    )
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"include_lta": False}]}
    )


class RandomRequest(_Body):
    """Replace the session's grid with seeded random obstacles (``core.random_map``).

    The start and goal cells stay free; ``height``/``width`` resize the grid (default: the
    current size). Restarts the wave (``reset`` event with reason ``grid``).
    """

    density: float = Field(ge=0, le=0.95, allow_inf_nan=False, description="obstacle fraction")
    seed: whole(ge=0, le=10**18) | None = None  # (a round decimal: see common.NoiseParams)
    height: whole(ge=1, le=65535) | None = None
    width: whole(ge=1, le=65535) | None = None
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"density": 0.2, "seed": 3}]}
    )


class DemoRequest(_Body):
    """Load the paper's demo setup (``core.paper_setup``): 100x100, goal (70, 10)."""

    seed: whole(ge=0, le=2**32 - 1) = 0
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"seed": 0}]})


class SessionSummary(BaseModel):
    """A session without its grid (lists and ``reset`` events use this)."""

    id: str
    shape: list[int] = Field(description="[height, width] or, in 3-D, [depth, height, width]")
    height: int = Field(description="the last two axes: height x width")
    width: int
    periodic: list[bool] = Field(description="per axis: it wraps around")
    start: list[int] | None
    goal: list[int] | None = Field(description="the first goal (null: none)")
    goals: list[list[int]] = Field(
        default_factory=list, description="every goal (the robot goes to the cheapest)"
    )
    has_cost: bool = Field(False, description="the session has a cost layer (see cost)")
    params: ParamsOut
    tick: int
    active_count: int = Field(description="active neurons at this tick")
    start_active: bool = Field(description="the start neuron is active at this tick")
    reached_tick: int | None = Field(description="tick the start neuron first fired")
    playing: bool
    fps: float
    viewers: int = Field(description="websocket viewers attached")
    warnings: list[str] = Field(
        description="the field's warnings, e.g. inhibition below the period-2 bound"
    )
    arm: ArmOut | None = Field(None, description="an arm session's arm (its grid is the C-space)")
    settled: bool = Field(
        True, description="the field is right for its map (false while it follows an edit)"
    )
    robot: RobotOut | None = Field(None, description="the session's robot")
    movers: list[MoverOut] = Field(default_factory=list, description="moving obstacles")
    fleet: FleetOut | None = Field(None, description="the session's fleet (PUT .../fleet)")
    car: CarOut | None = Field(None, description="the session's car (PUT .../car)")
    inhibition_bound: InhibitionBound | None = Field(
        None, description="the period-2 bound on A for this session's ndim and disturbance"
    )
    inhibition_range: dict[str, float] | None = Field(
        None, description="the inhibition slider for this session's ndim: min, max, step"
    )
    resolution: float | None = Field(
        None, description="[m/cell] the world frame of a 2-D session (null: cells only)"
    )
    origin: list[float] | None = Field(None, description="[m] the grid's lower-left corner")


class UnknownPacked(BaseModel):
    """The cells an imported map left unknown, packed like a grid (bit 1 = unknown)."""

    shape: list[int]
    packed: str = Field(description='base64 of np.packbits(unknown.ravel(), bitorder="little")')


class SessionOut(SessionSummary):
    """A session with its grid and its cost layer."""

    grid: Grid
    cost: CostPacked | None = Field(
        None, description="the cost layer as float32 (inf = blocked); null: every cost 1"
    )
    unknown: UnknownPacked | None = Field(
        None,
        description="the cells the imported map left unknown (ROS -1, map_server grey), "
        "free or blocked as the import chose; null: every cell known",
    )


class LtaOut(BaseModel):
    """The LTA as rows of numbers (``?encoding=json``, the default)."""

    tick: int
    height: int
    width: int
    shape: list[int] | None = Field(None, description="3-D sessions: [depth, height, width]")
    lta: list[list[float]] | list[list[list[float]]] = Field(
        description="long-term activity, row by row (3-D: slice by slice)"
    )


class LtaPacked(BaseModel):
    """The LTA packed (``?encoding=base64``): 4 bytes a cell instead of ~10 characters."""

    tick: int
    height: int
    width: int
    shape: list[int] | None = Field(None, description="3-D sessions: [depth, height, width]")
    encoding: Literal["base64"]
    dtype: Literal["<f4"] = Field(description="little-endian float32")
    lta: str = Field(
        description="base64 of the LTA, row-major: cell (r, c) at r * width + c (3-D: C order)"
    )
