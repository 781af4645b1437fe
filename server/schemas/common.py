"""The pieces every request and response shares: cells, goals, grids, metrics, noise, cost
layers and the plan and session parameters."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from neurofield.server.constants import (
    DEFAULT_NOISE,
    DEFAULT_PARAMS,
    ENGINES,
    LTA_NOISE_MODELS,
    MAX_NDIM,
    METRIC_PRESETS,
    NAME_PATTERN,
    SELECTIONS,
)
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    PrivateAttr,
    Tag,
    model_serializer,
    model_validator,
)


def _whole(value: Any) -> Any:
    """A float with no fractional part (``4255.0``) as the int it is: JSON has one number
    type and the OpenAPI document's ``integer`` admits it; ``True``, ``"3"`` and ``3.5``
    stay refused (strict)."""
    if type(value) is float and value.is_integer():
        return int(value)
    return value


#: An integer of a request body: a JSON number with no fractional part (``3`` or ``3.0``).
Int = Annotated[int, BeforeValidator(_whole)]


def whole(**bounds) -> Any:
    """:data:`Int` with ``Field`` bounds (``ge``, ``le``, ...). They must precede the
    validator, or the document shows them as unknown ``ge`` / ``le`` keys."""
    return Annotated[int, Field(**bounds), BeforeValidator(_whole)]


Cell = Annotated[
    list[whole(ge=0, le=65535)],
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
MetricPreset = Literal[METRIC_PRESETS]
Engine = Literal[ENGINES]
Selection = Literal[SELECTIONS]
LtaNoiseModel = Literal[LTA_NOISE_MODELS]
MapName = Annotated[str, Field(pattern=NAME_PATTERN, examples=["warehouse-1"])]
Metres = Annotated[float, Field(allow_inf_nan=False, ge=-1e9, le=1e9)]
WorldPoint = Annotated[
    list[Metres],
    Field(min_length=2, max_length=2, description="[x, y] in metres", examples=[[1.5, 2.25]]),
]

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


# A grid's two forms (text rows, or shape and packed), the fields of the one given not null.
GRID_FORMS = [
    {
        "required": ["rows"],
        "properties": {"rows": {"type": "array"}},
        "not": {"anyOf": [{"required": ["shape"]}, {"required": ["packed"]}]},
    },
    {
        "required": ["shape", "packed"],
        "properties": {"shape": {"type": "array"}, "packed": {"type": "string"}},
        "not": {"required": ["rows"]},
    },
]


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
    shape: list[whole(ge=1, le=65535)] | None = Field(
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
    _free: Any = PrivateAttr(None)  # the rows, when server.bodies parsed them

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
            "oneOf": GRID_FORMS,
        },
    )


class Grid2D(_Body):
    """A 2-D grid (``POST /api/mapf``, ``POST /api/car/plan``): text ``rows`` (``.`` free,
    ``#`` or ``@`` obstacle, row 0 at the top) or ``shape`` ``[H, W]`` and ``packed``, the
    base64 of ``np.packbits(free.ravel(), bitorder="little")``, C order, bit 1 = free."""

    rows: (
        list[Annotated[str, Field(min_length=1, json_schema_extra={"pattern": ROW_PATTERN})]] | None
    ) = Field(None, min_length=1)
    shape: list[whole(ge=1, le=65535)] | None = Field(None, min_length=2, max_length=2)
    packed: str | None = None
    model_config = ConfigDict(extra="forbid", json_schema_extra={"oneOf": GRID_FORMS})

    @model_validator(mode="after")
    def _one_form(self):
        if self.rows is not None:
            if self.shape is not None or self.packed is not None:
                raise ValueError("give either rows or shape and packed, not both")
        elif self.shape is None or self.packed is None:
            raise ValueError('expected {"rows": [...]} or {"shape": [H, W], "packed": "..."}')
        return self


class OnMap(_Body):
    """A request on one 2-D map: ``grid`` (rows or packed) or ``map``, a stored map's name;
    exactly one (the routers say so: ``grid: give exactly one of `grid` and `map```)."""

    grid: Grid2D | None = None
    map: MapName | None = Field(None, description="a stored map's name")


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
    # at most 1e18: the document writes bounds as floats in 17 digits, so only a round
    # decimal is the same number for a client that reads it exactly
    seed: whole(ge=0, le=10**18) | None = Field(None, description="seed of every noise source")
    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"selection_bits": 2, "lta_bits": None, "seed": 7}]},
    )


class CostPacked(_Body):
    """A cost layer as bytes (docs/design.md §10.2): ``shape`` (the grid's), ``dtype`` and ``data``,
    the base64 of the little-endian values in C order (``inf`` = blocked in float dtypes)."""

    shape: list[Int] = Field(min_length=1, description="the grid's shape")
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
    max_replans: whole(ge=0, le=1000) = DEFAULT_PARAMS["max_replans"]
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
