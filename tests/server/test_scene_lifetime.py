"""The scene's server: its port, starting, stopping, and running inside `neurofield serve`."""

from __future__ import annotations

import collections
import gc
import json
import socket
import threading
import urllib.request

import pytest
from neurofield.server.scene import start_scene
from neurofield.server.sessions import SessionManager

from tests.conftest import port_is_free
from tests.scenesupport import (
    ViserProtocolClient,
    abrupt_viewer,
    can_listen,
    paper_session,
    running_scene,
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


def _scene_objects(*, collect: bool = True) -> collections.Counter:
    """Live objects of the scene's own classes (views, panels, field nodes, inboxes...)
    and the views' worker threads, by type name; ``collect=False``: garbage not collected
    yet counts too."""
    if collect:
        gc.collect()
    counts = collections.Counter(
        type(o).__qualname__
        for o in gc.get_objects()
        if str(getattr(type(o), "__module__", "")).startswith("neurofield.server.scene")
    )
    counts["scene-client threads"] = _threads("scene-client-")
    return +counts


def _threads(prefix: str) -> int:
    return sum(t.name.startswith(prefix) for t in threading.enumerate())


# viser warns of each message queued for a client that is gone, as a server outside the
# tests does (a warning, not an error there): a view built or updating while its client
# leaves queues some.
@pytest.mark.filterwarnings("ignore:Queued a .* on a closed connection:UserWarning")
@pytest.mark.parametrize("until", ["asked", "scene"])
def test_viewers_that_drop_without_a_close_leave_nothing_behind(until):
    # Issue 25: 600 viewers cut off at the TCP level grew the server. "asked": each
    # leaves while the scene waits for the page to say which session it wants, so viser
    # had its disconnect before the view existed (the view used to stay in handle.views
    # with its panel, scene nodes and inbox); "scene": each leaves once its view is shown.
    # Views are cycles: the collector is off, so only the scene's own collection after a
    # viewer leaves (server.memory.collect_soon) frees them, as on a server whose heap is
    # frozen, where the collector came by too rarely.
    with running_scene() as (manager, handle, connect):
        session = paper_session(manager)
        client, _ = connect(session.id)  # one viewer that stays, attached to the session
        baseline = _scene_objects()
        assert baseline["ClientView"] == 1 and baseline["scene-client threads"] == 1
        gc.disable()
        try:
            for _ in range(30):
                abrupt_viewer(handle.port, session_id=session.id, until=until)
            wait_until(lambda: len(handle.server.get_clients()) == 1, what="viser to drop them")
            wait_until(lambda: _threads("scene-client-") == 1, what="their views to stop")
            # every view that stopped asked for a collection; wait for it (counting the
            # objects meanwhile would hold them all and make the collection find nothing)
            wait_until(lambda: _threads("collect-soon") == 0, what="the collection")
            assert _scene_objects(collect=False) == baseline
        finally:
            gc.enable()
        assert list(handle.views) == list(handle.server.get_clients())
        assert session.viewers == 1
        client.set_gui("mode", "paint")  # the viewer that stayed still works
        view = next(iter(handle.views.values()))
        wait_until(lambda: view.controls.mode.value == "paint", what="the mode")
