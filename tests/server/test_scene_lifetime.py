"""The scene's server: its port, starting, stopping, and running inside `neurofield serve`."""

from __future__ import annotations

import json
import socket
import urllib.request

from neurofield.server.scene import start_scene
from neurofield.server.sessions import SessionManager

from tests.conftest import port_is_free
from tests.scenesupport import (
    ViserProtocolClient,
    can_listen,
    wait_until,
)


def test_stop_frees_the_port_and_is_idempotent():
    manager = SessionManager()
    handle = start_scene(manager, port=0)
    port = handle.port
    assert isinstance(port, int) and not port_is_free(port) and not can_listen(port)
    client = ViserProtocolClient(port)
    wait_until(lambda: handle.views, what="a view")
    client.close()
    handle.stop()
    handle.stop()
    assert can_listen(port)
    again = start_scene(manager, port=port)  # viser would move to port + 1 if it were taken
    try:
        assert again.port == port
    finally:
        again.stop()
    assert start_scene(manager, port=None).port is None
    manager.close()


def test_serve_runs_the_scene_on_its_port_and_frees_both_ports_on_shutdown(server_factory):
    server = server_factory()
    with urllib.request.urlopen(f"{server.url}/api/config", timeout=5) as r:
        assert json.load(r)["viser_port"] == server.viser_port
    with urllib.request.urlopen(server.viser_url, timeout=5) as r:
        assert r.status == 200 and b"<html" in r.read(2000).lower()
    assert not port_is_free(server.port) and not port_is_free(server.viser_port)
    assert server.stop() == 0
    assert can_listen(server.port)
    assert can_listen(server.viser_port)


def test_a_taken_port_moves_the_scene_on_and_the_handle_reports_the_port_bound(caplog):
    manager = SessionManager()
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as blocker:
        blocker.bind(("127.0.0.1", 0))
        blocker.listen()
        taken = blocker.getsockname()[1]
        handle = start_scene(manager, port=taken)
        try:
            assert handle.port is not None and handle.port > taken
            assert f"port {taken} is taken, viser bound {handle.port}" in caplog.text
        finally:
            handle.stop()
    manager.close()
