"""Field sessions: REST endpoints and the websocket STA stream."""

from __future__ import annotations

import asyncio
import contextlib
import threading
from functools import partial
from typing import Annotated, Literal

import anyio
from fastapi import APIRouter, Body, Query, Request, Response, WebSocket
from fastapi.responses import StreamingResponse
from neurofield.server import cars, memory, pieces, planning, wire, world
from neurofield.server.bodies import openapi_body, read_body
from neurofield.server.deps import LibraryDep, SessionsDep, SettingsDep, grid_to_free
from neurofield.server.errors import Conflict, NotFound, error_responses
from neurofield.server.offload import (
    heavy,
    in_big_lane,
    json_bytes,
    json_response,
    until_done_or_gone,
)
from neurofield.server.scenarios import agents_of
from neurofield.server.schemas import (
    CarPut,
    DemoRequest,
    FleetPut,
    InflateRequest,
    LtaOut,
    LtaPacked,
    MoversRequest,
    PaintRequest,
    PathRequest,
    PlanResponse,
    PlayRequest,
    RandomRequest,
    RobotRequest,
    RunRequest,
    SessionCreate,
    SessionOut,
    SessionPatch,
    SessionSummary,
    StepRequest,
)
from neurofield.server.schemas.fleet import MAX_FLEET_AGENTS
from neurofield.server.sessions import FLEET_TIME_LIMIT, Session
from neurofield.server.viewers import Viewer
from neurofield.server.wire import lta_base64_chunks, lta_json_chunks
from starlette.concurrency import run_in_threadpool

from neurofield import core

router = APIRouter(prefix="/api/sessions", tags=["sessions"])

E404 = error_responses(404)
E404_422 = error_responses(404, 422)


@router.post(
    "",
    status_code=201,
    response_model=SessionOut,
    responses=error_responses(404, 413, 422, 429),
    openapi_extra=openapi_body(SessionCreate),
)
async def create_session(
    request: Request, sessions: SessionsDep, library: LibraryDep, settings: SettingsDep
) -> Response:
    """Create a session on ``grid`` (text rows) or on the library map ``map``."""
    body = await read_body(request, SessionCreate)
    return await run_in_threadpool(_create_session, body, sessions, library, settings)


def _create_session(body: SessionCreate, sessions, library, settings) -> Response:
    if (body.grid is None) == (body.map is None):
        raise ValueError("grid: give exactly one of `grid` and `map`")
    start, goal, cost = body.start, body.goal, body.cost
    periodic = False if body.periodic is None else body.periodic
    if body.grid is not None:
        free = grid_to_free(body.grid, settings)
    else:
        try:
            stored = library.get(body.map)
        except KeyError:
            raise NotFound(f"map: no map named {body.map!r}") from None
        free = stored["free"]
        if "start" not in body.model_fields_set:
            start = stored["start"]
        if "goal" not in body.model_fields_set:
            goal = (
                [list(g) for g in stored["goals"]] if len(stored["goals"]) > 1 else stored["goal"]
            )
        if "cost" not in body.model_fields_set:
            cost = stored["cost"]
        if body.periodic is None:  # a map may say how it wraps (the torus demo does)
            periodic = stored["meta"].get("periodic", False)
    if body.resolution is not None or body.origin is not None:
        frame = world.frame_of(body.resolution, body.origin, free.shape)
    elif body.map is not None:
        frame = world.frame_of_meta(stored.get("meta") or {}, free.shape)
    else:
        frame = None
    start = _in_metres("start", start, body.start_xy, frame, given=body.start is not None)
    goal = _in_metres("goal", goal, body.goal_xy, frame, given=body.goal is not None)
    params = None if body.params is None else body.params.model_dump(exclude_unset=True)
    unknown = None if body.map is None else stored.get("unknown")
    session = sessions.create(
        free,
        start=start,
        goal=goal,
        params=params,
        periodic=periodic,
        cost=cost,
        frame=frame,
        unknown=unknown,
    )
    return session_answer(session, status=201)


def _in_metres(name: str, cell, xy, frame, *, given: bool):
    """``cell``, or the cell of ``xy`` [m] in ``frame`` when given (not both)."""
    if xy is None:
        return cell
    if given:
        raise ValueError(f"{name}: give {name} (cells) or {name}_xy (metres), not both")
    if frame is None:
        raise ValueError(
            f"{name}_xy: metres need the map's world frame: give resolution (and origin), "
            "or open a stored map imported from ROS (map)"
        )
    return list(frame.to_cell(f"{name}_xy", xy))


@router.get("", response_model=list[SessionSummary])
def list_sessions(sessions: SessionsDep) -> list[dict]:
    """Every session (without grid rows), oldest first."""
    return [s.summary(rows=False) for s in sessions.list()]


GridForm = Annotated[
    Literal["rows", "packed"] | None,
    Query(
        alias="grid",
        description="how the grid comes: rows (2-D only) or packed; default rows for 2-D "
        "sessions, packed for 3-D ones",
    ),
]


def session_answer(session: Session, form: str | None = None, status: int = 200) -> Response:
    """The session as ``SessionOut``, encoded here (a worker thread, never the event loop);
    big text rows follow in pieces (``pieces.with_later``) instead of one long GIL hold."""
    later: list = []
    body = json_bytes(session.summary(grid_form=form, later=later), SessionOut)
    if not later:
        return json_response(body, status_code=status)
    chunks = pieces.with_later(body, later)
    return StreamingResponse(chunks, status_code=status, media_type="application/json")


@router.get("/{session_id}", response_model=SessionOut, responses=E404_422)
async def get_session(
    session_id: str, sessions: SessionsDep, request: Request, form: GridForm = None
) -> Response:
    """One session with its grid (rows in 2-D, packed in 3-D, or as ``?grid=`` asks)."""
    session = sessions.get(session_id)
    # Encoding holds the GIL: at most one reader per core at it (``heavy``), the others
    # wait without competing with the event loop for it (50 readers took health p99
    # from 42 to 117 ms when each encoded in its own worker thread).
    return await heavy(request, session_answer, session, form)


@router.patch(
    "/{session_id}",
    response_model=SessionOut,
    responses=error_responses(404, 413, 422),
    openapi_extra=openapi_body(SessionPatch),
)
async def patch_session(
    session_id: str, request: Request, sessions: SessionsDep, settings: SettingsDep
) -> Response:
    """Change grid, start, goal and/or params; the wave restarts (``reset`` event).

    ``null`` clears ``start`` or ``goal``; ``params`` may hold any subset of the keys.
    """
    session = sessions.get(session_id)
    body = await read_body(request, SessionPatch)
    library = request.app.state.library
    return await run_in_threadpool(_patch, session, body, settings, library)


def _patch(session: Session, body: SessionPatch, settings, library) -> Response:
    given = body.model_fields_set
    kwargs: dict = {}
    if "grid" in given and "map" in given:
        raise ValueError("grid: give one of `grid` and `map`, not both")
    if "grid" in given:
        if body.grid is None:
            raise ValueError("grid: must be a grid, not null")
        kwargs["free"] = grid_to_free(body.grid, settings)
    frame = session.world_frame
    if "map" in given:
        kwargs.update(_stored_map(session, body, library))
        frame = kwargs["frame"]  # metres beside a map are in the map's frame
    for name, cell, xy in (("start", body.start, body.start_xy), ("goal", body.goal, body.goal_xy)):
        if xy is not None:
            kwargs[name] = _in_metres(name, cell, xy, frame, given=name in given)
        elif name in given:
            kwargs[name] = cell
    if "cost" in given:
        kwargs["cost"] = body.cost
    if "periodic" in given:
        if body.periodic is None:
            raise ValueError("periodic: must be true, false or one flag per axis, not null")
        kwargs["periodic"] = body.periodic
    if "params" in given and body.params is not None:
        kwargs["params"] = body.params.model_dump(exclude_unset=True)
    session.update(**kwargs)
    return session_answer(session)


def _stored_map(session: Session, body: SessionPatch, library) -> dict:
    """``Session.update`` arguments for PATCH ``map``: the stored map's grid, start, goal(s),
    cost layer, wrapped axes, frame and unknown cells (start, goal, cost and periodic only
    where the body does not give them)."""
    if body.map is None:
        raise ValueError("map: must be a map name, not null")
    if session.world.arm is not None:
        raise ValueError(
            "map: an arm session's grid is its C-space, it cannot take a map; move the "
            "obstacles instead (PATCH /api/arm/sessions/{id})"
        )
    try:
        stored = library.get(body.map)
    except KeyError:
        raise NotFound(f"map: no map named {body.map!r}") from None
    free = stored["free"]
    given = body.model_fields_set
    goals = stored["goals"]
    out = {
        "free": free,
        "frame": world.frame_of_meta(stored.get("meta") or {}, free.shape),
        "unknown": stored.get("unknown"),
        "start": stored["start"],
        "goal": [list(g) for g in goals] if len(goals) > 1 else stored["goal"],
        "cost": stored["cost"],
        "periodic": stored["meta"].get("periodic", False),
    }
    for name in ("start", "goal", "cost", "periodic"):
        if name in given:
            del out[name]
    return out


@router.delete("/{session_id}", status_code=204, responses=E404)
def delete_session(session_id: str, sessions: SessionsDep) -> Response:
    """Delete a session; its viewers get an ``error`` event and are disconnected."""
    sessions.delete(session_id)
    return Response(status_code=204)


@router.post(
    "/{session_id}/paint",
    response_model=SessionSummary,
    responses=E404_422,
    openapi_extra=openapi_body(PaintRequest),
)
async def paint(session_id: str, request: Request, sessions: SessionsDep) -> dict:
    """Paint cells as obstacles or free, or (``cost``) into the cost layer; the wave
    restarts and viewers get ``reset`` with the cells (up to 65536 of them; a bigger
    paint's ``reset`` leaves them out: fetch the grid) and ``obstacle`` or ``cost``."""
    session = sessions.get(session_id)
    body = await read_body(request, PaintRequest)
    if body.cost is not None and "obstacle" in body.model_fields_set:
        raise ValueError("cost: paint either obstacles (obstacle) or a cost, not both")
    await run_in_threadpool(
        session.paint, body.cell_array(), obstacle=body.obstacle, cost=body.cost
    )
    return session.summary(rows=False)


@router.post("/{session_id}/inflate", response_model=SessionOut, responses=E404_422)
def inflate(session_id: str, body: InflateRequest, sessions: SessionsDep) -> Response:
    """Replace the cost layer with the obstacles' inflation (nav2's inflation layer and
    parameters in metres at the session's resolution, 1 m a cell without one;
    ``core.maps.inflate`` + ``traversal_cost``); the field follows it.  One that would
    change no cell is a 422 saying why."""
    session = sessions.get(session_id)
    session.inflate(**body.model_dump())
    return session_answer(session)


E_LONG = error_responses(404, 409, 422)


@router.post("/{session_id}/step", response_model=SessionSummary, responses=E_LONG)
async def step(
    session_id: str,
    sessions: SessionsDep,
    request: Request,
    body: Annotated[StepRequest | None, Body()] = None,
) -> dict:
    """Advance the field ``ticks`` ticks (default 1); viewers get the last frame.

    A reset, paint or change meanwhile stops it (409); so does the client leaving.
    """
    session = sessions.get(session_id)
    await until_done_or_gone(request, session.step, 1 if body is None else body.ticks)
    return session.summary(rows=False)


@router.post("/{session_id}/run", response_model=SessionSummary, responses=E_LONG)
async def run(
    session_id: str,
    sessions: SessionsDep,
    request: Request,
    body: Annotated[RunRequest | None, Body()] = None,
) -> dict:
    """Tick until the start neuron fires (``reached_tick`` says when; null: it never did).

    A reset, paint or change meanwhile stops it (409); DELETE too (404); so does the
    client leaving.
    """
    session = sessions.get(session_id)
    await until_done_or_gone(
        request, session.run, max_ticks=None if body is None else body.max_ticks
    )
    return session.summary(rows=False)


@router.post("/{session_id}/reset", response_model=SessionSummary, responses=E404)
def reset(session_id: str, sessions: SessionsDep) -> dict:
    """Restart the wave from tick 0."""
    session = sessions.get(session_id)
    session.reset()
    return session.summary(rows=False)


@router.post("/{session_id}/play", response_model=SessionSummary, responses=E404_422)
def play(
    session_id: str, sessions: SessionsDep, body: Annotated[PlayRequest | None, Body()] = None
) -> dict:
    """Start ticking ``fps`` times a second (1..120) for every viewer."""
    session = sessions.get(session_id)
    session.play(30.0 if body is None else body.fps)
    return session.summary(rows=False)


@router.post("/{session_id}/pause", response_model=SessionSummary, responses=E404)
def pause(session_id: str, sessions: SessionsDep) -> dict:
    """Stop ticking."""
    session = sessions.get(session_id)
    session.pause()
    return session.summary(rows=False)


@router.post("/{session_id}/robot", response_model=SessionSummary, responses=E404_422)
def robot(session_id: str, body: RobotRequest, sessions: SessionsDep) -> dict:
    """Drive the session's robot (docs/design.md §10.5): ``walk`` at ``speed`` cells a second,
    ``stop``, or ``place`` it on ``cell`` (or ``cell_xy`` in metres, with the session's world
    frame).  It climbs the field one cell a step, waits for
    the wave, never steps onto an obstacle, and is ``blocked`` while no way leads to the
    goal; every step is a ``robot`` event for every viewer."""
    session = sessions.get(session_id)
    given = body.cell is not None
    cell = _in_metres("cell", body.cell, body.cell_xy, session.world_frame, given=given)
    session.robot_action(body.action, cell=cell, speed=body.speed)
    return session.summary(rows=False)


@router.post("/{session_id}/movers", response_model=SessionSummary, responses=E404_422)
def set_movers(session_id: str, body: MoversRequest, sessions: SessionsDep) -> dict:
    """Replace the moving obstacles: rectangles moving ``velocity`` cells every ``period``
    ticks while the field ticks, bouncing off the edges and the goals (the robot gets out of
    their way; a mover that reaches a cornered robot stops there, counted in the robot's
    ``collisions``); the field follows every move and viewers get a ``movers`` event."""
    session = sessions.get(session_id)
    session.set_movers([m.model_dump() for m in body.movers], period=body.period)
    return session.summary(rows=False)


@router.delete("/{session_id}/movers", response_model=SessionSummary, responses=E404)
def clear_movers(session_id: str, sessions: SessionsDep) -> dict:
    """Remove every moving obstacle."""
    session = sessions.get(session_id)
    session.clear_movers()
    return session.summary(rows=False)


@router.put(
    "/{session_id}/fleet", response_model=SessionSummary, responses=error_responses(404, 422)
)
def put_fleet(
    session_id: str, body: FleetPut, request: Request, sessions: SessionsDep, settings: SettingsDep
) -> dict:
    """Put a fleet on a 2-D session (replacing one there): agents with a start and a goal
    each, planned together by ``core.mapf`` (as ``POST /api/mapf``) on the session's grid.
    While the session plays, every tick moves every agent one step along its plan; an edit
    of the map (a paint, a new grid) replans the fleet from where its agents stand. Viewers
    get ``fleet`` events. A cell off the map or on an obstacle, two agents on one cell or a
    goal its agent cannot reach is a 422 naming ``agents[i]``; no plan within
    ``time_limit`` is not an error (the fleet is ``blocked``, its ``reason`` says why).
    Instead of ``agents``, ``scenario`` and ``agents_count`` take the first agents of a
    stored MovingAI scenario (``PUT /api/scenarios/{name}``; 404 for an unknown one, 422
    for one made for another map size)."""
    limit = settings.mapf_max_seconds
    time_limit = min(FLEET_TIME_LIMIT, limit) if body.time_limit is None else body.time_limit
    if time_limit > limit:
        raise ValueError(f"time_limit: at most {limit:g} s on this server, got {time_limit:g}")
    session = sessions.get(session_id)
    starts, goals, _ = agents_of(
        body,
        session.world.free,
        request.app.state.scenarios,
        max_agents=MAX_FLEET_AGENTS,
        where="the session's grid",
    )
    agents = list(zip(starts, goals, strict=True))
    session.set_fleet(agents, solver=body.solver, time_limit=time_limit, seed=body.seed)
    return session.summary(rows=False)


@router.delete("/{session_id}/fleet", response_model=SessionSummary, responses=E404)
def clear_fleet(session_id: str, sessions: SessionsDep) -> dict:
    """Remove the session's fleet (viewers get a ``fleet`` event with ``fleet`` null)."""
    session = sessions.get(session_id)
    session.clear_fleet()
    return session.summary(rows=False)


@router.put(
    "/{session_id}/car", response_model=SessionSummary, responses=error_responses(404, 413, 422)
)
def put_car(session_id: str, body: CarPut, sessions: SessionsDep, settings: SettingsDep) -> dict:
    """Put a car on a 2-D session (replacing one there): a ``vehicle`` (as ``POST
    /api/car/plan``'s) with ``start`` and ``goal`` poses [m, m, rad] in the session's world
    frame (or at ``resolution`` and ``origin`` for a session without one), planned on the
    heading lattice of the session's grid. While the session plays, every tick moves the car
    one pose along its path; an edit of the map (a paint, a new grid) replans it from its
    pose. Viewers get ``car`` events. A start or goal in collision or off the map and a
    footprint that fits nowhere are 422s; a lattice over the server's ``car_max_states`` a
    413; an unreachable goal is not an error (the car is ``blocked``, ``reason`` says why)."""
    session = sessions.get(session_id)
    cars.put_car(session, body, settings)
    return session.summary(rows=False)


@router.delete("/{session_id}/car", response_model=SessionSummary, responses=E404)
def clear_car(session_id: str, sessions: SessionsDep) -> dict:
    """Remove the session's car (viewers get a ``car`` event with ``car`` null)."""
    session = sessions.get(session_id)
    session.clear_car()
    return session.summary(rows=False)


@router.get("/{session_id}/lta", response_model=LtaOut | LtaPacked, responses=E404_422)
async def lta(
    session_id: str,
    sessions: SessionsDep,
    request: Request,
    encoding: Annotated[
        Literal["json", "base64"],
        Query(
            description="json: rows of numbers (fine for small grids); base64: float32, "
            "little-endian, row by row (4 bytes a cell: use it for big grids)"
        ),
    ] = "json",
) -> StreamingResponse:
    """The long-term activity (LTA) of every neuron at the current tick.

    Read and encoded in worker threads and streamed, so a 4096 x 4096 field neither blocks
    the server nor waits for a running step.
    """
    session = sessions.get(session_id)
    tick, values = await heavy(request, session.lta_at)
    chunks = lta_base64_chunks if encoding == "base64" else lta_json_chunks
    return ClosingStream(chunks(tick, values), media_type="application/json")


class ClosingStream(StreamingResponse):
    """A streamed answer whose generator is closed as soon as the answer ends, finished or
    not: a client that left (or was cut off by the send timeout) frees what the generator
    held (a whole LTA) at once, not at the next garbage collection, which a cancelled
    send's traceback (a reference cycle) otherwise waits for."""

    def __init__(self, chunks, **kwargs) -> None:
        self._ended: list = []
        self._chunks = self._tracked(chunks, self._ended)
        super().__init__(self._chunks, **kwargs)

    @staticmethod
    def _tracked(chunks, ended: list):
        yield from chunks
        ended.append(True)

    async def __call__(self, scope, receive, send) -> None:
        try:
            await super().__call__(scope, receive, send)
        finally:
            with contextlib.suppress(ValueError):  # still running in its thread: it ends
                self._chunks.close()
            self.body_iterator = self._chunks = None
            if not self._ended:  # abandoned: give its pieces' heap pages back too
                memory.release_freed_memory()


@router.post(
    "/{session_id}/path",
    response_model=PlanResponse,
    response_model_exclude_unset=True,
    responses=error_responses(404, 413, 422),
)
async def path(
    session_id: str,
    request: Request,
    sessions: SessionsDep,
    settings: SettingsDep,
    body: Annotated[PathRequest | None, Body()] = None,
) -> Response:
    """Plan on the session: with engine auto or field (and the chebyshev metric its wave
    runs) by climbing the session's own field at the tick it has reached, running it on
    until the start fires (``"engine": "field"``); else like ``/api/plan`` on the session's
    grid/start/goal/params.  ``check`` compares the cost with the exact distance.  Viewers
    get a ``path`` event with the same body.

    The work budget is ``/api/plan``'s: cells x (1 + max_replans when replanning) over
    NEUROFIELD_MAX_PLAN_WORK is a 413; over NEUROFIELD_BIG_PLAN_WORK the plan waits for its
    turn in the big plans' lane and stops once its client goes."""
    include_lta = False if body is None else body.include_lta
    check = False if body is None else body.check
    session = sessions.get(session_id)
    world_now = session.world  # an immutable value
    work = planning.check_work(world_now.free.size, 1, world_now.params, settings)

    def run() -> bytes | list[bytes]:
        data, lta = session.plan_parts(check=check)
        # encoded here, in a worker thread (a JSON LTA in pieces), not by FastAPI on the
        # event loop (PlanResponse takes extra keys: an arm session's angles and tip)
        head = json_bytes(data)
        return wire.with_lta(head, lta) if include_lta else head

    if work > settings.big_plan_work:
        data = await in_big_lane(request.app, run, gone=request.is_disconnected)
    else:
        data = await run_in_threadpool(run)
    return json_response(data)


@router.post(
    "/{session_id}/random", response_model=SessionOut, responses=error_responses(404, 413, 422)
)
def random_obstacles(session_id: str, body: RandomRequest, sessions: SessionsDep) -> Response:
    """Replace the grid with seeded random obstacles (start and goal stay free)."""
    session = sessions.get(session_id)
    shape = None
    if body.height is not None or body.width is not None:
        *depth, h, w = session.shape
        shape = (*depth, body.height or h, body.width or w)
    session.randomize(body.density, seed=body.seed, shape=shape)
    return session_answer(session)


@router.post("/{session_id}/demo", response_model=SessionOut, responses=E404_422)
def demo(
    session_id: str, sessions: SessionsDep, body: Annotated[DemoRequest | None, Body()] = None
) -> Response:
    """Load the paper's demo setup (100x100, goal (70, 10), start (10, 90))."""
    session = sessions.get(session_id)
    free, start, goal = core.paper_setup(seed=0 if body is None else body.seed)
    session.update(free=free, start=start, goal=goal)
    return session_answer(session)


def _apply(session: Session, cmd: dict) -> None:
    kind = cmd["type"]
    if kind == "play":
        session.play(cmd["fps"])
    elif kind == "pause":
        session.pause()
    elif kind == "reset":
        session.reset()


async def _apply_command(websocket: WebSocket, session: Session, cmd: dict, gone) -> None:
    """A command in a worker thread. A step is long work, as over REST: it runs on the long
    pool (not the short requests' threads, which a few sockets would exhaust) and stops at
    its next chunk once ``gone`` (the socket closed) is set."""
    if cmd["type"] == "step":
        limiter = websocket.app.state.long_limiter
        work = partial(session.step, cmd["ticks"], cancel=gone)
        await anyio.to_thread.run_sync(work, limiter=limiter)
    else:
        await run_in_threadpool(_apply, session, cmd)


@router.websocket("/{session_id}/stream")
async def stream(websocket: WebSocket, session_id: str) -> None:
    """Binary STA frames and JSON events out, JSON commands in (see ``server.wire``);
    ``?frames=delta`` sends each frame as a delta from the ones the client already has
    (STD1; the first, and any that would not be smaller, in full)."""
    state = websocket.app.state
    await websocket.accept()
    frames = websocket.query_params.get("frames", "full")
    if frames not in wire.FRAME_ENCODINGS:
        choices = ", ".join(wire.FRAME_ENCODINGS)
        await websocket.send_json(
            wire.error_event(f"frames: expected one of {choices}, got {frames[:40]!r}")
        )
        await websocket.close(code=1008, reason="unknown frame encoding")
        return
    try:
        session = state.sessions.get(session_id)
    except NotFound as exc:
        await websocket.send_json(wire.error_event(str(exc)))
        await websocket.close(code=4404, reason="unknown session")
        return
    settings = state.settings
    viewer = Viewer(
        asyncio.get_running_loop(),
        maxlen=settings.viewer_queue,
        stall_seconds=settings.viewer_stall_seconds,
        frames=frames,
    )

    def attach():
        with session.lock:  # the first frame and the listener see the same state
            viewer.push(session.status())
            viewer.push(session.frame())
            return session.add_listener(viewer.push, viewer=True)

    remove = await run_in_threadpool(attach)  # the lock may be busy for a chunk: not here
    gone = threading.Event()  # set when the socket is done: a step it started stops
    tasks = {
        asyncio.create_task(viewer.pump(websocket)),
        asyncio.create_task(_commands(websocket, session, viewer, gone)),
        stall := asyncio.create_task(viewer.watch()),
    }
    done: set = set()
    try:
        done, _ = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
    finally:
        gone.set()  # before cancelling: a thread finishes (at its next chunk) to be cancelled
        for task in tasks:
            task.cancel()
        with anyio.CancelScope(shield=True):  # detach the viewer even when cancelled
            await asyncio.gather(*tasks, return_exceptions=True)
            await run_in_threadpool(remove)
    if stall in done:  # the client reads nothing: let go of it (it may not even read this)
        with contextlib.suppress(Exception):
            await asyncio.wait_for(websocket.close(code=1008, reason="viewer stalled"), 1.0)


COMMAND_BACKLOG = 16  # commands a socket may queue behind a running step; more are refused


async def _commands(
    websocket: WebSocket, session: Session, viewer: Viewer, gone: threading.Event
) -> None:
    """Apply the client's commands, one at a time, until it disconnects or the session
    closes. The socket is read all the while, also during a long step, so that its closing
    is seen at once (``gone``: the step stops at its next chunk)."""
    inbox: asyncio.Queue = asyncio.Queue()

    async def read() -> None:
        try:
            while not session.closed:
                message = await websocket.receive()
                if message["type"] == "websocket.disconnect":
                    break
                raw = message.get("text")
                if raw is None:
                    raw = message.get("bytes") or b""
                if inbox.qsize() >= COMMAND_BACKLOG:
                    viewer.push(
                        wire.error_event(
                            f"command: {COMMAND_BACKLOG} commands are already waiting for "
                            "the running one; this one was dropped"
                        )
                    )
                    continue
                inbox.put_nowait(raw)
        except Exception:  # the client vanished mid-receive
            pass
        gone.set()
        inbox.put_nowait(None)

    reader = asyncio.create_task(read())
    try:
        while (raw := await inbox.get()) is not None and not gone.is_set():
            try:
                cmd = wire.parse_command(raw)
                await _apply_command(websocket, session, cmd, gone)
            except (ValueError, KeyError, Conflict) as exc:
                viewer.push(wire.error_event(str(exc)))
    except Exception:  # e.g. the step cancelled because the socket went away
        return
    finally:
        reader.cancel()
        with contextlib.suppress(asyncio.CancelledError, Exception):
            await reader
