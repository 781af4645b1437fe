"""What the session's fleet and car share: a state that readers (the session's summary,
without the lock) see as whole values only, and the events that say it changed."""

from __future__ import annotations


class Walker:
    """A session part walking a plan (``None`` until set). Every method runs with the
    session's lock. Subclasses name their state's class and their wire event builder
    ``event(reason, json, tick)``."""

    event = None  # e.g. staticmethod(wire.fleet_event)

    def __init__(self, emit) -> None:
        self._state = None
        self._json: dict | None = None  # the state's JSON, a new dict after every change
        self._emit = emit  # the session's listeners
        self._tick = 0  # the field's tick, for the events

    @property
    def state(self):
        return self._state

    @state.setter
    def state(self, state) -> None:
        self._state = state
        self._changed()

    def _changed(self) -> None:
        self._json = None if self._state is None else self._state.json()

    def json(self) -> dict | None:
        return self._json

    def clear(self, tick: int) -> None:
        if self.state is not None:
            self.state = None
            self._emit(self.event("cleared", None, tick))

    def _event(self, reason: str) -> None:
        self._emit(self.event(reason, self.json(), self._tick))
