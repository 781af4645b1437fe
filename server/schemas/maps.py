"""The map library (``/api/maps``) and map-file imports."""

from __future__ import annotations

import json
from typing import Any

from neurofield.server.schemas.common import (
    EXAMPLE_ROWS,
    MAX_META_BYTES,
    MAX_META_DEPTH,
    Cell,
    CostLayer,
    CostPacked,
    Goal,
    Grid,
    _Body,
    json_depth,
)
from pydantic import BaseModel, ConfigDict, Field, field_validator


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
