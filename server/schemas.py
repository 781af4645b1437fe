"""Every request and response body of the REST API (pydantic models, one module).

Grids travel as ``{"rows": ["..#.", ...]}``: one string per row, ``.`` free, ``#`` or ``@``
obstacle, all rows equally long. Cells travel as ``[row, col]`` with (0, 0) top-left.
Every error response is ``{"detail": "<field>: <problem>"}``.

Request bodies are strict: a number is a JSON number and a flag a JSON boolean (``true``
is not 1, ``1`` is not true), as the websocket commands already were.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

import numpy as np
from neurofield.server.grids import MAX_NDIM
from neurofield.server.library import NAME_PATTERN
from neurofield.server.planning import DEFAULT_NOISE, DEFAULT_PARAMS
from neurofield.server.sessions import DEFAULT_MAX_STEP_TICKS
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Tag,
    field_validator,
    model_serializer,
    model_validator,
)

from neurofield import core, experiments

Cell = Annotated[
    list[Annotated[int, Field(ge=0, le=65535)]],
    Field(
        min_length=1,
        max_length=MAX_NDIM,
        description="one index per axis: [row, col] in 2-D, (0, 0) top-left",
        examples=[[1, 3]],
    ),
]
Bits = Annotated[float, Field(ge=-64, le=64, allow_inf_nan=False)]


def _goal_kind(value: Any) -> str:
    many = isinstance(value, list) and bool(value) and isinstance(value[0], list)
    return "Cells" if many else "Cell"


# One goal cell or several (docs/design.md §10.4: one disturbance each; the robot goes to the
# cheapest). A callable discriminator, so a bad cell reports one branch's error only.
Goal = Annotated[
    Annotated[Cell, Tag("Cell")]
    | Annotated[list[Cell], Field(min_length=1, max_length=4096), Tag("Cells")],
    Discriminator(_goal_kind),
    Field(
        description="a cell, or a list of cells (the robot goes to the cheapest)",
        examples=[[3, 3], [[3, 3], [0, 3]]],
    ),
]
# The choices are core's own lists (a tuple in Literal[...] is its members).
MetricPreset = Literal[core.METRIC_PRESETS]
Engine = Literal[core.ENGINES]
Selection = Literal[core.SELECTIONS]
LtaNoiseModel = Literal[core.LTA_NOISE_MODELS]
MapName = Annotated[str, Field(pattern=NAME_PATTERN, examples=["warehouse-1"])]

EXAMPLE_ROWS = ["....", ".##.", "....", "...."]
ROW_PATTERN = "^[.#@]+$"  # documented here, enforced by server.grids (with a better message)
MAX_META_BYTES = 64 * 1024
MAX_META_DEPTH = 16


def json_depth(value) -> int:
    """How deeply lists and objects nest in a JSON value (0 for a scalar), without recursion."""
    deepest, stack = 0, [(value, 0)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict | list):
            depth += 1
            deepest = max(deepest, depth)
            stack.extend((v, depth) for v in (item.values() if isinstance(item, dict) else item))
    return deepest


class ErrorResponse(BaseModel):
    """Body of every 4xx response: ``{"detail": "<field>: <problem>"}``."""

    detail: str


class _Body(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class Grid(_Body):
    """A grid as text rows (2-D: ``.`` free, ``#`` or ``@`` obstacle, all rows equally
    long), or packed (any ndim, docs/design.md §10.2): ``shape`` and ``packed``, the base64 of
    ``np.packbits(free.ravel(), bitorder="little")``, C order, bit 1 = free."""

    rows: (
        list[Annotated[str, Field(min_length=1, json_schema_extra={"pattern": ROW_PATTERN})]] | None
    ) = Field(
        None,
        min_length=1,
        description="one string per grid row, top row first, equally long (2-D grids)",
    )
    shape: list[int] | None = Field(
        None,
        min_length=1,
        description="packed grids: the length of every axis (at most NEUROFIELD_MAX_NDIM)",
        examples=[[2, 3, 4]],
    )
    packed: str | None = Field(
        None,
        description='packed grids: base64 of np.packbits(free.ravel(), bitorder="little"), '
        "C order, bit 1 = free; exactly 4 * ceil(ceil(cells / 8) / 3) characters",
    )
    _free: np.ndarray | None = PrivateAttr(None)  # the rows, when server.bodies parsed them

    @model_validator(mode="after")
    def _one_form(self):
        if self.rows is not None:
            if self.shape is not None or self.packed is not None:
                raise ValueError("give either rows or shape and packed, not both")
        elif self.shape is None or self.packed is None:
            missing = "packed" if self.packed is None else "shape"
            if self.shape is None and self.packed is None:
                raise ValueError('expected {"rows": [...]} or {"shape": [...], "packed": "..."}')
            raise ValueError(f"a packed grid needs {missing} too")
        return self

    @model_serializer(mode="wrap")
    def _present_form_only(self, handler):
        # an answer carries one form: rows, or shape and packed
        return {k: v for k, v in handler(self).items() if v is not None}

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"rows": EXAMPLE_ROWS}, {"shape": [2, 2, 2], "packed": "/w=="}],
            "oneOf": [
                {
                    "required": ["rows"],
                    "not": {"anyOf": [{"required": ["shape"]}, {"required": ["packed"]}]},
                },
                {"required": ["shape", "packed"], "not": {"required": ["rows"]}},
            ],
        },
    )


class MetricKernel(_Body):
    """A custom metric: the cost of each of the 8 moves (centre unused, null = forbidden)."""

    kernel: list[
        Annotated[
            list[Annotated[float, Field(allow_inf_nan=False)] | None],
            Field(min_length=3, max_length=3),
        ]
    ] = Field(min_length=3, max_length=3)
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"kernel": [[1.5, 1, 1.5], [1, 0, 1], [1.5, 1, 1.5]]}]},
    )


def _metric_kind(value: Any) -> str:
    return "Kernel" if isinstance(value, dict | MetricKernel) else "Preset"


# A callable discriminator so a bad preset reports only the preset error (and a bad kernel
# only the kernel's), not both branches of the union.
Metric = Annotated[
    Annotated[MetricPreset, Tag("Preset")] | Annotated[MetricKernel, Tag("Kernel")],
    Discriminator(_metric_kind),
]


class Noise(_Body):
    """Noise levels in bits: amplitude 2**(-bits) in LTA units; null = no noise."""

    selection_bits: Bits | None = Field(None, description="controller selection noise")
    lta_bits: Bits | None = Field(None, description="LTA noise")
    lta_model: LtaNoiseModel = Field(
        DEFAULT_NOISE["lta_model"],
        description="where LTA noise enters: every tick U[-a, a] (state) or U[0, a] "
        "(state_positive), or once at readout",
    )
    sta_bits: Bits | None = Field(
        None,
        description="STA (circuit) noise inside Eq. 4, gated: only on neurons carrying a "
        "current, so from 0 bits up the wave is intact by construction",
    )
    seed: int | None = Field(None, ge=0, le=2**63 - 1, description="seed of every noise source")
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"selection_bits": 2, "lta_bits": None, "seed": 7}]},
    )


class CostPacked(_Body):
    """A cost layer as bytes (docs/design.md §10.2): ``shape`` (the grid's), ``dtype`` and ``data``,
    the base64 of the little-endian values in C order (``inf`` = blocked in float dtypes)."""

    shape: list[int] = Field(min_length=1, description="the grid's shape")
    dtype: Literal["uint8", "uint16", "float32", "float64"]
    data: str = Field(description="base64 of the values, little-endian, C order")
    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={"examples": [{"shape": [1, 3], "dtype": "uint8", "data": "AQIJ"}]},
    )


def _cost_kind(value: Any) -> str:
    return "Packed" if isinstance(value, dict | CostPacked) else "Nested"


# Per-cell costs (docs/design.md §10.4): a move into m costs base(move) * cost[m]; values >= 1,
# checked (and named) by server.costs.
CostLayer = Annotated[
    Annotated[list[Any], Tag("Nested")] | Annotated[CostPacked, Tag("Packed")],
    Discriminator(_cost_kind),
    Field(
        description="per-cell costs of the grid's shape, every value >= 1: nested lists "
        "(one level per axis, null = blocked) or packed {shape, dtype, data}; a move into "
        "cell m costs the metric's move cost times cost[m]",
        examples=[[[1, 1, 5, 1], [1, 1, 5, 1], [1, 1, 1, 1], [1, 1, 1, 1]]],
    ),
]


class PlanOptions(_Body):
    metric: Metric = Field(DEFAULT_PARAMS["metric"], description='preset name or {"kernel": 3x3}')
    corner_cutting: bool = Field(
        DEFAULT_PARAMS["corner_cutting"], description="diagonal moves past obstacle corners"
    )
    engine: Engine = DEFAULT_PARAMS["engine"]
    selection: Selection = DEFAULT_PARAMS["selection"]
    noise: Noise = Field(default_factory=Noise)
    replan: bool = Field(
        DEFAULT_PARAMS["replan"], description="re-run the field where the robot stopped early"
    )
    max_replans: int = Field(DEFAULT_PARAMS["max_replans"], ge=0, le=1000)
    goal_tolerance: float | None = Field(
        DEFAULT_PARAMS["goal_tolerance"],
        ge=0,
        le=1e6,
        allow_inf_nan=False,
        description="the walk ends (reached) within this Euclidean distance [cells] of a "
        "goal; null = on the goal",
    )
    nearest_reachable: bool = Field(
        DEFAULT_PARAMS["nearest_reachable"],
        description="an unreachable goal becomes a walk to the reachable cell nearest to "
        "it (reached false, reason says so)",
    )


Periodic = Annotated[
    bool | list[bool],
    Field(description="wrap-around axes: true (all), false (none) or one flag per axis"),
]


class PlanRequest(PlanOptions):
    """A stateless planning request on a grid of any ndim (``start``/``goal``: one index
    per axis)."""

    grid: Grid
    start: Cell
    goal: Goal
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
    model_config = ConfigDict(extra="allow")


MAX_STARTS = 4096


class PlanManyRequest(PlanOptions):
    """Many robots, one goal: a path from each of ``starts`` on one grid with one wave
    (``core.plan_many``: the engine runs once, every robot climbs the same LTA)."""

    grid: Grid
    starts: list[Cell] = Field(
        min_length=1, max_length=MAX_STARTS, description="one cell per robot"
    )
    goal: Goal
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


class SessionParams(PlanOptions):
    """Parameters of a session's field and planner (PATCH may send any subset)."""

    inhibition: float = Field(
        DEFAULT_PARAMS["inhibition"],
        gt=0,
        le=1e6,
        allow_inf_nan=False,
        description="A in Eq. 4 (the period-2 bound is 3^N - 1 + 2y: 10 for y = 1)",
    )
    disturbance: float = Field(
        DEFAULT_PARAMS["disturbance"],
        gt=0,
        le=1,
        allow_inf_nan=False,
        description="y at the goal neuron, in (0, 1]",
    )
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"metric": "chebyshev", "inhibition": 18.0}]},
    )


class SessionCreate(_Body):
    """A new session on ``grid`` or on the library map ``map`` (exactly one of them).

    Start, goal(s) and cost layer default to the library map's when ``map`` is given.
    """

    grid: Grid | None = None
    map: MapName | None = Field(None, description="name of a library map to copy")
    start: Cell | None = None
    goal: Goal | None = None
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

    grid: Grid | None = None
    start: Cell | None = None
    goal: Goal | None = None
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
    _cells: np.ndarray | None = PrivateAttr(None)  # the cells, when server.bodies parsed them

    def cell_array(self):
        """The cells as parsed: an int64 (k, 2) array from server.bodies, else the list."""
        return self.cells if self._cells is None else self._cells

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"cells": [[1, 1], [2, 1]], "obstacle": True}]},
    )


class InflateRequest(_Body):
    """Turn the session's obstacles into its cost layer with nav2's inflation layer
    (``core.maps.inflate`` on a grid of 1 m cells, then ``core.maps.traversal_cost``): a
    cell d cells from the nearest obstacle costs ``round(1 + factor * 252 *
    exp(-cost_scaling_factor * (d - inscribed_radius)))`` up to ``inflation_radius``; cells
    inside the inscribed radius are blocked (except the start's shortest ways out)."""

    inflation_radius: float = Field(ge=0, le=4096, allow_inf_nan=False, description="[cells]")
    inscribed_radius: float = Field(
        0.0, ge=0, le=4096, allow_inf_nan=False, description="the robot's radius [cells]"
    )
    cost_scaling_factor: float = Field(
        1.0, ge=0, le=1e3, allow_inf_nan=False, description="decay rate [1/cell]"
    )
    factor: float = Field(
        0.05, ge=0, le=10, allow_inf_nan=False, description="traversal cost per costmap unit"
    )
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"inflation_radius": 4}]}
    )


class StepRequest(_Body):
    ticks: int = Field(
        1,
        ge=1,
        le=DEFAULT_MAX_STEP_TICKS,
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
    ``place`` it on ``cell``."""

    action: Literal["walk", "stop", "place"]
    speed: float | None = Field(None, gt=0, le=120, allow_inf_nan=False)
    cell: Cell | None = None
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [{"action": "walk", "speed": 5}, {"action": "place", "cell": [3, 4]}]
        },
    )


class MoverIn(_Body):
    """A rectangle (two corner cells, inclusive) moving ``velocity`` cells a move."""

    cells: list[Cell] = Field(min_length=2, max_length=2)
    velocity: list[Annotated[int, Field(ge=-100, le=100)]] = Field(
        default_factory=lambda: [0, 0], min_length=2, max_length=2
    )


class MoversRequest(_Body):
    """Replace the session's moving obstacles; they move every ``period`` ticks while the
    field ticks, bouncing off the grid's edges, the robot and the goals."""

    movers: list[MoverIn] = Field(max_length=64)
    period: int = Field(4, ge=1, le=1000, description="ticks between two moves")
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
    max_ticks: int | None = Field(
        None,
        ge=1,
        le=DEFAULT_MAX_STEP_TICKS,
        description="give up after this many ticks (default: once the start provably cannot "
        "fire); DELETE or reset stop a run",
    )
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"max_ticks": 1000}]})


class PathRequest(_Body):
    include_lta: bool = False
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"include_lta": False}]}
    )


class RandomRequest(_Body):
    """Replace the session's grid with seeded random obstacles (``core.random_map``).

    The start and goal cells stay free; ``height``/``width`` resize the grid (default: the
    current size). Restarts the wave (``reset`` event with reason ``grid``).
    """

    density: float = Field(ge=0, le=0.95, allow_inf_nan=False, description="obstacle fraction")
    seed: int | None = Field(None, ge=0, le=2**63 - 1)
    height: int | None = Field(None, ge=1, le=65535)
    width: int | None = Field(None, ge=1, le=65535)
    model_config = ConfigDict(
        extra="forbid", json_schema_extra={"examples": [{"density": 0.2, "seed": 3}]}
    )


class DemoRequest(_Body):
    """Load the paper's demo setup (``core.paper_setup``): 100x100, goal (70, 10)."""

    seed: int = Field(0, ge=0, le=2**32 - 1)
    model_config = ConfigDict(extra="forbid", json_schema_extra={"examples": [{"seed": 0}]})


class NoiseOut(BaseModel):
    selection_bits: float | None
    lta_bits: float | None
    lta_model: str
    sta_bits: float | None
    seed: int | None


class ParamsOut(BaseModel):
    metric: str | dict[str, Any]
    corner_cutting: bool
    inhibition: float
    disturbance: float
    engine: str
    selection: str
    noise: NoiseOut
    replan: bool
    max_replans: int
    goal_tolerance: float | None = None
    nearest_reachable: bool = False


# -- arms (core.cspace; docs/design.md §10.3) ----------------------------------------------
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
    resolution: int | None = Field(
        None, ge=1, le=65535, description="C-space cells per joint (limit: settings)"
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
    resolution: int = Field(ge=1, le=65535, description="C-space cells per joint")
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


class ArmSessionCreate(ArmFields):
    """A new arm session: 2 links, its field runs on the C-space torus."""

    start: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    goal: list[Finite] | None = Field(None, min_length=2, max_length=2, description="[rad]")
    params: SessionParams | None = None
    model_config = ConfigDict(
        extra="forbid", strict=True, json_schema_extra={"examples": [ARM_EXAMPLE]}
    )


class ArmSessionPatch(ArmFields):
    """Change an arm session's arm, obstacles, resolution or poses; the C-space is rebuilt
    and the wave restarts (``reset`` event, reason ``arm``)."""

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


class SessionOut(SessionSummary):
    """A session with its grid and its cost layer."""

    grid: Grid
    cost: CostPacked | None = Field(
        None, description="the cost layer as float32 (inf = blocked); null: every cost 1"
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


class MapPut(_Body):
    """A map of any ndim to store in the library under the URL's name (replaces an older
    user map)."""

    grid: Grid
    start: Cell | None = None
    goal: Goal | None = None
    cost: CostLayer | None = Field(None, description="per-cell costs (default: none, all 1)")
    meta: dict[str, Any] = Field(
        default_factory=dict,
        description=f"free-form JSON object (at most {MAX_META_DEPTH} levels deep and "
        f"{MAX_META_BYTES} bytes as JSON)",
    )

    @field_validator("meta")
    @classmethod
    def _bounded(cls, meta: dict) -> dict:
        depth = json_depth(meta)
        if depth > MAX_META_DEPTH:
            raise ValueError(f"nested {depth} levels deep, more than {MAX_META_DEPTH}")
        size = len(json.dumps(meta, separators=(",", ":")))
        if size > MAX_META_BYTES:
            raise ValueError(f"{size} bytes as JSON, more than {MAX_META_BYTES}")
        return meta

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={
            "examples": [
                {
                    "grid": {"rows": EXAMPLE_ROWS},
                    "start": [0, 0],
                    "goal": [3, 3],
                    "meta": {"source": "hand-drawn"},
                }
            ]
        },
    )


class MapInfo(BaseModel):
    name: str
    shape: list[int] = Field(description="length of every axis")
    height: int = Field(description="the last two axes are height x width (1-D: 1 x n)")
    width: int
    updated: float = Field(description="unix time of the last save [s] (0 for built-in maps)")
    builtin: bool = Field(description="a read-only built-in map (PUT, DELETE, import: 409)")


class ImportedMap(BaseModel):
    """What an import stored: the library entry plus the file's metadata."""

    name: str
    shape: list[int]
    height: int
    width: int
    updated: float
    meta: dict = Field(description="format, source file(s), resolution/origin for ROS maps, ...")


class MapOut(MapInfo):
    grid: Grid
    start: list[int] | None
    goal: list[int] | None = Field(description="the first goal")
    goals: list[list[int]] = Field(description="every goal (the first is `goal`)")
    cost: CostPacked | None = Field(
        None, description="the cost layer as float32 (inf = blocked); null: every cost 1"
    )
    meta: dict[str, Any]
    created: float


class Health(BaseModel):
    status: Literal["ok", "warming"] = Field(
        description="ok: ready; warming (HTTP 503): the plan kernels are still compiling"
    )
    version: str
    warm_up: dict[str, float | None] = Field(
        default_factory=dict,
        description="seconds each warm-up group took (plan, more, field); null while it runs",
    )


class Limits(BaseModel):
    max_cells: int = Field(description="cells of one grid (height * width)")
    max_sessions: int
    max_body_bytes: int
    max_step_ticks: int = Field(description="largest `ticks` / `max_ticks` of one request")
    max_side: int = Field(description="largest height or width (the frame header's uint16)")
    max_ndim: int = Field(description="axes of one grid (plans, the map library)")


class Range(BaseModel):
    """A slider's range; ``initial`` is where a noise slider starts when switched on."""

    min: float
    max: float
    step: float | None = None
    initial: float | None = None


class InhibitionBound(BaseModel):
    """The period-2 bound on A (``core.inhibition_bound``) for the default disturbance."""

    formula: str
    ndim: int
    value: float


class Config(BaseModel):
    """What the page and the 3-D scene read instead of hard-coding it (contract C1)."""

    version: str
    viser_port: int | None = Field(description="port of the 3-D scene (null: not running)")
    limits: Limits
    metrics: list[str] = Field(description="metric presets (core.METRIC_PRESETS)")
    engines: list[str]
    selections: list[str]
    lta_noise_models: list[str]
    defaults: ParamsOut = Field(description="the params a new session gets")
    ranges: dict[str, Range]
    inhibition_bound: InhibitionBound
    map_name_pattern: str
    builtin_maps: list[str] = Field(description="read-only maps every library has")


# -- experiments (``/api/experiments``) --------------------------------------------------
FigureName = Literal[experiments.FIGURES]


class ExperimentStart(_Body):
    """What to run: the quick or the full sweep sizes, the seed, which figures."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"quick": True, "seed": 0, "figures": ["fig4"]}]},
    )
    quick: bool = Field(True, description="small sweeps (about a minute) instead of the full run")
    seed: int = Field(0, ge=0, lt=2**32, description="same seed, same numbers as the CLI")
    figures: list[FigureName] | None = Field(
        None, min_length=1, description="subset of figures (default: all)"
    )


class Progress(BaseModel):
    done: int
    total: int
    fraction: float


class Experiment(BaseModel):
    """One run: status queued|running|done|failed, progress, and (when done) results."""

    id: str
    status: Literal["queued", "running", "done", "failed"]
    stage: str
    quick: bool
    seed: int
    figures: list[str]
    created: float
    updated: float
    progress: Progress
    error: str | None
    files: list[str] = Field(description="names for GET /api/experiments/{id}/files/{name}")
    results: dict | None = Field(
        None, description="the run's summary: per-figure rows (e.g. results.fig4.rows), claims"
    )
