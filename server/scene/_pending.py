"""Work a client view still has to do, recorded by any thread, done by the view's worker.

Session events (with the session's lock held), viser's GUI and pointer callbacks (its
thread pool) and the manager's listener only *record* what changed into the view's
:class:`Inbox`; the worker swaps the whole :class:`Pending` out under the lock and folds it
into its own backlog, so only one thread ever touches the scene handles.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, fields

FLEET_KEEP = 8  # fleet (and car) events a view keeps unshown (older steps are superseded)
KEPT_IN_ORDER = ("fleet_events", "car_events")


@dataclass
class Pending:
    """One batch of work. Flags add up; for the frame, the plan and the session wanted,
    the newest wins."""

    attach: bool = False  # (re)attach to ``want`` (None: the newest session)
    want: str | None = None
    options: bool = False  # the session dropdown's options changed
    mode: bool = False  # the edit mode changed: re-install the drag callbacks
    pause: bool = False  # the wave reached the start while this view played it
    rebuild: bool = False  # the session was reset: rebuild the field from its state
    frame: bytes | None = None  # the newest binary STA frame not yet shown
    surface: bool = False  # the LTA changed: re-read the heights
    path_event: dict | None = None  # a plan to walk
    robot_event: dict | None = None  # the session's robot moved or changed state
    movers: list | None = None  # the session's moving obstacles moved (None: no news)
    fleet_events: list | None = None  # the session's fleet events, in order (None: none)
    car_events: list | None = None  # the session's car events, in order (None: none)
    info: bool = False  # the panel's info text is stale
    params: bool = False  # the session's params may differ from the panel
    message: str | None = None  # a new line for the panel (None: keep the current one)
    slice: int | None = None  # 3-D sessions: the cut the slider asks for (show z <= slice)

    def absorb(self, newer: Pending) -> None:
        """Fold ``newer`` (recorded after this batch) into this one."""
        for f in fields(self):
            value = getattr(newer, f.name)
            if f.name in KEPT_IN_ORDER:
                if value:
                    kept = [*(getattr(self, f.name) or []), *value][-FLEET_KEEP:]
                    setattr(self, f.name, kept)
                continue
            if isinstance(value, bool):
                setattr(self, f.name, getattr(self, f.name) or value)
            elif value is not None:
                setattr(self, f.name, value)
        if newer.attach:
            self.want = newer.want
        if newer.rebuild and newer.path_event is None:
            self.path_event = None  # a reset after the plan: that path is gone

    def busy(self) -> bool:
        """Something left that the worker must come back for soon (throttled updates)."""
        return self.frame is not None or self.surface


class Inbox:
    """The :class:`Pending` of one view, behind a lock, with a wake-up event."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.wake = threading.Event()
        self._pending = Pending()

    def record(self, **changes) -> None:
        """Add work (``Pending`` field names); wakes the worker."""
        with self.lock:
            self.note(**changes)
        self.wake.set()

    def note(self, **changes) -> None:
        """:meth:`record` for a caller that already holds ``lock`` (no wake-up)."""
        p = self._pending
        for name, value in changes.items():
            if not hasattr(p, name):
                raise AttributeError(f"Pending has no field {name!r}")
            setattr(p, name, value)

    def take(self) -> Pending:
        """Everything recorded so far; the inbox starts empty again."""
        with self.lock:
            out, self._pending = self._pending, Pending()
        return out

    def record_event(self, event, *, we_play: bool) -> None:
        """What a session event (a listener's: the session's lock is held) leaves to do;
        ``we_play``: this view plays the session, so it pauses when the wave arrives."""
        with self.lock:
            if isinstance(event, bytes | bytearray):
                # frames are immutable bytes (server.wire.Frame): keep it, no 2 MiB copy
                frame = event if isinstance(event, bytes) else bytes(event)
                self.note(frame=frame, surface=True, info=True)
            else:
                kind = event.get("type")
                if kind in ("reset", "edit"):  # edit: the field goes on, on a new grid
                    self.note(rebuild=True, path_event=None, info=True)
                elif kind == "path":
                    self.note(path_event=event)
                elif kind == "robot":
                    self.note(robot_event=event)
                elif kind == "movers":
                    self.note(movers=list(event.get("movers") or []))
                elif kind in ("fleet", "car"):  # every one, in order: a step needs the plan
                    name = f"{kind}_events"
                    kept = [*(getattr(self._pending, name) or []), event][-FLEET_KEEP:]
                    setattr(self._pending, name, kept)
                elif kind == "reached":
                    self.note(info=True, pause=we_play)
                elif kind == "status":
                    self.note(info=True)
                elif kind == "error":
                    self.note(message=str(event.get("detail", "")), info=True)
                elif kind == "closed":  # deleted, evicted or the server stopping
                    self.note(attach=True, want=None, info=True)
        self.wake.set()
