"""The viser internals the scene relies on (server/scene/_viser_private.py), pinned, and
what they do against a real viser server: the session from the URL, foreign origins refused."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import viser
import websockets.exceptions
import websockets.sync.client
from neurofield.server.scene import _viser_private, start_scene
from neurofield.server.sessions import SessionManager
from neurofield.server.settings import Settings
from viser import _messages

from tests.conftest import free_port
from tests.scenesupport import paper_session


def test_the_private_viser_pieces_we_use_are_those_of_the_pinned_version():
    assert viser.__version__ == _viser_private.VISER_VERSION
    pyproject = (Path(__file__).resolve().parents[2] / "pyproject.toml").read_text()
    assert f'"viser=={_viser_private.VISER_VERSION}"' in pyproject
    assert _messages.RunJavascriptMessage(source="1").source == "1"
    handler = Path(viser.__file__).parent / "client" / "src" / "MessageHandler.tsx"
    text = handler.read_text()
    assert f'const LOCAL_STORAGE_PREFIX = "{_viser_private.LOCAL_STORAGE_PREFIX}";' in text
    assert 'case "RunJavascriptMessage"' in text
    assert hasattr(viser.ClientHandle, "__init__")


def _first_frames(port: int, *, origin: str | None = None, host: str = "127.0.0.1"):
    """``(frames received, close code or None)`` of a viser websocket on 127.0.0.1:port
    opened with these ``Origin`` and ``Host`` headers, read for up to 3 s."""
    ws = websockets.sync.client.connect(
        f"ws://{host}:{port}",
        sock=socket.create_connection(("127.0.0.1", port)),
        subprotocols=[f"viser-v{viser.__version__}"],
        origin=origin,
        max_size=None,
        compression=None,
    )
    frames, deadline = 0, time.monotonic() + 3.0
    try:
        while time.monotonic() < deadline:
            try:
                ws.recv(timeout=0.5)
                frames += 1
            except TimeoutError:
                continue
            except websockets.exceptions.ConnectionClosed:
                break
    finally:
        ws.close()
    return frames, ws.close_code if ws.close_code != 1000 else None


def test_the_scene_closes_websockets_from_foreign_origins_before_sending_anything():
    manager = SessionManager()
    settings = Settings(host="127.0.0.1", port=free_port())
    handle = start_scene(manager, port=0, settings=settings)
    try:
        paper_session(manager)
        frames, code = _first_frames(handle.port, origin="http://evil.example")
        assert (frames, code) == (0, _viser_private.POLICY_VIOLATION)
        assert handle.views == {} and manager.list()[0].viewers == 0
        frames, code = _first_frames(handle.port, host="evil.example")  # DNS rebinding
        assert (frames, code) == (0, _viser_private.POLICY_VIOLATION)
        # The scene's own page (and the API's), and clients that send no Origin, get in.
        for origin in (
            f"http://127.0.0.1:{handle.port}",
            f"http://localhost:{settings.port}",
            None,
        ):
            frames, code = _first_frames(handle.port, origin=origin)
            assert frames > 0 and code is None, origin
    finally:
        handle.stop()
        manager.close()


def test_neurofield_serve_refuses_the_scene_to_foreign_origins_and_allows_configured_ones(
    server_factory,
):
    server = server_factory(extra_env={"NEUROFIELD_ALLOWED_ORIGINS": "http://lab.example:9"})
    assert _first_frames(server.viser_port, origin=f"http://127.0.0.1:{server.port}") == (0, 1008)
    frames, code = _first_frames(server.viser_port, origin="http://lab.example:9")
    assert frames > 0 and code is None


def _get(port: int, host: str, path: str = "/") -> tuple[int, bytes]:
    """``(status, body)`` of ``GET path`` to 127.0.0.1:port with this ``Host`` header."""
    import http.client

    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)
    try:
        conn.putrequest("GET", path, skip_host=True)
        conn.putheader("Host", host)
        conn.endheaders()
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()


def test_the_scenes_page_refuses_a_foreign_host_as_the_api_does():
    manager = SessionManager()
    settings = Settings(host="127.0.0.1", port=free_port())
    handle = start_scene(manager, port=0, settings=settings)
    try:
        status, body = _get(handle.port, "evil.example")  # a DNS-rebinding page's Host
        assert status == 400
        assert (
            body
            == b"host: 'evil.example' is not a name of this server (NEUROFIELD_ALLOWED_HOSTS)\n"
        )
        assert _get(handle.port, "evil.example", "/index.html")[0] == 400
        for host in (f"127.0.0.1:{handle.port}", f"localhost:{handle.port}"):
            status, body = _get(handle.port, host)
            assert status == 200 and b"<html" in body.lower(), host
    finally:
        handle.stop()
        manager.close()
