"""The thread that ticks a playing session ``fps`` times a second, and the part of a session
that plays it (:class:`Player`)."""

from __future__ import annotations

import threading
import time
import weakref
from collections.abc import Callable

from neurofield.server.wire import MAX_FPS, MIN_FPS

BACKLOG_PERIODS = 5  # this far behind the schedule, drop the backlog instead of bursting


class Ticker:
    """Calls ``tick()`` on its own daemon thread ``fps`` times a second until :meth:`stop`
    (the session's field, and later its robot, advance in ``tick``; ``tick`` calls
    ``stop`` itself when there is nothing left to do). Safe from any thread."""

    def __init__(self, tick: Callable[[], None], *, name: str) -> None:
        # A weak reference: the session holds its ticker, and a strong one back would make
        # a cycle that only the cyclic GC frees (a dropped 2048² session is tens of MiB).
        self._tick = weakref.WeakMethod(tick) if hasattr(tick, "__self__") else lambda: tick
        self._name = name
        self._period = 1.0 / 30.0
        self._running = False
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    @property
    def running(self) -> bool:
        return self._running

    def start(self, fps: float) -> None:
        """Tick ``fps`` times a second from now on (a running ticker changes its rate)."""
        with self._lock:
            self._period = 1.0 / float(fps)
            self._running = True
            self._wake.set()
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._loop, name=self._name, daemon=True)
                self._thread.start()

    def stop(self) -> None:
        """Stop after the current tick (returns at once; see :meth:`join`)."""
        self._running = False
        self._wake.set()

    def join(self, timeout: float = 5.0) -> None:
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout)

    def _loop(self) -> None:
        due = time.monotonic()
        while True:
            with self._lock:  # start() sees either a live loop or no thread, never between
                if not self._running:
                    self._thread = None
                    return
            tick = self._tick()
            if tick is None:  # the session is gone
                self._running = False
                continue
            tick()
            del tick
            period = self._period
            due += period
            now = time.monotonic()
            if due < now - BACKLOG_PERIODS * period:
                due = now
            self._wake.wait(max(0.0, due - now))
            self._wake.clear()


class Player:
    """Whether a session plays, how fast, and the :class:`Ticker` that plays it (a walking
    robot keeps it ticking too). Every method runs with the session's lock held."""

    def __init__(self, tick: Callable[[], None], *, name: str) -> None:
        self.playing = False
        self.fps = 30.0
        self._ticker = Ticker(tick, name=name)

    def play(self, fps: float | None = None) -> None:
        """Tick ``fps`` times a second (1..120; None: as before)."""
        if fps is not None:
            fps = float(fps)
            if not (MIN_FPS <= fps <= MAX_FPS):
                raise ValueError(f"fps: must be a number from 1 to 120, got {fps}")
            self.fps = fps
        self.playing = True
        self._ticker.start(self.fps)

    def pause(self, *, keep_ticking: bool) -> bool:
        """Stop playing (the ticker runs on with ``keep_ticking``); whether it played."""
        was = self.playing
        self.playing = False
        if not keep_ticking:
            self._ticker.stop()
        return was

    def stop(self) -> None:
        """Stop playing and ticking."""
        self.playing = False
        self._ticker.stop()

    def keep_ticking(self) -> None:
        """Tick at ``fps`` even while not playing (a robot walks)."""
        self._ticker.start(self.fps)

    def join(self, timeout: float = 5.0) -> None:
        self._ticker.join(timeout)
