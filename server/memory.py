"""The server's memory: freed pages back to the OS, the start-up heap out of the collector.

A 2048² session holds ~50 MiB of arrays; glibc serves blocks that size from its heaps once
its mmap threshold has grown, and keeps freed heap pages, so deleting sessions never
lowered the server's RSS. ``malloc_trim(0)`` returns every free page of every arena.

The modules a server imports (numba, FastAPI, pydantic, viser) and the kernels it compiles
leave millions of objects that live as long as the process; every full collection of the
cycle collector walks them all, holding the GIL: 0.1 s on a quiet machine, up to ~2 s on a
busy one (measured under /api/plan load), and every request waits. :func:`freeze_heap`
moves them out of the collector's sight (``gc.freeze``) once started.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import gc
import logging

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
