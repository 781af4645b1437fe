"""One field session, built from parts with one job each:

- the world (``_world.World``: grid, start, goals, params, wrapped axes, cost layer), an
  immutable value the session swaps whole; ``_world``'s functions check a change;
- the running field (``_running.RunningField``): the ``core.NeuralField``, what readers see
  of it, and its steps and runs;
- the robot (``_robot.Robot``), the movers (``_movers.Movers``), the fleet
  (``_fleet.Fleet``: many agents on ``core.mapf`` plans), the car (``_car.Car``: a
  car-like robot on ``core.vehicle`` plans), the planner
  (``_planning.Planner``) and the player (``_ticker.Player``: playing, fps, the ticker).

A new world is published as an ``Edited`` event (``_events.Hub``): the robot, the movers
and the planner react to it (a robot whose cell is gone is dropped, movers off a grid of
another shape too, the last plan is forgotten); then the running field follows it in
place (an ``edit`` event to the listeners, the tick goes on) or restarts (``reset``). A
tick of the ticker steps the field, moves the movers, walks the robot and (while it
plays) the fleet and the car, in that order; the fleet and the car replan on an edit of
the free cells (the car on an edit of the cost layer too).

Readers never wait behind the field: the world and a snapshot of the field (tick, active
count, ...) are immutable values swapped under ``lock``, and :meth:`Session.summary` reads
them without it. Writers (paint, update, reset, ticks) take ``lock``.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
import threading
import time
from collections.abc import Iterable

import numpy as np
from neurofield.server import planning, wire
from neurofield.server.errors import NotFound
from neurofield.server.sessions._car import DEFAULT_MAX_STATES, Car, check_world
from neurofield.server.sessions._events import Edited, Hub, Listener, Listeners, TurnLock
from neurofield.server.sessions._fleet import Fleet
from neurofield.server.sessions._movers import Movers
from neurofield.server.sessions._planning import Planner, compared, exact_cost
from neurofield.server.sessions._robot import Robot
from neurofield.server.sessions._running import RunningField
from neurofield.server.sessions._summary import summary_json
from neurofield.server.sessions._ticker import Player
from neurofield.server.sessions._world import (
    UNSET,
    World,
    changed,
    inflated,
    painted,
    randomized,
)

log = logging.getLogger("neurofield.server")


def _edit(method):
    """An edit of the world: once its outermost call has let the session's lock go, the
    car's replan it asked for runs (``_car.Car.replan``, without the lock), so the edit
    answers with the car replanned while the ticker and readers go on meanwhile."""

    @functools.wraps(method)
    def edit(self, *args, **kwargs):
        depth = getattr(self._edits, "depth", 0)
        self._edits.depth = depth + 1
        try:
            return method(self, *args, **kwargs)
        finally:
            self._edits.depth = depth
            if depth == 0:
                self.car.replan(self.lock)

    return edit


class Session:
    """One grid with its neural field, start, goal, parameters and listeners.

    Create sessions with ``SessionManager.create``; change them only through the methods
    (thread-safe). ``free``, ``params`` and ``active`` are copies.
    """

    def __init__(self, session_id: str, world: World, *, max_cells: int, max_step_ticks: int):
        self.lock = TurnLock()
        self.id = session_id
        self.max_cells = max_cells
        self.max_step_ticks = max_step_ticks
        self._world = world
        self._listeners = Listeners(session_id)
        self.movers = Movers()
        self.robot = Robot(self.movers, self._listeners.emit)
        self._planner = Planner()
        self.fleet = Fleet(self._listeners.emit)
        self.car = Car(self._listeners.emit)
        self._edits = threading.local()  # the depth of this thread's _edit calls
        self._hub = Hub()
        for part in (self.robot, self.movers, self._planner, self.fleet, self.car):
            self._hub.subscribe(part.on_edit)
        field = RunningField.build(world, world.free)
        self._running = RunningField(
            field, lock=self.lock, listeners=self._listeners, max_step_ticks=max_step_ticks
        )
        self._running.take_snapshot(world.start)
        self.player = Player(self.tick_once, name=f"ticker-{session_id[:8]}")
        self.closed = False
        self.created = time.time()
        self.last_active = time.monotonic()

    # -- read-only views (no lock: immutable values) -----------------------------------
    world = property(lambda self: self._world, doc="The world as it is now (a value).")
    world_frame = property(
        lambda self: self._world.frame, doc="A 2-D session's world frame (metres), or None."
    )
    free = property(lambda self: self._world.free.copy(), doc="The grid (a copy).")
    shape = property(lambda self: self._world.free.shape)
    start = property(lambda self: self._world.start)
    goal = property(lambda self: self._world.goal, doc="The first goal (None: no goal).")
    goals = property(lambda self: self._world.goals, doc="Every goal (empty: no goal).")
    cost = property(lambda self: self._world.cost, doc="The cost layer (inf = blocked) or None.")
    periodic = property(lambda self: self._world.flags, doc="Per axis: the axis wraps.")
    version = property(lambda self: self._world.version)
    field = property(lambda self: self._running.field, doc="The core.NeuralField (or None).")
    snapshot = property(lambda self: self._running.snapshot, doc="The field as readers see it.")
    tick = property(lambda self: self._running.snapshot.tick)
    reached_tick = property(lambda self: self._running.reached_tick)
    settled = property(lambda self: self._running.settled, doc="The field is right for its map.")
    warnings = property(lambda self: self._running.warnings)
    viewers = property(lambda self: self._listeners.viewers)
    last_plan = property(lambda self: self._planner.last, doc="The current world's last plan.")
    playing = property(lambda self: self.player.playing)
    fps = property(lambda self: self.player.fps, doc="Ticks a second while it plays.")

    params = property(lambda self: planning.merge_params(self._world.params, None), doc="A copy.")

    def robot_json(self) -> dict | None:
        return self.robot.json()

    def movers_json(self) -> list[dict]:
        return self.movers.json()

    def summary(
        self, *, rows: bool = True, grid_form: str | None = None, later: list | None = None
    ) -> dict:
        """The session's REST JSON (``rows=False`` leaves out ``grid``; ``grid_form``:
        rows or packed, default rows in 2-D and packed in 3-D). With ``later`` (a list),
        big text rows and a big cost layer are left as placeholders and ``(kind, array)``
        appended to it for ``pieces.with_later``."""
        return summary_json(self, rows=rows, grid_form=grid_form, later=later)

    def status(self) -> dict:
        snap = self._running.snapshot
        return wire.status_event(tick=snap.tick, active_count=snap.active_count, **self._play)

    _play = property(lambda self: {"playing": self.playing, "fps": self.fps})

    # -- the field's arrays (under the lock) ------------------------------------------
    active = property(lambda self: self._running.active(self.shape), doc="Active (a copy).")
    lta = property(lambda self: self._running.lta(self.shape), doc="The LTA (a copy).")

    def lta_blocks(self, factor: int) -> np.ndarray:
        """The largest LTA of each ``factor`` x ``factor`` block (what the 3-D scene shows)."""
        return self._running.lta_blocks(self.shape, factor)

    def lta_at(self) -> tuple[int, np.ndarray]:
        """``(tick, lta)`` read together."""
        return self._running.lta_at(self.shape)

    def frame(self) -> bytes:
        """The binary STA frame of the current tick."""
        return self._running.frame(self.shape)[0]

    # -- listeners (and what the parts and long work use, with the lock held) -----------
    def add_listener(self, fn: Listener, *, viewer: bool = False):
        """Call ``fn(event)`` for every event; returns a function that removes it. A
        ``viewer`` (websockets) counts in ``viewers``: the session is not evicted meanwhile."""
        with self.lock:
            entry = self._listeners.add(fn, viewer=viewer)
            self.touch()

        def remove() -> None:
            with self.lock:
                self._listeners.remove(entry)
                self.touch()

        return remove

    def emit(self, event) -> None:
        """Send ``event`` to every listener (lock held: every listener sees one order)."""
        self._listeners.emit(event)

    def touch(self) -> None:
        self.last_active = time.monotonic()

    def check_open(self) -> None:
        if self.closed:
            raise NotFound(f"session: {self.id!r} was deleted")

    # -- changes of the world --------------------------------------------------------
    def _change(self, reason: str, world: World, *, follow: bool, field=UNSET, **extra) -> None:
        """Swap in ``world`` (lock held). With ``follow`` the running field follows it in
        place when it can (``core.NeuralField.edit``: the tick goes on, listeners get
        ``edit``); otherwise the wave restarts (``reset``) on ``field`` (default: a new one)."""
        running = self._running
        if follow and running.field is not None and world.goal is not None:
            if running.follow(world, self.movers.field_free(world)):
                self._swap(world)
                self.touch()
                self.emit(wire.edit_event(reason, self.summary(rows=False), **extra))
                self._running.publish(self._world, frame=True)
                return
            field = running.field  # the numpy reference restarted itself on the new map
        self._swap(world)
        self._restart(reason, field, **extra)

    def _swap(self, world: World) -> None:
        old = self._world
        self._world = dataclasses.replace(world, version=old.version + 1)
        self._hub.publish(Edited(old, self._world))

    def _restart(self, reason: str, field=UNSET, **extra) -> None:
        world = self._world
        if field is UNSET:
            field = RunningField.build(world, self.movers.field_free(world))
        self._running.restart(field)
        if field is None and self.playing and not self._walkers():  # a fleet or car walks on
            self.player.stop()
        self.touch()
        self.emit(wire.reset_event(reason, self.summary(rows=False), **extra))
        self._running.publish(self._world, frame=True)

    @_edit
    def paint(self, cells: Iterable, obstacle: bool = True, *, cost: float | None = None) -> None:
        """Make ``cells`` (one index per axis) obstacles (or free), or give them ``cost`` in
        the cost layer (walls stay walls; 1 is plain ground): ``_world.painted``. The field
        follows them (``edit``, the tick goes on) when it can; one that cannot (STA noise,
        inhibition below the bound: the numpy reference) restarts the wave (``reset``)."""
        with self.lock:
            self.check_open()
            robot = self.robot.cell
            new, arr = painted(self._world, cells, obstacle=obstacle, cost=cost, robot=robot)
            if obstacle and cost is None:
                self._keep_fleet_free(arr)
                self.car.keep_free(arr)
            what = {"obstacle": bool(obstacle)} if cost is None else {"cost": float(cost)}
            self._change("paint", new, follow=True, cells=arr, **what)

    @_edit
    def update(self, **changes) -> None:
        """Change the grid (``free``), ``start``, ``goal`` (a cell or a list of cells),
        ``params`` (a partial merge), the wrapped axes (``periodic``) and/or the cost layer
        (``cost``, None clears it): see ``_world.changed``. The wave restarts, except that
        the running field follows a goal moved or a cost layer changed on its own (``edit``
        event). Nothing changes when any value is rejected."""
        with self.lock:
            self.check_open()
            change = changed(self._world, max_cells=self.max_cells, **changes)
            field = UNSET
            if not change.follow:  # core checks the params: a field before anything changes
                field = RunningField.build(change.world, self.movers.field_free(change.world))
            self._change(change.reason, change.world, follow=change.follow, field=field)

    @_edit
    def inflate(self, **inflation) -> None:
        """The cost layer becomes the obstacles' inflation (``_world.inflated``: its radii,
        decay and factor); the running field follows it (``edit`` reason ``cost``)."""
        with self.lock:
            self.update(cost=inflated(self._world, **inflation))

    @_edit
    def randomize(self, density: float, *, seed=None, shape=None) -> None:
        """Seeded random obstacles (``core.random_map``) on a grid of ``shape`` (default the
        current one); the start and goal stay free when they fit, else they are cleared."""
        with self.lock:
            self.check_open()
            change = randomized(
                self._world, density, seed=seed, shape=shape, max_cells=self.max_cells
            )
            self.update(**change)

    def reset(self) -> None:
        """Restart the wave from tick 0 (same grid and parameters)."""
        with self.lock:
            self.check_open()
            self._world = self._world.next_version()  # no edit: the same world, run anew
            self._restart("reset")

    # -- the field runs --------------------------------------------------------------
    def step(self, n: int = 1, *, cancel=None) -> int:
        """Advance the field ``n`` ticks (``RunningField.step``); the new tick."""
        return self._running.step(self, n, cancel=cancel)

    def run(self, max_ticks: int | None = None, *, cancel=None) -> bool:
        """Tick until the start neuron fires (``RunningField.run``)."""
        return self._running.run(self, max_ticks, cancel=cancel)

    def play(self, fps: float | None = None) -> None:
        """Tick ``fps`` times a second (1..120) on the session's ticker thread."""
        with self.lock:
            self.check_open()
            if not self._walkers():  # a fleet or a car walks without a goal (and a field)
                self._running.require()
            self.player.play(fps)
            self.emit(self.status())

    def pause(self) -> None:
        """Stop ticking (the field keeps its state; a walking robot keeps it running)."""
        with self.lock:
            if self.player.pause(keep_ticking=self.robot.walking) and not self.closed:
                self.emit(self.status())

    def tick_once(self) -> None:
        """One tick of the ticker (tests drive it by hand): the field steps, the movers
        move (the field follows them), the robot walks; then the frame."""
        with self.lock:
            running = self._running
            # a car on the session keeps it playing: blocked, it drives again after an edit
            walking = self.fleet.walking or self.car.state is not None
            if running.field is None and self.playing and walking and not self.closed:
                self.fleet.tick(running.tick)  # no goal, no field: they walk alone
                self.car.tick(running.tick)
                return
            if not (self.playing or self.robot.walking) or self.closed or running.field is None:
                self.player.stop()
                return
            try:
                world = self._world
                running.field.step()
                running.note_reached(world.start, self.emit)
                moved, collisions = self.movers.tick(world.goals, self.robot.cell)
                self.robot.collided(collisions)
                if moved:
                    self._movers_moved()
                self.robot.tick(world, running.field, self.fps)
                if self.playing:
                    self.fleet.tick(running.tick)
                    self.car.tick(running.tick)
                self._running.publish(self._world, frame=True)
            except Exception as exc:  # never let the thread die silently
                log.exception("session %s: tick failed", self.id)
                self.player.stop()
                self.emit(wire.error_event(f"tick: {exc}"))

    # -- the robot and the movers ----------------------------------------------------
    def robot_action(self, action: str, *, cell=None, speed=None) -> dict | None:
        """``place`` the robot on ``cell``, ``walk`` it at ``speed`` cells a second (it
        starts at the session's start if it was never placed) or ``stop`` it."""
        with self.lock:
            self.check_open()
            walks = self.robot.act(
                action, world=self._world, cell=cell, speed=speed, field=self._running
            )
            if walks:
                self.player.keep_ticking()  # the field runs as it walks (playing or not)
            self.touch()
            return self.robot.json()

    def set_movers(self, movers, *, period: int = 4) -> None:
        """Replace the movers (JSON as ``POST /movers`` takes it); they move every
        ``period`` ticks while the field ticks."""
        with self.lock:
            self.check_open()
            self.movers.set(movers, period=period, world=self._world, robot=self.robot.cell)
            self._movers_moved()

    def clear_movers(self) -> None:
        with self.lock:
            self.check_open()
            self.movers.clear()
            self._movers_moved()

    def _movers_moved(self) -> None:
        """The field runs on the grid less the movers now; the listeners hear of it."""
        self._running.follow_free(self._world, self.movers.field_free(self._world))
        self.emit(wire.movers_event(self.movers.json(), self._running.tick))

    # -- the fleet -------------------------------------------------------------------
    def _keep_fleet_free(self, cells: np.ndarray) -> None:
        """A wall may not be painted on a fleet agent's cell or goal (``ValueError``)."""
        for name, cell in self.fleet.cells():
            if (cells == np.asarray(cell)).all(axis=1).any():
                raise ValueError(
                    f"cells: [{', '.join(map(str, cell))}] is {name}; drop the fleet "
                    "before painting an obstacle there"
                )

    def set_fleet(self, agents, *, solver: str, time_limit: float, seed: int = 0) -> None:
        """Put a fleet on the session (``_fleet.Fleet.set``: ``agents`` are ``(start,
        goal)`` pairs, planned together by ``core.mapf``); it walks a step a tick while the
        session plays and replans when the map is edited."""
        with self.lock:
            self.check_open()
            self.fleet.set(
                agents,
                world=self._world,
                solver=solver,
                time_limit=time_limit,
                seed=seed,
                tick=self._running.tick,
            )
            self.touch()

    def clear_fleet(self) -> None:
        with self.lock:
            self.check_open()
            self.fleet.clear(self._running.tick)
            self.touch()

    def _walkers(self) -> bool:
        """A fleet or a car is on the session (they walk while it plays, goal or not)."""
        return self.fleet.state is not None or self.car.state is not None

    # -- the car ---------------------------------------------------------------------
    def set_car(
        self, vehicle, spec: dict, *, resolution=None, origin=None, max_states=DEFAULT_MAX_STATES
    ) -> None:
        """Put a car on the session (``_car.Car.set``: ``vehicle`` a ``core.vehicle.Vehicle``,
        ``spec`` its JSON, start and goal poses, engine and tolerances), in the session's
        world frame or, without one, at ``resolution`` [m/cell] and ``origin`` [m]; it drives
        a pose a tick while the session plays and replans when the map is edited."""
        with self.lock:
            self.check_open()
            check_world(self._world)
            frame = self._world.frame
            if frame is not None:
                if resolution is not None or origin is not None:
                    raise ValueError(
                        f"resolution: the session has its own world frame ({frame.resolution:g}"
                        " m a cell); leave resolution and origin out"
                    )
                resolution, origin = frame.resolution, frame.origin
            elif resolution is None:
                if origin is not None:
                    raise ValueError("origin: give the resolution [m/cell] with it")
                raise ValueError(
                    "resolution: required (metres per cell): the session has no world frame "
                    "(create it with resolution and origin, or give them here)"
                )
            origin = (0.0, 0.0) if origin is None else tuple(float(v) for v in origin)
            self.car.set(
                vehicle,
                spec,
                world=self._world,
                resolution=float(resolution),
                origin=origin,
                max_states=max_states,
                tick=self._running.tick,
            )
            self.touch()

    def clear_car(self) -> None:
        with self.lock:
            self.check_open()
            self.car.clear(self._running.tick)
            self.touch()

    # -- planning --------------------------------------------------------------------
    def plan(self):
        """A plan on the session (``_planning``: its own field climbed when it is the
        plan's); broadcasts a ``path`` event and keeps the result in ``last_plan``."""
        return self._plan()

    def plan_json(self, *, include_lta: bool = False, check: bool = False) -> dict:
        """:meth:`plan`, answered as ``POST /api/plan`` answers (with ``engine_reason``);
        ``check`` adds ``exact_cost`` (the exact distance from the start) and says in
        ``engine_reason`` whether the path's cost equals it."""
        body, result = self._plan_body(check)
        if include_lta:
            body["lta"] = planning.result_json(result, include_lta=True)["lta"]
        return body

    def plan_parts(self, *, check: bool = False) -> tuple[dict, object]:
        """:meth:`plan_json` without the LTA, and the LTA (None: the engine gives none),
        for the route to encode in pieces."""
        body, result = self._plan_body(check)
        return body, result.lta

    def _plan_body(self, check: bool) -> tuple[dict, object]:
        result, reason, figures = self._planner.plan_on(self)
        body = planning.result_json(result)
        body["engine_reason"] = reason
        body.update(figures)  # length (and length_m, path_xy on a map in metres), seconds, work
        if check:
            world = self._world
            exact = exact_cost(world, self.movers.field_free(world))
            body["exact_cost"] = exact
            body["engine_reason"] = f"{reason}; {compared(result.cost, exact)}"
        return body, result

    def _plan(self):
        return self._planner.plan_on(self)[0]

    def field_advanced(self) -> None:
        """The field ticked outside a step or run (a plan ran it on, lock held): the
        reached tick and the frame for the listeners."""
        self._running.note_reached(self._world.start, self.emit)
        self._running.publish(self._world, frame=True)

    # -- lifetime --------------------------------------------------------------------
    def close(self, reason: str = "deleted") -> None:
        """Stop ticking and tell the listeners the session is gone (``closed`` last)."""
        with self.lock:
            if self.closed:
                return
            self.closed = True
            self.player.stop()
            self.emit(wire.error_event(f"session: {self.id!r} was {reason}"))
            self.emit(wire.closed_event(reason))
            self._listeners.clear()
        self.player.join(timeout=5)
