"""The viser 3-D scene (scene helper fills this in; issue 6).

Contract with the app's lifespan:
    handle = start_scene(sessions, host=settings.host, port=settings.viser_port)
    ...            # handle.port is the bound port (None when no scene runs)
    handle.stop()  # after the lifespan's yield; frees the port
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SceneHandle:
    port: int | None = None

    def stop(self) -> None:
        pass


def start_scene(sessions, *, host: str = "127.0.0.1", port: int = 8080) -> SceneHandle:
    """Start the viser scene on ``host:port`` for the sessions of ``sessions``."""
    return SceneHandle(port=None)
