"""How a session's parts hear of each other and the world hears of the session: the edits
its parts react to (:class:`Edited` on a :class:`Hub`), its listeners (websocket viewers,
the 3-D scene) and the lock that long work hands over between its chunks."""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

log = logging.getLogger("neurofield.server")

Event = bytes | dict
Listener = Callable[[Event], None]
HANDOVER_SECONDS = 0.05  # [s] the longest long work waits for others to take the lock


class TurnLock:
    """A re-entrant lock that long work hands over between its chunks.

    Python's locks are not fair: a thread that releases a lock and takes it again at once
    can starve the others. ``handover()`` (called by the worker with the lock released)
    waits until every thread that was waiting has had its turn.
    """

    def __init__(self) -> None:
        self._lock = threading.RLock()
        self._count = threading.Lock()
        self._waiting = 0

    def acquire(self, blocking: bool = True, timeout: float = -1) -> bool:
        if self._lock.acquire(blocking=False):
            return True
        if not blocking:
            return False
        with self._count:
            self._waiting += 1
        try:
            return self._lock.acquire(True, timeout)
        finally:
            with self._count:
                self._waiting -= 1

    def release(self) -> None:
        self._lock.release()

    def __enter__(self) -> TurnLock:
        self.acquire()
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    def handover(self) -> None:
        """Let the threads waiting for the lock take it (call without holding it)."""
        deadline = time.monotonic() + HANDOVER_SECONDS
        while self._waiting and time.monotonic() < deadline:
            time.sleep(0.0005)


class Listeners:
    """Functions called with every event of a session, in order (under the session's lock).

    ``viewer=True`` entries (websocket viewers) are counted by :attr:`viewers`; a session
    with viewers is never evicted as idle.
    """

    def __init__(self, session_id: str) -> None:
        self._session_id = session_id
        self._entries: list[tuple[Listener, bool]] = []

    def add(self, fn: Listener, *, viewer: bool) -> tuple[Listener, bool]:
        entry = (fn, viewer)
        self._entries.append(entry)
        return entry

    def remove(self, entry: tuple[Listener, bool]) -> None:
        if entry in self._entries:
            self._entries.remove(entry)

    def clear(self) -> None:
        self._entries.clear()

    @property
    def viewers(self) -> int:
        return sum(1 for _, viewer in list(self._entries) if viewer)

    def __bool__(self) -> bool:
        return bool(self._entries)

    def emit(self, event: Event) -> None:
        for fn, _ in list(self._entries):
            try:
                fn(event)
            except Exception:  # a broken listener must never break the session
                log.exception("session %s: listener failed", self._session_id)


@dataclass(frozen=True)
class Edited:
    """The session's world was replaced: ``old`` before, ``new`` after (a paint, a goal
    moved, a new grid, ...; not a plain restart of the wave)."""

    old: Any  # World
    new: Any


class Hub:
    """The session's parts subscribe to its edits; the session publishes each one, with its
    lock held, to every part in the order they subscribed, before its listeners hear of it.

    A part must not keep a reference to the session (a deleted session is freed without
    the cyclic GC): what a part needs comes with the event or the call.
    """

    def __init__(self) -> None:
        self._subscribers: list[Callable[[Edited], None]] = []

    def subscribe(self, fn: Callable[[Edited], None]) -> None:
        self._subscribers.append(fn)

    def publish(self, event: Edited) -> None:
        for fn in self._subscribers:
            fn(event)
