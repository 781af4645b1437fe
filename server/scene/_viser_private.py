"""The only place that touches viser internals (pinned: viser==1.1.1, see pyproject.toml).

**The session in the URL.** viser's browser client opens its websocket without the page's
query string and viser has no public API for a client's URL. To learn which session
``/?session=<id>`` asks for, the scene sends the client one line of JavaScript (viser's
internal ``RunJavascriptMessage``, the same message viser uses to load plotly) that copies
the query parameter into the viser-prefixed localStorage key, then reads it back through
the public ``client.local_storage`` API. Messages to one client are delivered in order, so
the value is written before it is read.

**Who may read the page.** viser serves its client's files from the websocket's port
through ``process_request`` with no check of ``Host``; :func:`viser_server` starts viser
with that function wrapped (viser's module sees a ``websockets`` whose ``serve`` wraps it,
only while the server starts), so a foreign ``Host`` gets a 400, as from the API.

**Who may connect** (contract C5). viser has no hook on its websocket handshake, so
:func:`refuse_foreign_clients` puts a check first in its websocket server's list of
connect callbacks (``WebsockServer._client_connect_cb``), which run before viser sends a
new connection anything: a connection whose ``Origin`` (or ``Host``) the app does not
allow is closed there with code 1008 and the reason, and never becomes a client.

``tests/server/test_scene_private.py`` checks the pieces this relies on (and the refusal
against a real viser server); ``tests/browser/test_scene_browser.py`` the URL round trip in
Chromium.
"""

from __future__ import annotations

import http
import json
import threading
from collections.abc import Callable

import viser
import websockets.asyncio.server
from viser import _messages
from viser.infra import _infra

VISER_VERSION = "1.1.1"
SESSION_KEY = "neurofield.session"
# viser's client prefixes keys written through ClientHandle.local_storage with this.
LOCAL_STORAGE_PREFIX = "viser-user:"


def _copy_query_js(key: str) -> str:
    storage_key = json.dumps(LOCAL_STORAGE_PREFIX + key)
    return (
        "try { localStorage.setItem("
        f"{storage_key}, new URLSearchParams(window.location.search).get('session') || ''"
        "); } catch (e) {}"
    )


def _replace_query_js(session_id: str) -> str:
    value = json.dumps(session_id)
    return (
        "try { const p = new URLSearchParams(window.location.search);"
        f" p.set('session', {value});"
        " window.history.replaceState(null, '', '?' + p.toString()); } catch (e) {}"
    )


def run_javascript(client: viser.ClientHandle, source: str) -> None:
    """Run ``source`` in this client's browser (no-op for clients that are not browsers)."""
    client._websock_connection.queue_message(_messages.RunJavascriptMessage(source=source))
    client.flush()


def query_session(client: viser.ClientHandle, *, timeout: float = 3.0) -> str | None:
    """The ``session`` query parameter of the client's page, or None (absent / no answer)."""
    run_javascript(client, _copy_query_js(SESSION_KEY))
    try:
        value = client.local_storage.get_item(SESSION_KEY, timeout=timeout)
    except (RuntimeError, TimeoutError):
        return None
    return value or None


def show_session_in_url(client: viser.ClientHandle, session_id: str) -> None:
    """Rewrite the browser's address to ``?session=<id>`` so a reload stays on it."""
    run_javascript(client, _replace_query_js(session_id))


class _Over:
    """``module`` with some attributes replaced (the rest are the module's own)."""

    def __init__(self, module, **replaced) -> None:
        self._module = module
        self.__dict__.update(replaced)

    def __getattr__(self, name):
        return getattr(self._module, name)


_starting = threading.Lock()  # one viser server starts at a time (its module is patched)


def viser_server(refuse_host: Callable[[str | None], str | None], **kwargs) -> viser.ViserServer:
    """``viser.ViserServer(**kwargs)`` whose HTTP page answers 400 with the reason when
    ``refuse_host(host)`` gives one (or when a request has two Host headers); websocket
    upgrades pass to viser (:func:`refuse_foreign_clients` checks them)."""
    real = websockets.asyncio.server.serve

    def serve(*args, process_request=None, **options):
        inner = process_request

        def checked(connection, request):
            if request.headers.get("Upgrade") != "websocket":
                hosts = request.headers.get_all("Host")
                reason = (
                    "headers: more than one Host header"
                    if len(hosts) > 1
                    else refuse_host(next(iter(hosts), None))
                )
                if reason is not None:
                    return connection.respond(http.HTTPStatus.BAD_REQUEST, reason + "\n")
            return None if inner is None else inner(connection, request)

        return real(*args, process_request=checked, **options)

    patched = _Over(
        websockets,
        asyncio=_Over(websockets.asyncio, server=_Over(websockets.asyncio.server, serve=serve)),
    )
    with _starting:
        _infra.websockets = patched  # viser's module looks serve up when it starts serving
        try:
            return viser.ViserServer(**kwargs)  # returns once its server listens
        finally:
            _infra.websockets = websockets


POLICY_VIOLATION = 1008  # websocket close code: the connection breaks a policy
MAX_REASON_BYTES = 123  # the longest close reason a websocket close frame can carry


def refuse_foreign_clients(
    server: viser.ViserServer, refusal: Callable[[str | None, str | None], str | None]
) -> None:
    """Close every new websocket for which ``refusal(origin, host)`` returns a reason,
    before viser sends it anything (see the module docstring)."""
    infra = server._websock_server

    async def check(connection) -> None:
        ws = infra._live_connections.get(connection.client_id)
        request = None if ws is None else ws.request
        if request is None:
            return
        origins, hosts = request.headers.get_all("Origin"), request.headers.get_all("Host")
        if len(origins) > 1 or len(hosts) > 1:
            reason = "headers: more than one Origin or Host header"
        else:
            reason = refusal(next(iter(origins), None), next(iter(hosts), None))
        if reason is not None:
            cut = reason.encode()[:MAX_REASON_BYTES].decode(errors="ignore")
            await ws.close(POLICY_VIOLATION, cut)

    infra._client_connect_cb.insert(0, check)
