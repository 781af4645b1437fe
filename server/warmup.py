"""The kernels' warm-up at start-up: ``core.warm_up`` in a thread of its own.

Numba compiles a kernel on its first call (or loads it from the cache), which would land
on a user's first plan: tens of seconds from a cold cache.  The lifespan starts
:class:`WarmUp` before the server accepts connections; ``/api/health`` answers 503
(``"warming"``) until the kernels of the usual plans are ready (``core._warm.GROUPS``:
"plan"), then the rest (other metrics, costs, N-D; the field's for sessions) follow while
the server already answers.
"""

from __future__ import annotations

import logging
import threading

from neurofield import core

log = logging.getLogger("neurofield.warmup")


class WarmUp:
    """``core.warm_up`` group by group in a daemon thread; ``seconds[group]`` once done;
    ``on_done()`` (when given) runs in that thread just before the last group shows done."""

    def __init__(
        self, groups=("plan", "more", "field"), *, enabled: bool = True, on_done=None
    ) -> None:
        self.groups = tuple(groups)
        self.on_done = on_done
        self.seconds: dict[str, float | None] = {g: None for g in self.groups}
        self.error: str | None = None
        self._done = {g: threading.Event() for g in self.groups}
        self._thread = None
        if not enabled:  # nothing to wait for: the first calls compile
            self.seconds = {}
            for event in self._done.values():
                event.set()

    def start(self) -> WarmUp:
        if self._thread is None and not all(e.is_set() for e in self._done.values()):
            self._thread = threading.Thread(target=self._run, name="warm-up", daemon=True)
            self._thread.start()
        return self

    def _run(self) -> None:
        for i, group in enumerate(self.groups):
            seconds = None
            try:
                seconds = core.warm_up((group,))[group]
                log.info("warm-up: %s kernels ready in %.1f s", group, seconds)
            except Exception as exc:  # pragma: no cover - a kernel that fails to compile
                # would fail the user's call the same way; do not hold /api/health forever
                self.error = f"{group}: {exc!r}"
                log.exception("warm-up of the %s kernels failed", group)
            finally:
                # on_done (a full collection) before the last group shows as done, so
                # whoever waits for the whole warm-up also waits for it
                if i == len(self.groups) - 1 and self.on_done is not None:
                    try:
                        self.on_done()
                    except Exception:  # pragma: no cover - never holds /api/health back
                        log.exception("after the warm-up")
                self.seconds[group] = seconds
                self._done[group].set()

    def ready(self, group: str = "plan") -> bool:
        event = self._done.get(group)
        return event is None or event.is_set()

    def wait(self, group: str = "plan", timeout: float | None = None) -> bool:
        event = self._done.get(group)
        return event is None or event.wait(timeout)
