"""Limits on what a client may send and how slowly: body size, body time, header time.

- :class:`BodyLimit` (ASGI middleware) refuses bodies over ``max_bytes`` with a 413 and
  bodies that stall (no bytes for ``idle_seconds``) or drag on (longer than
  ``total_seconds``) with a 408, and tells the app the client left;
- :class:`SendTimeout` (ASGI middleware) abandons an answer the client stops reading;
- :func:`guarded_http_protocol` is uvicorn's httptools protocol with a deadline on each
  request's headers (a connection that sends nothing, or half a header, is closed), which
  uvicorn itself does not have.
"""

from __future__ import annotations

import asyncio
import json
import logging
import time

log = logging.getLogger("neurofield.server")


class BodyLimit:
    """Reject bodies over ``max_bytes`` (by Content-Length up front, or while streaming) and
    bodies that arrive too slowly."""

    def __init__(
        self, app, max_bytes: int, idle_seconds: float = 10.0, total_seconds: float = 120.0
    ) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.idle_seconds = idle_seconds
        self.total_seconds = total_seconds

    async def _reply(self, send, status: int, detail: str) -> None:
        body = json.dumps({"detail": detail}).encode()
        await send(
            {
                "type": "http.response.start",
                "status": status,
                "headers": [
                    (b"content-type", b"application/json"),
                    (b"content-length", str(len(body)).encode()),
                    (b"connection", b"close"),
                ],
            }
        )
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = self.max_bytes
        for key, value in scope.get("headers", ()):
            if key == b"content-length":
                try:
                    length = int(value)
                except ValueError:
                    await self._reply(send, 400, "content-length: not an integer")
                    return
                if length > limit:
                    await self._reply(
                        send, 413, f"body: {length} bytes is over the limit of {limit} bytes"
                    )
                    return
        received = 0
        started = False
        refused = False
        complete = False
        deadline = time.monotonic() + self.total_seconds

        async def refuse(status: int, detail: str) -> dict:
            # Answer now and tell the app the client left: frameworks swallow exceptions
            # raised while they read the body.
            nonlocal refused
            refused = True
            if not started:
                await self._reply(send, status, detail)
            return {"type": "http.disconnect"}

        async def limited_receive():
            nonlocal received, complete
            if refused:
                return {"type": "http.disconnect"}
            if complete:  # the body is in: later calls wait for a disconnect, untimed
                return await receive()
            wait = min(self.idle_seconds, deadline - time.monotonic())
            try:
                # a timeout on this task, not wait_for's new task per message (an extra loop
                # turn per request); a body already in returns at once
                async with asyncio.timeout(max(wait, 0.0)):
                    message = await receive()
            except TimeoutError:
                slow = wait < self.idle_seconds
                return await refuse(
                    408,
                    f"body: not complete after {self.total_seconds:g} s"
                    if slow
                    else f"body: no data for {self.idle_seconds:g} s",
                )
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    return await refuse(413, f"body: over the limit of {limit} bytes")
                complete = not message.get("more_body", False)
            return message

        async def guarded_send(message):
            nonlocal started
            if refused:
                return  # the refusal is already out
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        await self.app(scope, limited_receive, guarded_send)


def guarded_http_protocol(header_seconds: float) -> type:
    """uvicorn's httptools protocol, closing connections whose request line and headers
    are not complete within ``header_seconds`` of the connection or of their first byte."""
    from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

    class GuardedHttpToolsProtocol(HttpToolsProtocol):
        _header_timer: asyncio.TimerHandle | None = None

        def _arm(self) -> None:
            self._disarm()
            self._header_timer = self.loop.call_later(header_seconds, self._headers_too_slow)

        def _disarm(self) -> None:
            if self._header_timer is not None:
                self._header_timer.cancel()
                self._header_timer = None

        def _headers_too_slow(self) -> None:
            self._header_timer = None
            if not self.transport.is_closing():
                self.transport.close()

        def connection_made(self, transport) -> None:
            super().connection_made(transport)
            self._arm()

        def on_message_begin(self) -> None:
            super().on_message_begin()
            if self._header_timer is None:
                self._arm()

        def on_headers_complete(self) -> None:
            self._disarm()
            super().on_headers_complete()

        def on_response_complete(self) -> None:
            self._disarm()  # uvicorn's keep-alive timeout takes over
            super().on_response_complete()

        def connection_lost(self, exc) -> None:
            self._disarm()
            super().connection_lost(exc)

    return GuardedHttpToolsProtocol


class SendTimeout:
    """ASGI middleware: a response whose next piece the client does not take within
    ``seconds`` (uvicorn's ``send`` waits while the socket's buffer is full) is abandoned,
    and uvicorn closes the connection; what the response held (a big LTA's snapshot, a
    grid's rows) is freed with it instead of waiting for a reader that never reads."""

    def __init__(self, app, *, seconds: float) -> None:
        self.app = app
        self.seconds = seconds

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        timed_out = False

        async def timed_send(message) -> None:
            nonlocal timed_out
            try:
                await asyncio.wait_for(send(message), self.seconds)
            except TimeoutError:
                timed_out = True
                raise

        try:
            await self.app(scope, receive, timed_send)
        except BaseException:
            if not timed_out:
                raise
            log.warning(
                "%s %s: the client took nothing for %.0f s, answer abandoned",
                scope.get("method"),
                scope.get("path"),
                self.seconds,
            )
