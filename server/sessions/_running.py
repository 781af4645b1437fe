"""How a session's field advances: steps and runs in chunks, and playing on the ticker.

Mixed into :class:`~server.sessions._session.Session`, whose lock, world, field, listeners
and snapshot it uses. Long work ticks for ``CHUNK_SECONDS`` under the lock, hands the lock
over (readers and writers get their turn), and stops within a chunk when the session
restarts (``Interrupted``), closes (``NotFound``) or ``cancel`` is set (``Cancelled``).
"""

from __future__ import annotations

import logging
import threading
import time

import numpy as np
from neurofield.server import wire
from neurofield.server.errors import Cancelled, Interrupted

from neurofield import core

log = logging.getLogger("neurofield.server")

CHUNK_SECONDS = 0.02  # [s] of ticking between two hand-overs of the lock
PUBLISH_SECONDS = 0.25  # [s] between snapshots published during a long run


class _Stale(Exception):
    """The world changed before long work started: start again on the new one."""


class Running:
    """``step``, ``run``, ``play`` and ``pause`` of a session (see the module docstring)."""

    def _require_field(self):
        if self._field is None:
            raise ValueError("goal: the session has no goal; set one first (PATCH goal)")
        return self._field

    def _check_ticks(self, name: str, n) -> int:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"{name}: must be a positive integer, got {n!r}")
        if n > self.max_step_ticks:
            raise ValueError(f"{name}: must be at most {self.max_step_ticks}, got {n}")
        return int(n)

    def _note_reached(self) -> None:
        start = self._world.start
        if self._reached_tick is None and start is not None and self._field.is_active(start):
            self._reached_tick = int(self._field.tick)
            self._emit(wire.reached_event(self._reached_tick))

    def _finish(self, *, status: bool) -> None:
        self.touch()
        self._publish(frame=True)
        if status:
            self._emit(self.status())

    def _chunked(
        self,
        work,
        *,
        what: str,
        cancel: threading.Event | None,
        status: bool | None = None,
        version: int | None = None,
    ) -> None:
        """Run ``work(field) -> done`` under the lock until it is done, handing the lock
        over between calls; the last call and :meth:`_finish` share one hold. The work
        belongs to world ``version`` (default: the current one when it starts); a world
        that changed before the first call raises ``_Stale``, after it ``Interrupted``."""
        published = time.monotonic()
        started = False
        while True:
            with self.lock:
                self._check_open()
                if not started:
                    self._require_field()
                    if version is None:
                        version = self._world.version
                    elif self._world.version != version:
                        raise _Stale
                    started = True
                elif self._world.version != version:
                    raise Interrupted(f"{what}: stopped, the session was changed meanwhile")
                if work(self._field):
                    self._finish(status=not self.playing if status is None else status)
                    return
                if time.monotonic() - published > PUBLISH_SECONDS:
                    self._publish(frame=False)
                    published = time.monotonic()
            if cancel is not None and cancel.is_set():
                raise Cancelled(f"{what}: cancelled")
            self.lock.handover()

    def step(self, n: int = 1, *, cancel: threading.Event | None = None) -> int:
        """Advance the field ``n`` ticks (one frame to listeners at the end); the new tick."""
        n = self._check_ticks("ticks", n)
        left = [n]

        def work(field) -> bool:
            deadline = time.monotonic() + CHUNK_SECONDS
            while left[0] > 0:
                field.step()
                left[0] -= 1
                self._note_reached()
                if time.monotonic() > deadline:
                    break
            return left[0] == 0

        self._chunked(work, what="ticks", cancel=cancel)
        return self.tick

    def run(self, max_ticks: int | None = None, *, cancel: threading.Event | None = None) -> bool:
        """Tick until the start neuron fires (docs/design.md §1.2 stop rule) — after an edit, in the
        field that is right again (``settled``); False if it never does within
        ``max_ticks`` (default: until it provably cannot)."""
        if max_ticks is not None:
            max_ticks = self._check_ticks("max_ticks", max_ticks)
        while True:  # the limit depends on the world: recompute it if the world changed
            self._check_open()
            world = self._world
            if world.goal is None:
                self._require_field()
            start = world.start
            if start is None:
                raise ValueError("start: the session has no start; set one first (PATCH start)")
            limit = max_ticks if max_ticks is not None else _tick_limit(world)
            try:
                return self._run(start, limit, world.version, cancel)
            except _Stale:
                continue

    def _run(self, start, limit: int, version: int, cancel) -> bool:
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
                self._note_reached()
            return state["fired"] or state["left"] <= 0

        self._chunked(work, what="max_ticks", cancel=cancel, status=True, version=version)
        return state["fired"]

    def _tick(self) -> None:
        """One tick of the ticker thread."""
        with self.lock:
            walking = self._robot_walking()
            if not (self.playing or walking) or self.closed or self._field is None:
                self.playing = False
                self._ticker.stop()
                return
            try:
                self._field.step()
                self._note_reached()
                self._movers_tick()
                self._robot_tick()
                self._publish(frame=True)
            except Exception as exc:  # never let the thread die silently
                log.exception("session %s: tick failed", self.id)
                self.playing = False
                self._ticker.stop()
                self._emit(wire.error_event(f"tick: {exc}"))

    def play(self, fps: float | None = None) -> None:
        """Tick ``fps`` times a second (1..120) on the session's ticker thread."""
        with self.lock:
            self._check_open()
            self._require_field()
            if fps is not None:
                fps = float(fps)
                if not (wire.MIN_FPS <= fps <= wire.MAX_FPS):
                    raise ValueError(f"fps: must be a number from 1 to 120, got {fps}")
                self.fps = fps
            self.playing = True
            self._ticker.start(self.fps)
            self._emit(self.status())

    def pause(self) -> None:
        """Stop ticking (the field keeps its state)."""
        with self.lock:
            was = self.playing
            self.playing = False
            if not self._robot_walking():  # a walking robot keeps the field running
                self._ticker.stop()
            if was and not self.closed:
                self._emit(self.status())


def _tick_limit(world) -> int:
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
