"""Work that must not run on the event loop: worker threads, bounded, cancellable.

- :func:`planned` runs a plan in the app's ``plan_pool`` (created in the lifespan: a
  thread per core but one; plans over ``settings.big_plan_work`` continue in the
  one-thread ``big_plan_pool`` and stop when their client goes), a plain FIFO executor:
  a thread that finishes a plan takes the next one queued without going to sleep, and
  one wake-up of the loop carries many answers, where a limiter in front of the pool
  cost every request two thread wake-ups (on a busy machine the biggest share of a small
  plan's CPU); a queued plan whose request is cancelled (the server stopping) never
  starts;
- :func:`heavy` runs a CPU-heavy function (decoding an upload, encoding a big LTA) in a
  worker thread under the app's ``heavy_limiter`` (created in the lifespan: one per core),
  so a burst of them queues instead of starving everything else of the GIL and the pool.
- :func:`until_done_or_gone` runs long session work (``step``, ``run``) in a thread and
  sets its ``cancel`` event when the client disconnects, so the work stops with it.
"""

from __future__ import annotations

import asyncio
import os
import threading
from concurrent.futures import Future, ThreadPoolExecutor
from functools import partial

import anyio
import orjson
from fastapi import Request, Response
from fastapi.responses import StreamingResponse
from neurofield.server.errors import Cancelled

from neurofield import core

DISCONNECT_POLL_SECONDS = 0.25


class Lane:
    """A FIFO thread pool that counts the plans it runs and holds (``/api/health``)."""

    def __init__(self, workers: int, name: str) -> None:
        self.pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix=name)
        self._lock = threading.Lock()
        self.running = 0
        self.queued = 0

    @property
    def _max_workers(self) -> int:
        return self.pool._max_workers

    @property
    def _shutdown(self) -> bool:
        return self.pool._shutdown

    def submit(self, fn) -> Future:
        with self._lock:
            self.queued += 1

        def work():
            with self._lock:
                self.queued -= 1
                self.running += 1
            try:
                return fn()
            finally:
                with self._lock:
                    self.running -= 1

        future = self.pool.submit(work)
        future.add_done_callback(self._unqueue_if_cancelled)
        return future

    def _unqueue_if_cancelled(self, future: Future) -> None:
        if future.cancelled():  # it never started
            with self._lock:
                self.queued -= 1

    def counts(self) -> dict[str, int]:
        with self._lock:
            return {"running": self.running, "queued": self.queued}

    def shutdown(self, **kwargs) -> None:
        self.pool.shutdown(**kwargs)


class BigWork:
    """What a function in the plan pool returns when its plan is too big to run there:
    ``run()`` does the rest in the big lane (``settings.big_plan_work``)."""

    def __init__(self, run) -> None:
        self.run = run


def in_its_lane(work: int, settings, run):
    """``run()`` here (the small lane), or a :class:`BigWork` for the big lane past
    ``settings.big_plan_work`` (``planning.check_work`` counts ``work``)."""
    return BigWork(run) if work > settings.big_plan_work else run()


async def planned(request: Request, fn, /, *args, **kwargs):
    """``fn(*args, **kwargs)`` in the plan pool, in arrival order (see :func:`in_plan_pool`)."""
    return await in_plan_pool(request.app, fn, *args, gone=request.is_disconnected, **kwargs)


async def in_plan_pool(app, fn, /, *args, gone=None, **kwargs):
    """:func:`planned` for ``app`` itself (``server.fastplan`` has no ``Request``).

    ``fn`` runs in the small lane (``app.state.plan_pool``); when it returns a
    :class:`BigWork`, its ``run`` follows in the big lane (``app.state.big_plan_pool``, one
    at a time), so small plans never queue behind big ones. A big plan is watched: once
    ``gone()`` (an async callable) says the client left, it never starts, or stops at its
    next check (``core.cancel_when``: before each engine run and each start), and
    :class:`~server.errors.Cancelled` is raised."""
    out = await asyncio.wrap_future(app.state.plan_pool.submit(partial(fn, *args, **kwargs)))
    if not isinstance(out, BigWork):
        return out
    return await in_big_lane(app, out.run, gone=gone)


async def in_big_lane(app, run, /, *, gone=None):
    """``run()`` in the big lane (``app.state.big_plan_pool``, one at a time), watched:
    once ``gone()`` (an async callable) says the client left, it never starts, or stops
    at its next check (``core.cancel_when``), and :class:`~server.errors.Cancelled` is
    raised."""
    loop = asyncio.get_running_loop()
    cancel = threading.Event()

    def watched():
        with core.cancel_when(cancel):
            return run()

    future = app.state.big_plan_pool.submit(watched)
    waiting = asyncio.wrap_future(future, loop=loop)
    try:
        while True:
            done, _ = await asyncio.wait({waiting}, timeout=DISCONNECT_POLL_SECONDS)
            if done:
                break
            if gone is not None and await gone():
                cancel.set()
                future.cancel()  # never starts if still queued
                break
        try:
            return await waiting
        except (core.PlanCancelled, asyncio.CancelledError):
            raise Cancelled("plan: the client went away; the plan was stopped") from None
    finally:
        cancel.set()  # also when this request itself is cancelled (server stopping)


def plan_pool(workers: int | None = None, name: str = "plan") -> Lane:
    """The small plans' lane of :func:`in_plan_pool`: a thread per core but one (the event
    loop keeps one: reading requests, writing answers), and at least two.  On 2 cores under
    16 clients (benchmarks/bench_plan_load.py) a quiet machine gave two threads p99 < 50 ms
    in 5 of 5 runs in three of five invocations (median p99 39-58 ms) and one thread in
    none of four (53-55 ms); on a machine busy with other work one thread did better (the
    loop and two plan threads fight for the GIL and the cores)."""
    if workers is None:
        workers = max(2, (os.cpu_count() or 1) - 1)
    return Lane(workers, name)


async def heavy(request: Request, fn, /, *args, **kwargs):
    """``fn(*args, **kwargs)`` in a worker thread, at most one per core at once."""
    limiter = request.app.state.heavy_limiter
    return await anyio.to_thread.run_sync(partial(fn, *args, **kwargs), limiter=limiter)


async def until_done_or_gone(request: Request, fn, /, *args, **kwargs):
    """``fn(*args, cancel=event, **kwargs)`` in a worker thread; ``event`` is set when the
    client goes away before it returns (``fn`` then raises and nobody hears it)."""
    cancel = threading.Event()
    limiter = request.app.state.long_limiter
    work = asyncio.ensure_future(
        anyio.to_thread.run_sync(partial(fn, *args, cancel=cancel, **kwargs), limiter=limiter)
    )
    try:
        while True:
            done, _ = await asyncio.wait({work}, timeout=DISCONNECT_POLL_SECONDS)
            if done:
                return work.result()
            if not cancel.is_set() and await request.is_disconnected():
                cancel.set()
    finally:
        cancel.set()  # also when this request itself is cancelled (server stopping)


def json_bytes(data, model=None) -> bytes:
    """Plain JSON data encoded once, in the worker thread that built it; through ``model``
    (the route's ``response_model``: its defaults filled in) when given."""
    if model is not None:
        return model.model_validate(data).model_dump_json().encode()
    # orjson: compact like json.dumps(separators=(",", ":")), numpy scalars and arrays as
    # numbers, ~10x faster on a plan's path; non-finite floats (which plain JSON cannot
    # carry) become null
    return orjson.dumps(data, option=orjson.OPT_SERIALIZE_NUMPY)


JSON = "application/json"


def json_response(body: bytes | list[bytes], *, status_code: int = 200) -> Response:
    """A response from :func:`json_bytes` (the route's ``response_model`` documents it);
    a list of pieces (``wire.with_lta``) goes out piece by piece, each write small."""
    if isinstance(body, list):
        return StreamingResponse(_pieces(body), status_code=status_code, media_type=JSON)
    return Response(body, status_code=status_code, media_type=JSON)


async def _pieces(pieces: list[bytes]):
    pieces.reverse()
    while pieces:
        yield pieces.pop()  # a piece sent is a piece freed
