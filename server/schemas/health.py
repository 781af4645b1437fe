"""``GET /api/health`` and ``GET /api/config``."""

from __future__ import annotations

from typing import Literal

from neurofield.server.schemas.common import ParamsOut
from pydantic import BaseModel, Field


class Health(BaseModel):
    status: Literal["ok", "warming"] = Field(
        description="ok: ready; warming (HTTP 503): the plan kernels are still compiling"
    )
    version: str
    warm_up: dict[str, float | None] = Field(
        default_factory=dict,
        description="seconds each warm-up group took (plan, more, field); null while it runs",
    )
    plans: dict[str, dict[str, int]] = Field(
        default_factory=dict,
        description="plans running and queued in each lane: small, and big (over "
        "NEUROFIELD_BIG_PLAN_WORK, one at a time)",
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


class InhibitionByNdim(BaseModel):
    """The inhibition of a grid of one dimension: period-2 bound, default, slider range."""

    bound: float = Field(description="the period-2 bound for the default disturbance")
    default: float = Field(description="the inhibition a new session of this ndim gets")
    range: dict[str, float] = Field(description="the inhibition slider: min, max, step")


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
    inhibition_bound: InhibitionBound = Field(description="for 2-D sessions")
    inhibition_by_ndim: dict[str, InhibitionByNdim] = Field(
        default_factory=dict, description='per grid ndim ("2", "3"): bound, default, range'
    )
    map_name_pattern: str
    builtin_maps: list[str] = Field(description="read-only maps every library has")
