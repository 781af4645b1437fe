"""The server's memory: freed pages back to the OS, the start-up heap out of the collector.

A 2048² session holds ~50 MiB of arrays; glibc serves blocks that size from its heaps once
its mmap threshold has grown, and keeps freed heap pages, so deleting sessions never
lowered the server's RSS. ``malloc_trim(0)`` returns every free page of every arena.

The modules a server imports (numba, FastAPI, pydantic, viser) and the kernels it compiles
leave millions of objects that live as long as the process; every full collection of the
cycle collector walks them all, holding the GIL: 0.1 s on a quiet machine, up to ~2 s on a
busy one (measured under /api/plan load), and every request waits. :func:`freeze_heap`
moves them out of the collector's sight (``gc.freeze``) once started.

What the collector must free, though, can then wait long for it: a 3-D viewer's view,
panel and scene handles (ours and viser's) are cycles of ~250 KiB, and viewer after viewer
stayed (issue 25: 600 abrupt viewers, +90 MiB and growing). :func:`collect_soon` runs a
full collection and a trim a little after such a release, one for a whole burst of them
(a collection holds the GIL: ~30 ms on a quiet machine).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import gc
import logging
import threading
import time

log = logging.getLogger("neurofield.server")


@functools.cache
def _malloc_trim():
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        return libc.malloc_trim
    except (OSError, AttributeError):  # not glibc: nothing to do
        return None


def release_freed_memory() -> bool:
    """Return the C heap's free pages to the OS; whether it could (glibc only)."""
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)  # ctypes releases the GIL for the call
    return True


COLLECT_DELAY_SECONDS = 1.0  # collect_soon: a collection starts at least this after a call
COLLECT_MAX_WAIT_SECONDS = 5.0  # ... and at most this after the first call it serves
_collect_lock = threading.Lock()
_collect_asked: float | None = None  # when the newest call not served yet came
_collector: threading.Thread | None = None


def collect_soon() -> None:
    """A full collection and :func:`release_freed_memory`, in a thread of its own, at
    least ``COLLECT_DELAY_SECONDS`` from now (so the caller's own frames are gone by then):
    calls close together share one pass, and a steady stream of calls still gets one every
    ``COLLECT_MAX_WAIT_SECONDS``."""
    global _collect_asked, _collector
    with _collect_lock:
        _collect_asked = time.monotonic()
        if _collector is None:
            _collector = threading.Thread(target=_collect_loop, name="collect-soon", daemon=True)
            _collector.start()


def _collect_loop() -> None:
    global _collect_asked, _collector
    first = time.monotonic()
    while True:
        with _collect_lock:
            if _collect_asked is None:
                _collector = None
                return
            now = time.monotonic()
            due = min(_collect_asked + COLLECT_DELAY_SECONDS, first + COLLECT_MAX_WAIT_SECONDS)
            if now >= due and now - _collect_asked >= COLLECT_DELAY_SECONDS:
                _collect_asked = None  # every call so far is served by this pass
        if now < due:
            time.sleep(due - now)
            continue
        first = time.monotonic()
        gc.collect()
        release_freed_memory()


def trim_after_deletes(event: dict) -> None:
    """A ``SessionManager`` listener: trim once a session is deleted."""
    if event.get("type") == "deleted":
        release_freed_memory()


def freeze_heap() -> int:
    """Collect garbage, then keep every object alive now out of later collections; the
    number of objects frozen so far. Undone by :func:`thaw_heap`."""
    gc.collect()
    gc.freeze()
    return gc.get_freeze_count()


def thaw_heap() -> None:
    """Give the frozen objects back to the collector (an app's lifespan ending)."""
    gc.unfreeze()
