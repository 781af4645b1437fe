"""Shared by the scene tests (tests/server/test_scene_*.py) and the browser tests.

``ViserProtocolClient`` speaks viser 1.1.1's protocol like the browser does. Server ->
client frames: ``[u64 inner size][u64 compressed size][zstd(msgpack)][pad][binary buffers,
8-byte aligned]``; the msgpack holds ``{"messages": [...], "binaryBufferLengths": [...]}``
with numpy arrays as ``{"__binary_index": i, "dtype": ...}`` placeholders. Client -> server:
plain msgpack of one message dict. The client keeps the scene tree and GUI it was sent,
answers localStorage reads like a browser whose URL has ``?session=<id>``, and can click
buttons, change inputs and click or drag scene nodes.

``abrupt_viewer(port, ...)`` is a viewer that leaves without a close handshake: one
thread, a raw socket, reset (TCP RST) once the scene reached the point asked for.

``running_scene()`` is an in-process session manager with a scene on a free port and a
``connect(session_id)`` that opens a client and waits for its view; ``wait_until`` polls a
condition (never a fixed sleep).
"""

from __future__ import annotations

import base64
import contextlib
import os
import socket
import struct
import threading
import time
from collections.abc import Iterator
from typing import Any

import msgspec
import numpy as np
import viser
import websockets.sync.client
import zstandard
from neurofield.server.scene import _surface, start_scene
from neurofield.server.sessions import SessionManager
from viser import _messages

from neurofield import core


def wait_until(predicate, *, timeout: float = 10.0, what: str = "condition", poll: float = 0.05):
    """``predicate()``'s first truthy value within ``timeout`` seconds (AssertionError)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


class ViserProtocolClient:
    """A viser 1.1.1 client over a real websocket (see the module docstring)."""

    def __init__(self, port: int, *, query_session: str | None = None) -> None:
        self.query_session = query_session
        self.nodes: dict[str, dict] = {}  # scene name -> {"type", "props", ...}
        self.gui: dict[str, dict] = {}  # uuid -> {"type", "props", ...}
        self.javascript: list[str] = []
        self.received: dict[str, dict] = {}  # message type -> latest message
        self.storage: dict[str, str] = {}
        self.camera = dict(
            wxyz=(1.0, 0.0, 0.0, 0.0),
            position=(0.0, -10.0, 10.0),
            fov=1.0,
            near=0.01,
            far=1000.0,
            image_height=600,
            image_width=800,
            look_at=(0.0, 0.0, 0.0),
            up_direction=(0.0, 0.0, 1.0),
        )
        self._lock = threading.Lock()
        self._closed = False
        self.ws = websockets.sync.client.connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            compression=None,
        )
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.send(_messages.ViewerCameraMessage(**self.camera))

    # -- wire ----------------------------------------------------------------------------
    def send(self, message: _messages.Message) -> None:
        self.ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    @staticmethod
    def decode(frame: bytes) -> list[dict]:
        inner_size = int.from_bytes(frame[0:8], "little")
        comp_size = int.from_bytes(frame[8:16], "little")
        inner = zstandard.ZstdDecompressor().decompress(
            frame[16 : 16 + comp_size], max_output_size=inner_size
        )
        payload = msgspec.msgpack.decode(inner)
        buffers, offset = [], 16 + comp_size
        for length in payload.get("binaryBufferLengths", ()):
            offset += (8 - offset % 8) % 8
            buffers.append(frame[offset : offset + length])
            offset += length

        def restore(value):
            if isinstance(value, dict):
                if "__binary_index" in value and "dtype" in value:
                    return np.frombuffer(buffers[value["__binary_index"]], dtype=value["dtype"])
                return {k: restore(v) for k, v in value.items()}
            if isinstance(value, list):
                return [restore(v) for v in value]
            return value

        return [restore(m) for m in payload["messages"]]

    def _read(self) -> None:
        while not self._closed:
            try:
                frame = self.ws.recv(timeout=0.5)
            except TimeoutError:
                continue
            except websockets.exceptions.ConnectionClosed:
                return
            for message in self.decode(frame):
                self._handle(message)

    def _handle(self, m: dict) -> None:
        kind = m["type"]
        with self._lock:
            self.received[kind] = m
            if "props" in m and "name" in m:
                self.nodes[m["name"]] = m
            elif kind == "RemoveSceneNodeMessage":
                self.nodes.pop(m["name"], None)
            elif kind == "SceneNodeUpdateMessage" and m["name"] in self.nodes:
                self.nodes[m["name"]]["props"].update(m["updates"])
            elif kind == "SetPositionMessage" and m["name"] in self.nodes:
                self.nodes[m["name"]]["position"] = tuple(m["position"])
            elif kind == "SetSceneNodeVisibilityMessage" and m["name"] in self.nodes:
                self.nodes[m["name"]]["visible"] = m["visible"]
            elif "props" in m and "uuid" in m:
                if "value" in m:  # inputs carry their value next to their props
                    m["props"]["value"] = m["value"]
                self.gui[m["uuid"]] = m
            elif kind == "GuiUpdateMessage" and m["uuid"] in self.gui:
                self.gui[m["uuid"]]["props"].update(m["updates"])
            elif kind == "GuiRemoveMessage":
                self.gui.pop(m["uuid"], None)
            elif kind == "RunJavascriptMessage":
                self.javascript.append(m["source"])
                if "localStorage.setItem" in m["source"] and self.query_session is not None:
                    self.storage["neurofield.session"] = self.query_session
        if kind == "LocalStorageGetItemRequestMessage":
            self.send(
                _messages.LocalStorageGetItemResponseMessage(
                    value=self.storage.get(m["key"]), error=None, request_uuid=m["request_uuid"]
                )
            )

    def close(self) -> None:
        self._closed = True
        self.ws.close()
        self._reader.join(timeout=5)

    # -- queries -------------------------------------------------------------------------
    def wait_for(self, predicate, *, timeout: float = 10.0, what: str = "condition") -> Any:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            with self._lock:
                try:
                    value = predicate(self)
                except (KeyError, IndexError):
                    # a node's props and position come in separate messages: not there yet
                    value = None
            if value:
                return value
            time.sleep(0.05)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}")

    def gui_by_label(self, label: str) -> dict:
        matches = [g for g in self.gui.values() if g["props"].get("label") == label]
        if len(matches) != 1:
            raise KeyError(f"{len(matches)} GUI elements labelled {label!r}")
        return matches[0]

    def node(self, name: str) -> dict | None:
        return self.nodes.get(name)

    # -- actions -------------------------------------------------------------------------
    def set_gui(self, label: str, value) -> None:
        with self._lock:
            uuid = self.gui_by_label(label)["uuid"]
        self.send(_messages.GuiUpdateMessage(uuid, {"value": value}))

    def click_button(self, label: str) -> None:
        self.set_gui(label, True)

    def click_node(self, name: str, ray_origin, ray_direction) -> None:
        self.wait_for(lambda c: name in c.nodes, what=f"scene node {name}")
        with self._lock:
            owner = self.nodes[name].get("owner", "")
        self.send(
            _messages.SceneNodeClickMessage(
                name=name,
                instance_index=None,
                ray_origin=tuple(map(float, ray_origin)),
                ray_direction=tuple(map(float, ray_direction)),
                screen_pos=(0.5, 0.5),
                modifier=None,
                owner=owner,
            )
        )

    def drag_node(self, name: str, phase: str, start_position, end_position) -> None:
        self.wait_for(lambda c: name in c.nodes, what=f"scene node {name}")
        with self._lock:
            owner = self.nodes[name].get("owner", "")
        self.send(
            _messages.SceneNodeDragMessage(
                phase=phase,
                name=name,
                instance_index=None,
                start_position=tuple(map(float, start_position)),
                start_screen_pos=(0.5, 0.5),
                end_position=tuple(map(float, end_position)),
                end_screen_pos=(0.5, 0.5),
                button="left",
                modifier=None,
                owner=owner,
            )
        )

    def move_camera(self, position, look_at) -> None:
        self.camera.update(position=tuple(map(float, position)), look_at=tuple(map(float, look_at)))
        self.send(_messages.ViewerCameraMessage(**self.camera))


CAMERA = dict(
    wxyz=(1.0, 0.0, 0.0, 0.0),
    position=(0.0, -10.0, 10.0),
    fov=1.0,
    near=0.01,
    far=1000.0,
    image_height=600,
    image_width=800,
    look_at=(0.0, 0.0, 0.0),
    up_direction=(0.0, 0.0, 1.0),
)


def _client_frame(payload: bytes) -> bytes:
    """One masked binary websocket frame (client -> server)."""
    mask = os.urandom(4)
    n = len(payload)
    if n < 126:
        head = struct.pack("!BB", 0x82, 0x80 | n)
    elif n < 1 << 16:
        head = struct.pack("!BBH", 0x82, 0x80 | 126, n)
    else:
        head = struct.pack("!BBQ", 0x82, 0x80 | 127, n)
    masked = (
        np.frombuffer(payload, np.uint8) ^ np.resize(np.frombuffer(mask, np.uint8), n)
    ).tobytes()
    return head + mask + masked


class _RawReader:
    """Reads a server's websocket frames (unmasked, unfragmented) off a raw socket."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock, self.buffer = sock, bytearray()

    def exact(self, n: int) -> bytes:
        while len(self.buffer) < n:
            chunk = self.sock.recv(max(65536, n - len(self.buffer)))
            if not chunk:
                raise ConnectionError("the server closed the connection")
            self.buffer += chunk
        out = bytes(self.buffer[:n])
        del self.buffer[:n]
        return out

    def until(self, marker: bytes) -> bytes:
        while marker not in self.buffer:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("the server closed the connection")
            self.buffer += chunk
        return self.exact(self.buffer.index(marker) + len(marker))

    def frame(self) -> tuple[int, bytes]:
        """``(opcode, payload)`` of the next frame."""
        b0, b1 = self.exact(2)
        n = b1 & 0x7F
        if n == 126:
            (n,) = struct.unpack("!H", self.exact(2))
        elif n == 127:
            (n,) = struct.unpack("!Q", self.exact(8))
        return b0 & 0x0F, self.exact(n)


def abrupt_viewer(
    port: int, *, session_id: str | None = None, until: str = "asked", timeout: float = 60.0
) -> None:
    """Open a viser viewer on ``port`` and reset its TCP connection (no websocket close)
    once ``until`` is reached: ``"asked"``, the scene asked the page which session it wants
    (the lookup is never answered: the viewer leaves while the server waits for it), or
    ``"scene"``, the view answered ``session_id`` and received the field."""
    if until not in ("asked", "scene"):
        raise ValueError(f"until: {until!r} is not 'asked' or 'scene'")
    sock = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    try:
        key = base64.b64encode(os.urandom(16)).decode()
        sock.sendall(
            (
                f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                f"Sec-WebSocket-Version: 13\r\n"
                f"Sec-WebSocket-Protocol: viser-v{viser.__version__}\r\n\r\n"
            ).encode()
        )
        reader = _RawReader(sock)
        head = reader.until(b"\r\n\r\n")
        if b" 101 " not in head.split(b"\r\n", 1)[0]:
            raise ConnectionError(f"no websocket: {head[:100]!r}")

        def send(message: _messages.Message) -> None:
            sock.sendall(_client_frame(msgspec.msgpack.encode(message.as_serializable_dict())))

        send(_messages.ViewerCameraMessage(**CAMERA))
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            opcode, payload = reader.frame()
            if opcode != 0x2:
                continue  # pings, text
            for m in ViserProtocolClient.decode(payload):
                if m["type"] == "LocalStorageGetItemRequestMessage":
                    if until == "asked":
                        return
                    answer = _messages.LocalStorageGetItemResponseMessage(
                        value=session_id, error=None, request_uuid=m["request_uuid"]
                    )
                    send(answer)
                elif m.get("name") == "/neurofield/field" and "props" in m:
                    return
        raise AssertionError(f"timed out after {timeout} s waiting for {until!r}")
    finally:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        sock.close()  # linger 0: a reset, no FIN, no close frame


def labels(client: ViserProtocolClient) -> set[str]:
    """Labels of every GUI element the client was sent."""
    return {g["props"].get("label") for g in client.gui.values()}


def paper_session(manager: SessionManager):
    """A session on the paper's 100 x 100 demo map."""
    free, start, goal = core.paper_setup(seed=0)
    return manager.create(free, start=start, goal=goal)


def down_ray(layout: _surface.Layout, cell) -> tuple[tuple, tuple]:
    """A ray straight down onto the centre of ``cell``."""
    x, y = layout.cell_xy(cell)
    return (x, y, 500.0), (0.0, 0.0, -1.0)


def can_listen(port: int) -> bool:
    """Whether a server could listen on ``port`` now, binding as servers do (SO_REUSEADDR:
    connections the old server closed may still sit in TIME_WAIT on its side)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
            s.listen()
        except OSError:
            return False
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        return s.connect_ex(("127.0.0.1", port)) != 0  # nobody answers any more


@contextlib.contextmanager
def running_scene(**scene_kwargs) -> Iterator[tuple[SessionManager, Any, Any]]:
    """``(manager, handle, connect)``: an in-process session manager and scene on a free
    port; ``connect(session_id=None)`` -> ``(client, view)`` once the view shows its
    session. Everything is closed afterwards."""
    manager = SessionManager()
    handle = start_scene(manager, port=0, **scene_kwargs)
    clients: list[ViserProtocolClient] = []

    def connect(session_id: str | None = None) -> tuple[ViserProtocolClient, Any]:
        client = ViserProtocolClient(handle.port, query_session=session_id)
        clients.append(client)
        n = len(clients)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline:
            views = [handle.views[k] for k in sorted(handle.views)]
            if len(views) >= n and views[n - 1].attached.is_set():
                view = views[n - 1]
                client.wait_for(lambda c: "session" in labels(c), what="the panel")
                if view.session is not None:
                    # the initial scene: field, ground and the markers the session has
                    # (a 3-D session: its voxels, ground and markers)
                    base = "/neurofield/voxels" if len(view.session.shape) == 3 else "/neurofield"
                    wanted = {f"{base}/ground"}
                    wanted.add(
                        f"{base}/obstacles" if len(view.session.shape) == 3 else f"{base}/field"
                    )
                    wanted |= {
                        f"{base}/{k}"
                        for k in ("start", "goal")
                        if getattr(view.session, k) is not None
                    }
                    client.wait_for(lambda c, w=wanted: w <= set(c.nodes), what="the scene")
                return client, view
            time.sleep(0.05)
        raise AssertionError("the scene never made a view for the client")

    try:
        yield manager, handle, connect
    finally:
        for client in clients:
            client.close()
        handle.stop()
        manager.close()
