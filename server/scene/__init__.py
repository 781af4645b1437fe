"""The 3-D scene: a viser server on its own port showing the sessions of the app.

Contract with the app's lifespan::

    handle = start_scene(sessions, host=settings.host, port=settings.viser_port)
    ...            # handle.port is the bound port (None when no scene runs)
    handle.stop()  # after the lifespan's yield; frees the port

A browser opens ``http://<host>:<port>/?session=<id>`` to see session ``<id>`` (without
the parameter: the newest session); the panel's dropdown switches to any other session.
Each browser tab is its own client with its own view (``_view.ClientView``).
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field

import viser
from neurofield.server.scene import _viser_private

__all__ = ["SceneHandle", "start_scene"]

log = logging.getLogger("neurofield.scene")


@dataclass
class SceneHandle:
    """A running scene (or none: ``port is None``)."""

    port: int | None = None
    server: viser.ViserServer | None = None
    views: dict = field(default_factory=dict)
    _remove_listener: object = None
    _lock: threading.Lock = field(default_factory=threading.Lock)

    def view(self, client_id: int):
        """The :class:`~server.scene._view.ClientView` of a connected client (KeyError)."""
        with self._lock:
            return self.views[client_id]

    def stop(self) -> None:
        """Stop the viser server and every view; frees the port. Safe to call twice."""
        server, self.server = self.server, None
        if self._remove_listener is not None:
            self._remove_listener()
            self._remove_listener = None
        with self._lock:
            views = list(self.views.values())
            self.views.clear()
        for view in views:
            view.close()
        if server is not None:
            server.stop()


def start_scene(
    sessions,
    *,
    host: str = "127.0.0.1",
    port: int | None = 8080,
    label: str | None = None,
    settings=None,
) -> SceneHandle:
    """Start the viser scene on ``host:port`` for the sessions of ``sessions``.

    ``sessions`` is the app's ``server.sessions.SessionManager``. ``port=None`` starts
    nothing. viser moves to the next free port when ``port`` is taken: ``handle.port`` is
    the port actually bound. ``port=0`` picks a free one. The panel's lists, defaults and
    ranges are the app's configuration (``server.config.public_config`` of ``settings``,
    by default ``server.settings.get_settings()``): what ``GET /api/config`` serves.
    """
    if port is None:
        return SceneHandle(port=None)
    from neurofield.server.scene._view import ClientView

    if viser.__version__ != _viser_private.VISER_VERSION:
        log.warning(
            "viser %s is not the tested %s: the session-from-URL lookup may fail",
            viser.__version__,
            _viser_private.VISER_VERSION,
        )
    from neurofield.server import memory, security
    from neurofield.server.config import public_config
    from neurofield.server.settings import get_settings

    settings = settings or get_settings()

    def foreign_host(host: str | None) -> str | None:  # the same Host rule as the API's
        if security.host_allowed(host, settings):
            return None
        return f"host: {host!r} is not a name of this server (NEUROFIELD_ALLOWED_HOSTS)"

    server = _viser_private.viser_server(
        foreign_host, host=host, port=port, label=label, verbose=False
    )
    server.gui.configure_theme(show_share_button=False, dark_mode=False, control_width="medium")
    server.scene.set_up_direction("+z")
    server.scene.world_axes.visible = False
    # Less environment light than viser's default, so the height colours stay saturated.
    server.scene.configure_environment_map("warehouse", environment_intensity=0.35)
    server.scene.configure_default_lights(True, cast_shadow=False)
    handle = SceneHandle(port=server.get_port(), server=server)
    if port and handle.port != port:
        log.warning("3-D scene: port %s is taken, viser bound %s instead", port, handle.port)
    # The bound port, not the one asked for: the scene's own page is an allowed origin.
    settings = settings.model_copy(update={"viser_port": handle.port})
    config = public_config(settings, viser_port=handle.port)

    def refusal(origin: str | None, host: str | None) -> str | None:
        if foreign_host(host) is not None:
            return foreign_host(host)
        if not security.origin_allowed(origin, settings):
            return f"origin: {origin!r} may not open the 3-D scene (NEUROFIELD_ALLOWED_ORIGINS)"
        return None

    _viser_private.refuse_foreign_clients(server, refusal)

    def connected(client: viser.ClientHandle) -> bool:
        return client.client_id in server.get_clients()

    def on_connect(client: viser.ClientHandle) -> None:
        # viser runs this in its thread pool, and the session lookup waits for the browser
        # (up to 3 s): a viewer that drops meanwhile has had its disconnect callback before
        # its view exists. So the view is registered first and the connection checked after:
        # either that check sees the client gone, or viser's disconnect (which drops the
        # client from get_clients() before it calls on_disconnect) finds the view.
        session_id = _viser_private.query_session(client)
        if not connected(client):
            memory.collect_soon()  # viser's handle of it is a cycle too
            return  # gone already: build nothing for it
        view = ClientView(
            client, sessions, session_id, config=config, connected=lambda: connected(client)
        )
        with handle._lock:
            kept = handle.server is not None  # not stopping
            if kept:
                handle.views[client.client_id] = view
        if not kept:
            view.close()
        elif not connected(client):
            forget(client)

    def forget(client: viser.ClientHandle) -> None:
        with handle._lock:
            view = handle.views.pop(client.client_id, None)
        if view is not None:
            view.close()
        # the view and viser's client handle are cycles: free them soon, not at the
        # collector's leisure (server.memory)
        memory.collect_soon()

    def on_disconnect(client: viser.ClientHandle) -> None:
        forget(client)

    def on_sessions(event: dict) -> None:
        with handle._lock:
            views = list(handle.views.values())
        for view in views:
            view.sessions_changed(event)

    server.on_client_connect(on_connect)
    server.on_client_disconnect(on_disconnect)
    handle._remove_listener = sessions.add_listener(on_sessions)
    return handle
