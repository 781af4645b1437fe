"""Experiment runs (``/api/experiments``)."""

from __future__ import annotations

from typing import Literal

from neurofield.server.constants import FIGURES
from neurofield.server.schemas.common import _Body, whole
from pydantic import BaseModel, ConfigDict, Field

FigureName = Literal[FIGURES]


class ExperimentStart(_Body):
    """What to run: the quick or the full sweep sizes, the seed, which figures."""

    model_config = ConfigDict(
        extra="forbid",
        json_schema_extra={"examples": [{"quick": True, "seed": 0, "figures": ["fig4"]}]},
    )
    quick: bool = Field(True, description="small sweeps (about a minute) instead of the full run")
    seed: whole(ge=0, lt=2**32) = Field(0, description="same seed, same numbers as the CLI")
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
