"""Settings of the service: one pydantic-settings class, env prefix ``NEUROFIELD_``.

Every limit lives here with a safe default; tests build their own ``Settings(...)`` and pass
it to ``create_app`` instead of touching the environment.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated

import platformdirs
from neurofield.core.maps import DEFAULT_MAX_CELLS
from neurofield.server.constants import DEFAULT_MAX_STEP_TICKS, MAX_NDIM
from neurofield.server.grids import DEFAULT_MAX_NDIM
from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

ROOT = Path(__file__).resolve().parents[1]


def _default_data_dir() -> Path:
    return Path(platformdirs.user_data_dir("neurofield", appauthor=False))


class Settings(BaseSettings):
    """Configuration of one ``neurofield serve`` process (env: ``NEUROFIELD_<NAME>``)."""

    model_config = SettingsConfigDict(env_prefix="NEUROFIELD_", extra="ignore")

    host: str = Field("127.0.0.1", description="interface the API and the 3-D scene bind")
    port: int = Field(8000, ge=0, le=65535, description="port of the page and the API")
    viser_port: int | None = Field(
        8080, ge=0, le=65535, description="port of the 3-D viser scene (None: no scene)"
    )
    data_dir: Path = Field(
        default_factory=_default_data_dir,
        description="where the map library (SQLite) lives",
    )
    static_dir: Path = Field(ROOT / "static", description="the browser page's files")
    max_sessions: int = Field(32, ge=1, description="field sessions held at once")
    max_cells: int = Field(
        DEFAULT_MAX_CELLS, ge=1, description="cells of one grid (height * width)"
    )
    max_ndim: int = Field(
        DEFAULT_MAX_NDIM,
        ge=1,
        le=MAX_NDIM,
        description="axes of one grid (plans, the map library; sessions take 2 or 3)",
    )
    max_body_bytes: int = Field(
        64 * 1024 * 1024, ge=1024, description="largest request body accepted [bytes]"
    )
    session_ttl_seconds: float = Field(
        3600.0, gt=0, description="a session nobody used or watched for this long is evicted"
    )
    eviction_interval_seconds: float = Field(
        30.0, gt=0, description="how often idle sessions are looked for"
    )
    viewer_queue: int = Field(
        64, ge=2, description="websocket messages buffered per viewer (frames coalesce first)"
    )
    viewer_stall_seconds: float = Field(
        30.0,
        gt=0,
        description="a websocket viewer that has taken nothing of its outbox for this long "
        "is dropped (so it no longer keeps its session from idle eviction)",
    )
    worker_threads: int = Field(
        8,
        ge=2,
        description="threads for short blocking requests (plans, heavy decodes and long "
        "runs have their own)",
    )
    limit_concurrency: int = Field(
        256, ge=8, description="connections and requests at once; more get a 503 (uvicorn)"
    )
    keep_alive_seconds: float = Field(
        5.0, gt=0, description="an idle keep-alive connection is closed after this long"
    )
    header_timeout_seconds: float = Field(
        10.0, gt=0, description="a request line and headers must arrive within this long"
    )
    body_idle_seconds: float = Field(
        10.0, gt=0, description="a request body that sends nothing for this long gets a 408"
    )
    send_timeout_seconds: float = Field(
        30.0,
        gt=0,
        description="a client that takes none of an answer's next piece for this long is "
        "cut off (a reader that never reads holds what its answer holds until then)",
    )
    body_timeout_seconds: float = Field(
        120.0, gt=0, description="a request body still not complete after this long gets a 408"
    )
    max_step_ticks: int = Field(
        DEFAULT_MAX_STEP_TICKS,
        ge=1,
        le=DEFAULT_MAX_STEP_TICKS,
        description="largest `ticks` / `max_ticks` of one request (at most the schema's limit)",
    )
    allowed_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="origins (scheme://host:port, comma list, * = any) that may change state "
        "and open websockets; default: this server's own origins (server.security)",
    )
    allowed_hosts: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="Host names served (comma list, *.domain, * = any); default: localhost, "
        "127.0.0.1, [::1] and the bound host",
    )
    keep_experiments: int = Field(
        20, ge=1, description="finished experiment runs kept (older ones and their files go)"
    )
    arm_max_links: int = Field(
        3, ge=1, le=6, description="links of an arm in POST /api/arm/plan (sessions: 2)"
    )
    arm_max_resolution: int = Field(
        720, ge=3, le=65535, description="C-space cells per joint of an arm plan or session"
    )
    arm_max_cells: int = Field(
        2_097_152, ge=27, description="C-space cells of one arm (resolution ** links)"
    )
    arm_max_obstacles: int = Field(64, ge=1, description="circles plus polygons of one arm request")
    car_max_states: int = Field(
        4_000_000,
        ge=1,
        description="lattice states (cells x headings x gears) of a session's car; more is a "
        "413 (PUT /api/sessions/{id}/car)",
    )
    car_scenes: int = Field(
        2,
        ge=1,
        le=16,
        description="configuration-space scenes (POST /api/car/scene, each a viser server "
        "on 127.0.0.1) open at once; one more stops the oldest",
    )
    mapf_max_seconds: float = Field(
        10.0, gt=0, description="the longest time_limit of one POST /api/mapf [s] (its default)"
    )
    max_trace_cells: int = Field(
        262_144,
        ge=1,
        description="cells of one POST /api/plan/trace grid (512 x 512: its answer lists "
        "a few numbers per cell, ~10 MB there); more is a 413",
    )
    max_plan_work: int = Field(
        2**30,
        ge=1,
        description="largest cells x starts x engine runs (1 + max_replans when replanning) "
        "of one POST /api/plan or /api/plan/many; more is a 413 (a replan of a 256 x 256 "
        "field with strong noise takes ~0.2 s: 2**30 is minutes of one core at worst)",
    )
    big_plan_work: int = Field(
        2**22,
        ge=1,
        description="plans of more work (as max_plan_work counts it) run in their own lane, "
        "one at a time, so small plans never wait behind them",
    )
    gil_switch_interval_seconds: float = Field(
        0.0005,
        gt=0,
        le=0.1,
        description="how long a thread may hold the GIL while another waits "
        "(sys.setswitchinterval; Python's default 0.005): short, so a plan in pure Python "
        "(MAXNET, noisy replans) cannot hold the event loop up",
    )
    demo: bool = Field(True, description="open a session on the paper's demo map at start")
    scene: bool = Field(True, description="start the 3-D viser scene")
    warm_up: bool = Field(
        True,
        description="compile (or load from numba's cache) core's kernels at start-up, in the "
        "background; /api/health answers 503 until the plan kernels are ready",
    )

    freeze_heap: bool = Field(
        True,
        description="once started (and again once the warm-up is done) collect garbage and "
        "keep the objects alive then out of later collections (gc.freeze): a full "
        "collection of the start-up heap otherwise stalls every request for 0.1-2 s",
    )

    @field_validator("allowed_origins", "allowed_hosts", mode="before")
    @classmethod
    def _comma_list(cls, value):
        if isinstance(value, str):
            return [part.strip() for part in value.split(",") if part.strip()]
        return value

    @property
    def db_path(self) -> Path:
        return self.data_dir / "neurofield.sqlite3"


@lru_cache
def get_settings() -> Settings:
    """The process-wide settings, read once from the environment."""
    return Settings()
