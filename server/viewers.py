"""A websocket viewer: a bounded outbox where the newest STA frame wins.

The ticker thread (or any thread that changes a session) pushes events; the viewer's own
asyncio task sends them. Consecutive frames coalesce to the newest one, so a viewer that
reads slowly (or never) only ever holds a few messages and never slows anyone else. A
viewer whose sending has been stuck for ``stall_seconds`` (its client reads nothing) is
reported by :meth:`Viewer.watch`, and the stream drops it.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import threading
import time
from collections import deque

from fastapi import WebSocket
from neurofield.server import wire


class Viewer:
    """Outbox of one websocket connection (``push`` from any thread, ``pump`` on the loop)."""

    def __init__(
        self,
        loop: asyncio.AbstractEventLoop,
        *,
        maxlen: int = 64,
        stall_seconds: float = 30.0,
        frames: str = "full",
    ) -> None:
        if frames not in wire.FRAME_ENCODINGS:
            raise ValueError(
                f"frames: expected one of {', '.join(wire.FRAME_ENCODINGS)}, got {frames!r}"
            )
        self.loop = loop
        # "delta": frames go out as deltas from the last ones this viewer got (server.wire)
        self.encoder = wire.DeltaEncoder() if frames == "delta" else None
        self.frame_bytes = 0  # bytes of the frames sent so far (as sent)
        self.frames_sent = 0
        self.maxlen = maxlen
        self.stall_seconds = stall_seconds
        self.dropped_frames = 0
        self._sending_since: float | None = None  # a batch is being sent since then
        self._items: deque[bytes | dict] = deque()
        self._lock = threading.Lock()
        self._ready = asyncio.Event()
        self._signalled = False

    def push(self, event: bytes | dict) -> None:
        with self._lock:
            items = self._items
            if isinstance(event, bytes) and items and isinstance(items[-1], bytes):
                items[-1] = event  # newest frame wins
                self.dropped_frames += 1
            else:
                items.append(event)
                if len(items) > self.maxlen:
                    self._drop_one()
            if self._signalled:
                return
            self._signalled = True
        with contextlib.suppress(RuntimeError):  # the loop is gone: the viewer is closing
            self.loop.call_soon_threadsafe(self._ready.set)

    def _drop_one(self) -> None:
        # Frames are the cheapest to lose (the next one replaces them); then old statuses.
        for kind in (bytes, "status"):
            for i, item in enumerate(self._items):
                if (kind is bytes and isinstance(item, bytes)) or (
                    isinstance(item, dict) and item.get("type") == kind
                ):
                    del self._items[i]
                    if kind is bytes:
                        self.dropped_frames += 1
                    return
        self._items.popleft()

    def _drain(self) -> list[bytes | dict]:
        with self._lock:
            items = list(self._items)
            self._items.clear()
            self._signalled = False
        return items

    def stalled_for(self, now: float | None = None) -> float:
        """Seconds the current send has been stuck (0 when nothing is being sent)."""
        since = self._sending_since
        return 0.0 if since is None else (time.monotonic() if now is None else now) - since

    async def watch(self) -> None:
        """Return once sending has been stuck for ``stall_seconds``."""
        while self.stalled_for() < self.stall_seconds:
            await asyncio.sleep(min(1.0, self.stall_seconds / 4))

    async def pump(self, websocket: WebSocket) -> None:
        """Send queued events until the connection or the session ends."""
        try:
            while True:
                await self._ready.wait()
                self._ready.clear()
                self._sending_since = time.monotonic()
                for item in self._drain():
                    if isinstance(item, bytes):
                        if self.encoder is not None:
                            item = self.encoder.encode(item)
                        self.frames_sent += 1
                        self.frame_bytes += len(item)
                        await websocket.send_bytes(item)
                    else:
                        await websocket.send_text(json.dumps(item))
                        if item.get("type") == "closed":
                            await websocket.close(code=1001, reason="session closed")
                            return
                self._sending_since = None
        except Exception:  # the client went away mid-send: nothing left to do
            return
