"""A session's running field: its ``core.NeuralField``, the snapshot readers see, the tick
its start first fired, and how it advances in steps and runs.

Long work ticks for ``CHUNK_SECONDS`` under the session's lock, hands the lock over
(readers and writers get their turn), and stops within a chunk when the session restarts
(``Interrupted``), closes (``NotFound``) or ``cancel`` is set (``Cancelled``).

The part keeps no reference to its session (a deleted session must be freed without the
cyclic GC): long work gets the session as ``host`` (:class:`Host`) for the call.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
import weakref
from typing import Protocol

import numpy as np
from neurofield.server import planning, wire
from neurofield.server.errors import Cancelled, Interrupted
from neurofield.server.sessions._events import TurnLock
from neurofield.server.sessions._world import World

from neurofield import core

log = logging.getLogger("neurofield.server")

CHUNK_SECONDS = 0.02  # [s] of ticking between two hand-overs of the lock
PUBLISH_SECONDS = 0.25  # [s] between snapshots published during a long run


@dataclasses.dataclass(frozen=True)
class Snapshot:
    """The field as readers see it: taken after every tick played and every chunk run."""

    tick: int
    active_count: int
    start_active: bool


NOTHING_FIRED = Snapshot(0, 0, False)


class Host(Protocol):
    """What long work needs of its session."""

    playing: bool

    @property
    def world(self) -> World: ...

    def check_open(self) -> None: ...

    def emit(self, event) -> None: ...

    def status(self) -> dict: ...

    def touch(self) -> None: ...


class _Stale(Exception):
    """The world changed before long work started: start again on the new one."""


class RunningField:
    """The field (None while the world has no goal) and what readers see of it. Every
    method runs with the session's ``lock`` held: the readers of the field's arrays take it
    themselves, :meth:`step` and :meth:`run` take it chunk by chunk."""

    def __init__(self, field, *, lock: TurnLock, listeners, max_step_ticks: int) -> None:
        self.field = field
        self.lock = lock
        self._listeners = listeners  # the session's (_events.Listeners): they get the frames
        self.max_step_ticks = max_step_ticks
        self.reached_tick: int | None = None
        self.snapshot = NOTHING_FIRED
        self._edits = 0  # edits the field followed in place (the LTA may change, not the tick)
        self._lta_shared: tuple | None = None  # ((field, tick, edits), weakref to the LTA)

    @staticmethod
    def build(world: World, free: np.ndarray):
        """A new field on ``free`` (the world's grid less its movers); None without a goal.
        ``core`` checks the params (ValueError)."""
        if world.goal is None:
            return None
        return core.NeuralField(
            free,
            world.core_goal(),
            cost=world.cost,
            **planning.plan_options(world.params, periodic=world.periodic).field_kwargs(),
        )

    def restart(self, field) -> None:
        """Run ``field`` from tick 0 (nothing fired yet)."""
        self.field = field
        self.reached_tick = None
        self.snapshot = NOTHING_FIRED

    def follow(self, world: World, free: np.ndarray) -> bool:
        """Whether the running field follows ``world`` (with a goal) on ``free`` in place
        (``core.NeuralField.edit``: the tick goes on); False when it restarted itself from
        tick 0 on the new map instead. A field left unsettled by the edit (an inflation,
        flat ground, a wall across the wave) forgets the tick the start fired: the start
        is reached again once the field is the new map's (:meth:`note_reached`)."""
        field = self.require()
        cost = world.cost
        if cost is None and field.cost is not None:  # the layer cleared: plain ground
            cost = np.ones(world.free.shape)
        self._edits += 1
        followed = bool(field.edit(free=free, goal=world.core_goal(), cost=cost))
        if not field.settled:  # the wave that reached the start was the old map's
            self.reached_tick = None
        return followed

    def follow_free(self, world: World, free: np.ndarray) -> None:
        """The field runs on ``free`` now (movers moved); a field that cannot follow
        restarted itself, so the start has not fired in it yet."""
        field = self.field
        moved = field is not None and world.goal is not None
        self._edits += 1
        if moved and not field.edit(free=free, goal=world.core_goal()):
            self.reached_tick = None

    def require(self):
        if self.field is None:
            raise ValueError("goal: the session has no goal; set one first (PATCH goal)")
        return self.field

    # -- what readers see ----------------------------------------------------------------
    @property
    def tick(self) -> int:
        return 0 if self.field is None else int(self.field.tick)

    @property
    def settled(self) -> bool:
        """Whether the field is right for its map (False while it follows an edit)."""
        return True if self.field is None else bool(self.field.settled)

    @property
    def warnings(self) -> list[str]:
        return [] if self.field is None else list(self.field.warnings)

    def active(self, shape) -> np.ndarray:
        with self.lock:
            if self.field is None:
                return np.zeros(shape, dtype=bool)
            return np.array(self.field.active, dtype=bool)

    def lta(self, shape) -> np.ndarray:
        with self.lock:
            if self.field is None:
                return np.zeros(shape, dtype=float)
            # the field's lta is a fresh float64 array already: no second copy
            return np.asarray(self.field.lta, dtype=float)

    def lta_at(self, shape) -> tuple[int, np.ndarray]:
        """``(tick, lta)`` read together; the array is read-only and shared by every reader
        of the same state (one 4096 x 4096 copy, 134 MB, for 20 slow readers, not 20),
        and freed once the last of them lets go of it."""
        with self.lock:
            field, tick, edits = self.field, self.tick, self._edits
            if self._lta_shared is not None:
                (f, t, e), ref = self._lta_shared
                if f is field and t == tick and e == edits:
                    lta = ref()
                    if lta is not None:
                        return tick, lta
            lta = self.lta(shape)
            lta.flags.writeable = False
            self._lta_shared = ((field, tick, edits), weakref.ref(lta))
            return tick, lta

    def lta_blocks(self, shape, factor: int) -> np.ndarray:
        """The largest LTA of each ``factor`` x ``factor`` block of a 2-D field
        (``NeuralField.lta_block_max``: no full LTA array on big grids)."""
        with self.lock:
            if self.field is None:
                h, w = shape
                return np.zeros((-(-h // factor), -(-w // factor)))
            return self.field.lta_block_max(factor)

    def frame(self, shape) -> tuple[wire.Frame, int]:
        """``(frame, active count)`` of the current tick (the field's packed active map:
        on the fast path a copy of its bits, not a pass over the grid)."""
        with self.lock:
            if self.field is None:
                return wire.encode_frame(0, np.zeros(shape, dtype=bool)), 0
            bits, count = self.field.active_packed()
            return wire.encode_packed_frame(self.tick, shape, bits), count

    def publish(self, world: World, *, frame: bool) -> None:
        """Take a snapshot; with ``frame`` also send the frame to the listeners."""
        if frame and self._listeners:
            data, count = self.frame(world.free.shape)
            self.take_snapshot(world.start, count)
            self._listeners.emit(data)
        else:
            self.take_snapshot(world.start)

    def take_snapshot(self, start, count: int | None = None) -> None:
        field = self.field
        if field is None:
            self.snapshot = NOTHING_FIRED
            return
        if count is None:
            count = field.active_packed()[1]
        active = bool(start is not None and field.is_active(start))
        self.snapshot = Snapshot(int(field.tick), int(count), active)

    # -- advancing -----------------------------------------------------------------------
    def note_reached(self, start, emit) -> None:
        """The start fired for the first time in the field of the current map (after an
        edit, once it is ``settled`` again): remember the tick, ``emit`` ``reached``."""
        field = self.field
        if self.reached_tick is not None or start is None or not field.settled:
            return
        if field.is_active(start):
            self.reached_tick = int(field.tick)
            emit(wire.reached_event(self.reached_tick))

    def check_ticks(self, name: str, n) -> int:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"{name}: must be a positive integer, got {n!r}")
        if n > self.max_step_ticks:
            raise ValueError(f"{name}: must be at most {self.max_step_ticks}, got {n}")
        return int(n)

    def chunked(
        self,
        host: Host,
        work,
        *,
        what: str,
        cancel: threading.Event | None,
        status: bool | None = None,
        version: int | None = None,
    ) -> None:
        """Run ``work(field) -> done`` under the lock until it is done, handing the lock
        over between calls; the last call and the frame it ends with share one hold. The work
        belongs to world ``version`` (default: the current one when it starts); a world
        that changed before the first call raises ``_Stale``, after it ``Interrupted``."""
        published = time.monotonic()
        started = False
        while True:
            with self.lock:
                host.check_open()
                if not started:
                    self.require()
                    if version is None:
                        version = host.world.version
                    elif host.world.version != version:
                        raise _Stale
                    started = True
                elif host.world.version != version:
                    raise Interrupted(f"{what}: stopped, the session was changed meanwhile")
                if work(self.field):
                    host.touch()
                    self.publish(host.world, frame=True)
                    if (not host.playing) if status is None else status:
                        host.emit(host.status())
                    return
                if cancel is not None and cancel.is_set():  # viewers see where it stopped
                    host.touch()
                    self.publish(host.world, frame=True)
                    raise Cancelled(f"{what}: cancelled")
                if time.monotonic() - published > PUBLISH_SECONDS:
                    self.take_snapshot(host.world.start)
                    published = time.monotonic()
            self.lock.handover()

    def step(self, host: Host, n: int = 1, *, cancel: threading.Event | None = None) -> int:
        """Advance the field ``n`` ticks (one frame to listeners at the end); the new tick."""
        n = self.check_ticks("ticks", n)
        left = [n]

        def work(field) -> bool:
            deadline = time.monotonic() + CHUNK_SECONDS
            while left[0] > 0:
                field.step()
                left[0] -= 1
                self.note_reached(host.world.start, host.emit)
                if time.monotonic() > deadline:
                    break
            return left[0] == 0

        self.chunked(host, work, what="ticks", cancel=cancel)
        return self.snapshot.tick

    def run(
        self, host: Host, max_ticks: int | None = None, *, cancel: threading.Event | None = None
    ) -> bool:
        """Tick until the start neuron fires (docs/design.md §1.2 stop rule) — after an edit, in the
        field that is right again (``settled``); False if it never does within
        ``max_ticks`` (default: until it provably cannot)."""
        if max_ticks is not None:
            max_ticks = self.check_ticks("max_ticks", max_ticks)
        while True:  # the limit depends on the world: recompute it if the world changed
            host.check_open()
            world = host.world
            if world.goal is None:
                self.require()
            if world.start is None:
                raise ValueError("start: the session has no start; set one first (PATCH start)")
            limit = max_ticks if max_ticks is not None else tick_limit(world)
            try:
                return self._run(host, world.start, limit, world.version, cancel)
            except _Stale:
                continue

    def _run(self, host: Host, start, limit: int, version: int, cancel) -> bool:
        state = {"left": limit, "batch": 1, "fired": False}

        def work(field) -> bool:
            if field.is_active(start) and field.settled:
                state["fired"] = True
            elif state["left"] > 0:
                batch = min(state["batch"], state["left"])
                t0, tick0 = time.monotonic(), field.tick
                if field.settled:
                    state["fired"] = bool(field.run_until_active(start, max_ticks=batch))
                else:  # following an edit: on until it is the new map's field again
                    for _ in range(batch):
                        field.step()
                        if field.settled:
                            break
                state["left"] -= field.tick - tick0
                took = time.monotonic() - t0
                if took < CHUNK_SECONDS / 2:
                    state["batch"] *= 2
                elif took > 2 * CHUNK_SECONDS and state["batch"] > 1:
                    state["batch"] //= 2
            if state["fired"]:
                self.note_reached(start, host.emit)
            return state["fired"] or state["left"] <= 0

        self.chunked(host, work, what="max_ticks", cancel=cancel, status=True, version=version)
        return state["fired"]


def tick_limit(world: World) -> int:
    """Ticks after which a start that has not fired never will: none when it is cut off
    (without STA noise the wave is exact), else the field's own default bound."""
    params = world.params
    if params["noise"]["sta_bits"] is None:
        hops = core.exact_distance(
            world.free,
            world.core_goal(),
            metric="chebyshev",
            corner_cutting=bool(params["corner_cutting"]),
            periodic=world.periodic,
            cost=world.cost,
        )
        if not np.isfinite(hops[world.start]):
            return 0
    # costs are conduction delays: the wave may take up to the largest cost per cell
    delay = (
        1
        if world.cost is None
        else int(np.nanmax(np.where(np.isfinite(world.cost), world.cost, 1)))
    )
    return delay * (4 * int(np.count_nonzero(world.free)) + 16)
