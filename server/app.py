"""The app factory: routers, error handlers, static page and the lifespan's objects.

``create_app(settings)`` returns a FastAPI app whose lifespan puts on ``app.state``:
``settings``, ``db`` (server.db.Database), ``library`` (MapLibrary), ``scenarios``
(server.scenarios.ScenarioLibrary: MAPF scenarios), ``sessions``
(SessionManager), ``experiment_runs`` (experiments.ExperimentRuns), ``plan_pool`` (a
thread per core but one for plans, server.offload.planned), ``big_plan_pool`` (one thread
for plans over ``settings.big_plan_work``), ``heavy_limiter`` (one worker
per core for heavy decodes/encodes) and ``scene`` (the viser scene's handle; ``scene.port``
is None when no scene runs). Each is closed after the lifespan's ``yield``.
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Callable
from contextlib import asynccontextmanager
from pathlib import Path

import anyio
from fastapi import FastAPI
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse
from fastapi.staticfiles import StaticFiles
from neurofield.experiments import ExperimentRuns
from neurofield.server import __version__, bodies, errors, memory, offload
from neurofield.server.carscenes import CarScenes
from neurofield.server.db import Database
from neurofield.server.fastplan import PlanShortcut
from neurofield.server.library import PAPER_DEMO, MapLibrary
from neurofield.server.limits import BodyLimit, SendTimeout
from neurofield.server.routers import (
    arm,
    car,
    experiments,
    health,
    map_files,
    mapf,
    maps,
    plan,
    scenarios,
    sessions,
    trace,
)
from neurofield.server.scenarios import ScenarioLibrary
from neurofield.server.security import OriginGuard
from neurofield.server.sessions import SessionManager
from neurofield.server.settings import Settings, get_settings
from neurofield.server.warmup import WarmUp

log = logging.getLogger("neurofield.server")

DESCRIPTION = """
Path planning with M. Lemmon's oscillatory neural fields (NIPS 1991).

Grids travel as `{"rows": ["..#.", ...]}` (`.` free, `#` or `@` obstacle); cells as
`[row, col]` with (0, 0) top-left. Errors are `{"detail": "<field>: <problem>"}`
(422 invalid input, 404 unknown session, map or scenario, 408 a body too slow, 409 a conflict (a
built-in map, an existing map without `overwrite=true`, a run stopped by a reset), 413 too
large, 429 limit reached; 400/403 a Host or Origin this server does not serve).

`WS /api/sessions/{id}/stream` sends binary STA frames
(`struct.pack("<4sIHH", b"STA1", tick, height, width)` + `np.packbits(active.ravel(),
bitorder="little")`) and JSON events (`status`, `reset`, `edit` (a paint or goal move the
running field follows, the tick goes on), `robot` (the session's robot: `cell`, `state`,
`step`), `movers`, `reached`, `path`, `error`, and `closed` with its `reason` last);
it takes JSON commands `{"type": "play", "fps": 1..120}`, `{"type": "pause"}`,
`{"type": "step", "ticks": n}`, `{"type": "reset"}`.
"""


def seed_demo(library: MapLibrary, manager: SessionManager) -> None:
    """Open a session on the built-in paper demo (built from ``core.paper_setup`` itself)."""
    stored = library.get(PAPER_DEMO)
    manager.create(stored["free"], start=stored["start"], goal=stored["goal"])


def _docs(app: FastAPI) -> None:
    """Swagger UI at /docs and ReDoc at /redoc with their JS/CSS from the installed
    ``fastapi_offline`` package instead of a CDN."""
    import fastapi_offline

    assets = Path(fastapi_offline.__file__).parent / "static"
    app.mount("/docs-assets", StaticFiles(directory=assets), name="docs-assets")

    @app.get("/docs", include_in_schema=False)
    def swagger() -> HTMLResponse:
        return get_swagger_ui_html(
            openapi_url=app.openapi_url,
            title="neurofield API",
            swagger_js_url="/docs-assets/swagger-ui-bundle.js",
            swagger_css_url="/docs-assets/swagger-ui.css",
            swagger_favicon_url="/docs-assets/favicon.png",
            swagger_ui_parameters={"validatorUrl": None},  # no badge from swagger.io
        )

    @app.get("/redoc", include_in_schema=False)
    def redoc() -> HTMLResponse:
        page = get_redoc_html(
            openapi_url=app.openapi_url,
            title="neurofield API",
            redoc_js_url="/docs-assets/redoc.standalone.js",
            redoc_favicon_url="/docs-assets/favicon.png",
            with_google_fonts=False,
        )
        # ReDoc's menu always shows its maker's logo from a CDN; images from this server only
        # (the logo then hides itself), so the docs never reach for the internet.
        page.headers["Content-Security-Policy"] = "img-src 'self' data: blob:"
        return page


def _openapi_with_raw_bodies(app: FastAPI) -> None:
    """The schema FastAPI builds, plus the body models the routes read themselves."""
    build = app.openapi

    def openapi() -> dict:
        if app.openapi_schema is None:
            schema = bodies.add_body_schemas(build())
            app.openapi_schema = settings_limits(schema, app.state.settings)
        return app.openapi_schema

    app.openapi = openapi


def settings_limits(schema: dict, settings: Settings) -> dict:
    """The limits the settings put on request fields, as the bounds in ``schema`` (the
    models carry the largest values any settings allow): the document says what this
    server accepts."""
    parts = schema.get("components", {}).get("schemas", {})

    def bound(model: str, field: str, key: str, value: int) -> None:
        prop = parts.get(model, {}).get("properties", {}).get(field)
        if prop is None:
            return
        for target in [prop, *prop.get("anyOf", [])]:
            if key in target:
                target[key] = min(target[key], value)

    for model in ("ArmPlanRequest", "ArmSessionCreate", "ArmSessionPatch"):
        bound(model, "resolution", "maximum", settings.arm_max_resolution)
        bound(model, "links", "maxItems", settings.arm_max_links)
        for field in ("circles", "polygons"):  # their sum is limited too (a 422 past it)
            bound(model, field, "maxItems", settings.arm_max_obstacles)
    bound("StepRequest", "ticks", "maximum", settings.max_step_ticks)
    bound("RunRequest", "max_ticks", "maximum", settings.max_step_ticks)
    return schema


def create_app(
    settings: Settings | None = None, *, on_ready: Callable[[FastAPI], None] | None = None
) -> FastAPI:
    """The neurofield web app (page, REST, websocket; the 3-D scene runs in its lifespan).

    ``on_ready(app)`` runs once startup is complete (``neurofield serve`` prints the URLs).
    """
    settings = settings or get_settings()

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        from neurofield.server.scene import SceneHandle, start_scene

        running = threading.Event()  # set from start-up complete to the lifespan's end

        def freeze_after_warm_up() -> None:
            if settings.freeze_heap and running.is_set():  # its kernels: long-lived too
                memory.freeze_heap()

        # first, so the kernels compile while the rest starts (and the scene imports)
        app.state.warm_up = WarmUp(enabled=settings.warm_up, on_done=freeze_after_warm_up)
        app.state.warm_up.start()
        db = Database(settings.db_path)
        library = MapLibrary(db)
        manager = SessionManager(
            max_sessions=settings.max_sessions,
            max_cells=settings.max_cells,
            ttl_seconds=settings.session_ttl_seconds,
            max_step_ticks=settings.max_step_ticks,
        )
        app.state.db, app.state.library, app.state.sessions = db, library, manager
        app.state.scenarios = ScenarioLibrary(db)
        manager.add_listener(memory.trim_after_deletes)
        app.state.experiment_runs = ExperimentRuns(
            db, settings.data_dir / "experiments", keep_finished=settings.keep_experiments
        )
        # Plans in a pool of a thread per core but one (server.offload.plan_pool); heavy
        # decodes/encodes one per core: more threads only fight over the GIL and the caches.
        cores = os.cpu_count() or 1
        app.state.plan_pool = offload.plan_pool()
        app.state.big_plan_pool = offload.plan_pool(1, "big-plan")  # one at a time
        app.state.heavy_limiter = anyio.CapacityLimiter(cores)
        # Long steps and runs wait for their chunks' turn: their own pool, one per session.
        app.state.long_limiter = anyio.CapacityLimiter(settings.max_sessions)
        # Every worker thread competes with the event loop for the GIL: a few are enough
        # for the short requests (the rest queue) and keep /api/health answered fast.
        threads = anyio.to_thread.current_default_thread_limiter()
        threads.total_tokens = settings.worker_threads
        if settings.demo:
            seed_demo(library, manager)
        manager.start_janitor(settings.eviction_interval_seconds)
        scene = SceneHandle(port=None)
        if settings.scene and settings.viser_port is not None:
            try:
                scene = start_scene(
                    manager, host=settings.host, port=settings.viser_port, settings=settings
                )
            except OSError as exc:  # e.g. the port is taken: the page and API still work
                log.warning("3-D scene not started on port %s: %s", settings.viser_port, exc)
        app.state.scene = scene
        app.state.car_scenes = CarScenes(settings.car_scenes)
        running.set()  # first: a warm-up ending from now on freezes its kernels too
        if settings.freeze_heap:
            memory.freeze_heap()
        if on_ready is not None:
            on_ready(app)
        try:
            yield
        finally:
            running.clear()
            if settings.freeze_heap:
                memory.thaw_heap()
            try:
                app.state.car_scenes.close_all()
                scene.stop()
            finally:
                app.state.plan_pool.shutdown(wait=False, cancel_futures=True)
                app.state.big_plan_pool.shutdown(wait=False, cancel_futures=True)
                app.state.experiment_runs.close()
                manager.close()
                db.close()

    app = FastAPI(
        title="neurofield",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        docs_url=None,  # served below from local files: no CDN at run time
        redoc_url=None,
    )
    app.state.settings = settings
    errors.install(app)
    for module in (
        health,
        plan,
        trace,
        sessions,
        maps,
        map_files,
        experiments,
        arm,
        mapf,
        scenarios,
        car,
    ):
        app.include_router(module.router)

    static_dir = settings.static_dir
    app.mount("/static", StaticFiles(directory=static_dir, check_dir=False), name="static")

    @app.get("/", include_in_schema=False)
    def index():
        page = static_dir / "index.html"
        if not page.is_file():
            return JSONResponse({"detail": f"page: {page} is missing"}, status_code=404)
        return FileResponse(page)

    @app.get("/arm", include_in_schema=False)
    def arm_page():
        page = static_dir / "arm.html"
        if not page.is_file():
            return JSONResponse({"detail": f"page: {page} is missing"}, status_code=404)
        return FileResponse(page)

    @app.get("/compare", include_in_schema=False)
    def compare_page():
        page = static_dir / "compare.html"
        if not page.is_file():
            return JSONResponse({"detail": f"page: {page} is missing"}, status_code=404)
        return FileResponse(page)

    @app.get("/fleet", include_in_schema=False)
    def fleet_page():
        page = static_dir / "fleet.html"
        if not page.is_file():
            return JSONResponse({"detail": f"page: {page} is missing"}, status_code=404)
        return FileResponse(page)

    @app.get("/car", include_in_schema=False)
    def car_page():
        page = static_dir / "car.html"
        if not page.is_file():
            return JSONResponse({"detail": f"page: {page} is missing"}, status_code=404)
        return FileResponse(page)

    _docs(app)
    _openapi_with_raw_bodies(app)
    app.add_middleware(PlanShortcut)  # innermost of ours: every check outside still applies
    app.add_middleware(
        BodyLimit,
        max_bytes=settings.max_body_bytes,
        idle_seconds=settings.body_idle_seconds,
        total_seconds=settings.body_timeout_seconds,
    )
    app.add_middleware(SendTimeout, seconds=settings.send_timeout_seconds)
    app.add_middleware(OriginGuard, settings=settings)  # outermost: refuse before reading
    return app
