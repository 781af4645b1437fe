"""``POST /api/plan`` answered without FastAPI's routing and dependency machinery.

Under load the framework's per-request work on the event loop (route matching through the
included routers, dependency solving, its middleware layers) cost about as much CPU as
the route's own loop work.  :class:`PlanShortcut` sits inside the app's own middlewares
(``OriginGuard``, ``BodyLimit``: every check they make still applies) and answers the
common case itself with the route's own pieces: the body read as
:func:`server.bodies.read_raw` reads it, the plan by ``server.routers.plan._plan_json``
in the app's plan pool, the answer by :func:`server.offload.json_response`.

Only a success is answered here.  Anything else -- another content type, a body that does
not arrive whole, any exception while planning -- is handed to FastAPI with the body
replayed, so the route answers it exactly as it answers every request (every 422 detail
is the route's own; the plan's errors are found before anything is planned).
"""

from __future__ import annotations

from neurofield.server.errors import Cancelled
from neurofield.server.offload import in_plan_pool, json_response
from neurofield.server.routers.plan import _plan_json  # the route's own work
from starlette.requests import Request

PATH = "/api/plan"


class PlanShortcut:
    """ASGI middleware: ``POST /api/plan`` with a JSON body, answered directly (see the
    module docstring); every other request passes straight through."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send) -> None:
        if (
            scope["type"] != "http"
            or scope["method"] != "POST"
            or scope["path"] != PATH
            or scope.get("root_path")
            or not _plain_json(scope)
        ):
            await self.app(scope, receive, send)
            return
        messages = []
        chunks = []
        while True:
            message = await receive()
            messages.append(message)
            if message["type"] != "http.request":
                await self.app(scope, _replay(messages, receive), send)
                return
            chunks.append(message.get("body", b""))
            if not message.get("more_body", False):
                break
        raw = b"".join(chunks)
        app = scope["app"]
        gone = Request(scope, receive).is_disconnected  # the body is read: only a disconnect
        try:
            data = await in_plan_pool(app, _plan_json, raw, app.state.settings, gone=gone)
        except Cancelled:  # the client left a big plan: nobody to answer, nothing to redo
            return
        except Exception:  # the route answers it (its handlers name the problem)
            await self.app(scope, _replay(messages, receive), send)
            return
        await json_response(data)(scope, receive, send)


def _plain_json(scope) -> bool:
    """A ``content-type`` of exactly ``application/json``, or none (what ``read_raw``
    accepts without parsing the header); any other value goes to the route."""
    ctype = None
    for key, value in scope["headers"]:
        if key == b"content-type":
            if ctype is not None:
                return False
            ctype = value
    return ctype is None or ctype == b"application/json"


def _replay(messages: list, receive):
    """A ``receive`` giving ``messages`` again, then the connection's own."""
    pending = list(messages)

    async def replayed():
        if pending:
            return pending.pop(0)
        return await receive()

    return replayed
