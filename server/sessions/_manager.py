"""All sessions of the process: creation within the limits, lookup, idle eviction."""

from __future__ import annotations

import contextlib
import logging
import secrets
import threading
import time
from collections.abc import Callable

from neurofield.core.maps import DEFAULT_MAX_CELLS
from neurofield.server import planning
from neurofield.server.constants import DEFAULT_MAX_STEP_TICKS
from neurofield.server.errors import LimitReached, NotFound
from neurofield.server.sessions._arm import ArmSession, arm_world
from neurofield.server.sessions._session import Session
from neurofield.server.sessions._world import World, new_world

log = logging.getLogger("neurofield.server")


class SessionManager:
    """All sessions of the process, with limits and idle eviction (thread-safe)."""

    def __init__(
        self,
        *,
        max_sessions: int = 32,
        max_cells: int = DEFAULT_MAX_CELLS,
        ttl_seconds: float = 3600.0,
        max_step_ticks: int = DEFAULT_MAX_STEP_TICKS,
    ) -> None:
        self.max_sessions = max_sessions
        self.max_cells = max_cells
        self.ttl_seconds = ttl_seconds
        self.max_step_ticks = max_step_ticks
        self._lock = threading.RLock()
        self._sessions: dict[str, Session] = {}
        self._listeners: list[Callable[[dict], None]] = []
        self._janitor: threading.Thread | None = None
        self._stop = threading.Event()

    def create(
        self,
        free,
        start=None,
        goal=None,
        params: dict | None = None,
        *,
        periodic=False,
        cost=None,
        frame=None,
        unknown=None,
    ) -> Session:
        """A new session on a 2-D or 3-D grid, ``periodic`` wrapping all axes (True) or
        those flagged, ``goal`` one cell or a list of cells, ``cost`` a cost layer
        (``server.costs``) or None, ``frame`` its world frame (``server.world.Frame``, 2-D)
        or None, ``unknown`` the cells the map's file left unknown (bool) or None
        (ValueError naming the field, TooLarge, LimitReached)."""
        world = new_world(
            free,
            start,
            goal,
            params,
            periodic=periodic,
            cost=cost,
            max_cells=self.max_cells,
            frame=frame,
            unknown=unknown,
        )
        return self._add(Session, world)

    def create_arm(self, state, params: dict | None = None) -> Session:
        """A new arm session on a checked ``server.sessions._arm.ArmState``."""
        params = planning.merge_params(None, params)
        planning.check_params(params)
        return self._add(ArmSession, arm_world(state, params))

    def _add(self, kind: type[Session], world: World) -> Session:
        with self._lock:
            if len(self._sessions) >= self.max_sessions:
                raise LimitReached(
                    f"sessions: the limit of {self.max_sessions} sessions is reached; "
                    "delete one first"
                )
            session_id = secrets.token_urlsafe(16)
            session = kind(
                session_id,
                world,
                max_cells=self.max_cells,
                max_step_ticks=self.max_step_ticks,
            )
            self._sessions[session_id] = session
        self._notify({"type": "created", "id": session_id})
        return session

    def get(self, session_id: str) -> Session:
        """The session (``NotFound``, a KeyError, when unknown); marks it as used."""
        with self._lock:
            session = self._sessions.get(session_id)
        if session is None:
            raise NotFound(f"session: no session with id {session_id!r}")
        session.touch()
        return session

    def list(self) -> list[Session]:
        with self._lock:
            return sorted(self._sessions.values(), key=lambda s: s.created)

    def __len__(self) -> int:
        with self._lock:
            return len(self._sessions)

    def delete(self, session_id: str, *, reason: str = "deleted") -> None:
        with self._lock:
            session = self._sessions.pop(session_id, None)
        if session is None:
            raise NotFound(f"session: no session with id {session_id!r}")
        session.close(reason)
        self._notify({"type": "deleted", "id": session_id})

    def add_listener(self, fn: Callable[[dict], None]) -> Callable[[], None]:
        """Call ``fn({"type": "created"|"deleted", "id"})``; returns a remover."""
        with self._lock:
            self._listeners.append(fn)

        def remove() -> None:
            with self._lock:
                if fn in self._listeners:
                    self._listeners.remove(fn)

        return remove

    def _notify(self, event: dict) -> None:
        with self._lock:
            listeners = list(self._listeners)
        for fn in listeners:
            try:
                fn(event)
            except Exception:
                log.exception("session manager listener failed")

    def evict_idle(self, now: float | None = None) -> list[str]:
        """Delete sessions nobody used or watched for ``ttl_seconds``; their ids."""
        now = time.monotonic() if now is None else now
        idle = [
            s.id for s in self.list() if s.viewers == 0 and now - s.last_active > self.ttl_seconds
        ]
        for session_id in idle:
            with contextlib.suppress(KeyError):
                self.delete(session_id, reason="evicted after being idle")
        return idle

    def start_janitor(self, interval: float) -> None:
        """Evict idle sessions every ``interval`` seconds on a daemon thread."""

        def loop() -> None:
            while not self._stop.wait(interval):
                try:
                    self.evict_idle()
                except Exception:
                    log.exception("eviction failed")

        self._janitor = threading.Thread(target=loop, name="session-janitor", daemon=True)
        self._janitor.start()

    def close(self) -> None:
        """Stop the janitor and every session."""
        self._stop.set()
        for session in self.list():
            with contextlib.suppress(KeyError):
                self.delete(session.id, reason="closed (server stopping)")
        if self._janitor is not None:
            self._janitor.join(timeout=5)
