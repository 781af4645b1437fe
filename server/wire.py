"""Everything that travels on the websocket, in one place (docs/design.md §7.3).

Server -> client
    binary STA frame of a 2-D session: ``struct.pack("<4sIHH", b"STA1", tick, height,
    width)`` (12 bytes) followed by ``np.packbits(active.ravel(), bitorder="little")``
    (row-major, cell (r, c) is bit ``r * width + c``);
    of a 3-D session: ``struct.pack("<4sIHHH", b"STA3", tick, depth, height, width)``
    (14 bytes) followed by the packbits of ``active`` in C order (cell (z, r, c) is bit
    ``(z * height + r) * width + c``);
    delta frame (only to a client that opened the stream with ``?frames=delta``):
    ``struct.pack("<4sIBxxxI", b"STD1", tick, base, count)`` (16 bytes), then ``count``
    uint32 word indices (ascending) and ``count`` uint32 XOR masks, little-endian: the
    frame's bits are those of the ``base``-th last frame this client received (1 = the
    previous one, 2 = the one before; its shape too), viewed as little-endian uint32 words
    (the last one zero-padded), with word ``index[i]`` XORed with ``mask[i]``.  The field
    keeps a period-2 rhythm, so the frame two ticks back differs only where the wave moved:
    a 2048 x 2048 frame of 512 KiB is then a few KiB.  When a delta would not be smaller the
    client gets a full STA1/STA3 frame (always the first one);
    JSON text events (dicts built by the functions below): ``status``, ``reset``,
    ``edit`` (a paint or goal move the running field follows), ``robot``, ``movers``,
    ``fleet`` (a fleet set, replanned, dropped or cleared: the whole fleet; a tick's step:
    its agents' cells), ``car`` (a car set, planning, replanned, dropped or cleared: the
    whole car; a tick's step: its pose), ``reached``, ``path``, ``error``, and ``closed``
    (the session is gone: its last event, after an ``error`` for older clients).
Client -> server
    JSON commands: ``{"type": "play", "fps": 1..120}``, ``{"type": "pause"}``,
    ``{"type": "step", "ticks": n}`` (ticks optional, default 1), ``{"type": "reset"}``.
"""

from __future__ import annotations

import base64
import itertools
import json
import struct
from collections.abc import Iterator
from typing import Any

import numpy as np
from neurofield.server.errors import json_error_reason  # the words REST uses for the same bodies

FRAME_MAGIC = b"STA1"
FRAME_HEADER = struct.Struct("<4sIHH")
FRAME3_MAGIC = b"STA3"
FRAME3_HEADER = struct.Struct("<4sIHHH")
MAX_SIDE = 65535  # the frame headers hold every side as uint16
FRAME_NDIMS = (2, 3)  # sessions stream frames of these ndims (STA1, STA3)
MIN_FPS = 1.0
MAX_FPS = 120.0
COMMANDS = ("play", "pause", "step", "reset")


DELTA_MAGIC = b"STD1"
DELTA_HEADER = struct.Struct("<4sIBxxxI")
FRAME_ENCODINGS = ("full", "delta")  # the stream's ?frames= choices


_frame_numbers = itertools.count()


class Frame(bytes):
    """A full frame's bytes (STA1/STA3) with a number of its own; the deltas computed
    from it are kept on it (by the base's number: no frame holds another), so viewers in
    step with each other share one computation."""

    @property
    def number(self) -> int:
        n = self.__dict__.get("_number")
        if n is None:
            n = self.__dict__["_number"] = next(_frame_numbers)
        return n

    def deltas(self) -> dict:
        cache = self.__dict__.get("_deltas")
        if cache is None:
            cache = self.__dict__["_deltas"] = {}
        return cache


def encode_frame(tick: int, active: np.ndarray) -> Frame:
    """The binary frame of the active map ``active`` (bool (H, W): STA1, or (D, H, W):
    STA3) at ``tick``."""
    active = np.asarray(active, dtype=bool)
    bits = np.packbits(active.ravel(), bitorder="little")
    return encode_packed_frame(tick, active.shape, bits)


def encode_packed_frame(tick: int, shape: tuple[int, ...], bits: np.ndarray) -> Frame:
    """The frame of ``bits`` = ``np.packbits(active.ravel(), bitorder="little")``."""
    if len(shape) == 3:
        header = FRAME3_HEADER.pack(FRAME3_MAGIC, tick & 0xFFFFFFFF, *shape)
    elif len(shape) == 2:
        header = FRAME_HEADER.pack(FRAME_MAGIC, tick & 0xFFFFFFFF, *shape)
    else:
        raise ValueError(f"active: frames are 2-D or 3-D, got shape {tuple(shape)}")
    cells = int(np.prod(shape))
    if bits.size != (cells + 7) // 8:
        raise ValueError(f"bits: {bits.size} bytes do not hold {cells} cells")
    return Frame(header + bits.tobytes())


def _words(frame: bytes) -> np.ndarray:
    """A full frame's bits as little-endian uint32 words (the last one zero-padded)."""
    _, _, offset = frame_shape(frame)
    payload = memoryview(frame)[offset:]
    pad = -len(payload) % 4
    if pad:
        payload = bytes(payload) + bytes(pad)
    return np.frombuffer(payload, dtype="<u4")


def delta_frame(frame: bytes, base: bytes, base_index: int) -> bytes | None:
    """The STD1 delta that turns full frame ``base`` (the client's ``base_index``-th last)
    into full frame ``frame``; None when the shapes differ or a delta is not smaller."""
    tick, shape, _ = frame_shape(frame)
    if frame_shape(base)[1] != shape:
        return None
    diff = _words(frame) ^ _words(base)
    index = np.flatnonzero(diff).astype("<u4")
    size = DELTA_HEADER.size + 8 * index.size
    if size >= len(frame):
        return None
    head = DELTA_HEADER.pack(DELTA_MAGIC, tick & 0xFFFFFFFF, base_index, index.size)
    return head + index.tobytes() + diff[index].tobytes()


def apply_delta(base: bytes, delta: bytes) -> bytes:
    """The full frame a client rebuilds from its ``base`` frame and a ``delta`` (the
    inverse of :func:`delta_frame`; what stream.js does)."""
    if len(delta) < DELTA_HEADER.size or bytes(delta[:4]) != DELTA_MAGIC:
        raise ValueError(f"delta: not a {DELTA_MAGIC!r} frame")
    _, tick, _, count = DELTA_HEADER.unpack_from(delta)
    if len(delta) != DELTA_HEADER.size + 8 * count:
        raise ValueError(f"delta: {len(delta)} bytes do not hold {count} words")
    _, shape, offset = frame_shape(base)
    index = np.frombuffer(delta, dtype="<u4", count=count, offset=DELTA_HEADER.size)
    masks = np.frombuffer(delta, dtype="<u4", count=count, offset=DELTA_HEADER.size + 4 * count)
    words = _words(base).copy()
    if count and int(index.max()) >= words.size:
        raise ValueError("delta: a word index lies past the frame")
    words[index] ^= masks
    header = (FRAME3_HEADER if len(shape) == 3 else FRAME_HEADER).pack(
        FRAME3_MAGIC if len(shape) == 3 else FRAME_MAGIC, tick, *shape
    )
    return header + words.tobytes()[: len(base) - offset]


class DeltaEncoder:
    """What one ``?frames=delta`` viewer is sent: a delta from the last two frames it got,
    the one whose tick has the frame's parity first (the period-2 rhythm makes it the
    closest), else a full frame.  Deltas are cached on the frame (:class:`Frame`), so
    viewers that were sent the same frames share them."""

    def __init__(self) -> None:
        self._sent: list[bytes] = []  # the last two full frames sent, oldest first
        self.full_frames = 0
        self.delta_frames = 0

    def encode(self, frame: bytes) -> bytes:
        out = None
        tick = frame_shape(frame)[0]
        bases = [(i, self._sent[-i]) for i in (1, 2) if len(self._sent) >= i]
        bases.sort(key=lambda b: (frame_shape(b[1])[0] - tick) % 2)  # same parity first
        for base_index, base in bases:
            shared = isinstance(frame, Frame) and isinstance(base, Frame)
            key = (base.number, base_index) if shared else None
            cache = frame.deltas() if shared else {}
            if key in cache:
                out = cache[key]
            else:
                out = cache[key] = delta_frame(frame, base, base_index)
            if out is not None:
                break
        self._sent = [*self._sent[-1:], frame]
        if out is None:
            self.full_frames += 1
            return frame
        self.delta_frames += 1
        return out


def frame_shape(data: bytes) -> tuple[int, tuple[int, ...], int]:
    """``(tick, shape, header size)`` of a binary frame, STA1 or STA3."""
    magic = bytes(data[:4])
    header = FRAME3_HEADER if magic == FRAME3_MAGIC else FRAME_HEADER
    if magic not in (FRAME_MAGIC, FRAME3_MAGIC):
        raise ValueError(f"frame: magic {magic!r} is not {FRAME_MAGIC!r} or {FRAME3_MAGIC!r}")
    if len(data) < header.size:
        raise ValueError(f"frame: {len(data)} bytes is shorter than the {header.size}-byte header")
    _, tick, *shape = header.unpack_from(data)
    return tick, tuple(shape), header.size


def decode_frame(data: bytes) -> tuple[int, np.ndarray]:
    """``(tick, active)`` from a binary frame (the inverse of :func:`encode_frame`)."""
    if len(data) < 4:
        raise ValueError(f"frame: {len(data)} bytes is shorter than the 12-byte header")
    tick, shape, offset = frame_shape(data)
    cells = int(np.prod(shape))
    bits = np.frombuffer(data, dtype=np.uint8, offset=offset)
    if bits.size != (cells + 7) // 8:
        text = "x".join(map(str, shape))
        raise ValueError(f"frame: {bits.size} payload bytes do not hold {text} bits")
    active = np.unpackbits(bits, count=cells, bitorder="little").astype(bool)
    return tick, active.reshape(shape)


def status_event(*, tick: int, active_count: int, playing: bool, fps: float) -> dict:
    return {
        "type": "status",
        "tick": int(tick),
        "active_count": int(active_count),
        "playing": bool(playing),
        "fps": float(fps),
    }


#: A paint of more cells than this sends its reset without them (viewers fetch the grid).
MAX_EVENT_CELLS = 65536


def reset_event(reason: str, session: dict, *, cells=None, obstacle=None, cost=None) -> dict:
    """``cells``: an int (k, ndim) array of painted cells (left out when over the limit),
    painted as obstacles/free (``obstacle``) or with a traversal ``cost`` (then ``cost``
    comes instead of ``obstacle``)."""
    event: dict[str, Any] = {"type": "reset", "reason": reason, "session": session}
    if cells is not None:
        cells = np.asarray(cells, dtype=np.int64)
        cells = cells.reshape(-1, cells.shape[-1] if cells.ndim == 2 else 2)
        if len(cells) <= MAX_EVENT_CELLS:
            event["cells"] = cells.tolist()
        if cost is None:
            event["obstacle"] = bool(obstacle)
        else:
            event["cost"] = float(cost)
    return event


def edit_event(reason: str, session: dict, **painted) -> dict:
    """A change the running field follows without restarting (``reason`` paint, goal or
    cost): like :func:`reset_event` (same ``cells``/``obstacle``), but the tick goes on."""
    event = reset_event(reason, session, **painted)
    event["type"] = "edit"
    return event


def robot_event(cell, state: str, step: int, **extra) -> dict:
    """The session's robot moved or changed state (``step``: steps walked so far)."""
    return {
        "type": "robot",
        "cell": [int(v) for v in cell],
        "state": state,
        "step": int(step),
        **extra,
    }


def movers_event(movers: list[dict], tick: int) -> dict:
    """The session's moving obstacles after a move (``cells``: two corners, ``velocity``)."""
    return {"type": "movers", "movers": movers, "tick": int(tick)}


def fleet_event(reason: str, fleet: dict | None, tick: int) -> dict:
    """The session's whole fleet (plans included; null when it is gone) after it was set,
    replanned, cleared or dropped (``reason``: set, replan, cleared, dropped: why)."""
    return {"type": "fleet", "reason": reason, "fleet": fleet, "tick": int(tick)}


def fleet_step_event(cells: list, step: int, state: str, steps: int, tick: int) -> dict:
    """The fleet's agents after one tick's step along their plans (``reason`` step)."""
    return {
        "type": "fleet",
        "reason": "step",
        "cells": cells,
        "step": int(step),
        "steps": int(steps),
        "state": state,
        "tick": int(tick),
    }


def car_event(reason: str, car: dict | None, tick: int) -> dict:
    """The session's whole car (its path included; null when it is gone) after it was set,
    replanned, cleared or dropped, or while it plans (``reason``: set, planning, replan,
    cleared, dropped: why)."""
    return {"type": "car", "reason": reason, "car": car, "tick": int(tick)}


def car_step_event(
    pose: list, index: int, reverse: bool, state: str, steps: int, tick: int
) -> dict:
    """The car after one tick's step along its path (``reason`` step): its pose [m, m, rad]
    and that pose's index in the path's poses."""
    return {
        "type": "car",
        "reason": "step",
        "pose": pose,
        "index": int(index),
        "reverse": bool(reverse),
        "state": state,
        "steps": int(steps),
        "tick": int(tick),
    }


def reached_event(tick: int) -> dict:
    return {"type": "reached", "tick": int(tick)}


def path_event(result: dict) -> dict:
    return {"type": "path", **result}


def error_event(detail: str) -> dict:
    return {"type": "error", "detail": str(detail)}


#: Why a session closed (the ``reason`` of a ``closed`` event).
CLOSE_REASONS = ("deleted", "evicted after being idle", "closed (server stopping)")


def closed_event(reason: str) -> dict:
    """The last event of a session: ``reason`` is one of :data:`CLOSE_REASONS`."""
    if reason not in CLOSE_REASONS:
        raise ValueError(f"reason: expected one of {CLOSE_REASONS}, got {reason!r}")
    return {"type": "closed", "reason": reason}


SHOWN_CHARS = 100  # a value quoted in an error event is cut to about this many characters


def _shown(value) -> str:
    """``repr(value)`` cut to about 100 characters: an error event never echoes a command."""
    text = repr(value)
    return text if len(text) <= SHOWN_CHARS else text[: SHOWN_CHARS - 3] + "..."


def parse_command(text: str | bytes) -> dict:
    """A validated client command from a websocket message; ``ValueError`` names the problem.

    Returns ``{"type": "play", "fps": float}``, ``{"type": "pause"}``,
    ``{"type": "step", "ticks": int}`` or ``{"type": "reset"}``.
    """
    if isinstance(text, bytes):
        raise ValueError("command: binary messages are not commands; send JSON text")
    try:
        msg = json.loads(text)
    except (ValueError, RecursionError) as exc:  # JSONDecodeError, or > 4300 digits
        raise ValueError(f"command: not valid JSON ({json_error_reason(exc)})") from None
    if not isinstance(msg, dict):
        raise ValueError(f"command: expected a JSON object, got {type(msg).__name__}")
    kind = msg.get("type", msg.get("cmd"))
    if kind not in COMMANDS:
        raise ValueError(
            f"type: unknown command {_shown(kind)} (expected one of {', '.join(COMMANDS)})"
        )
    if kind == "play":
        fps = msg.get("fps", 30)
        if (
            isinstance(fps, bool)
            or not isinstance(fps, int | float)
            or not (MIN_FPS <= fps <= MAX_FPS)
        ):
            raise ValueError(f"fps: must be a number from 1 to 120, got {_shown(fps)}")
        return {"type": "play", "fps": float(fps)}
    if kind == "step":
        ticks = msg.get("ticks", 1)
        if isinstance(ticks, bool) or not isinstance(ticks, int) or ticks < 1:
            raise ValueError(f"ticks: must be a positive integer, got {_shown(ticks)}")
        return {"type": "step", "ticks": ticks}
    return {"type": kind}


# -- the LTA over REST (GET /api/sessions/{id}/lta) --------------------------------------
LTA_ROWS_PER_CHUNK = 16
LTA_CELLS_PER_CHUNK = 3 << 16  # a multiple of 3: each chunk is whole base64 groups


def _lta_head(tick: int, lta: np.ndarray, **extra) -> str:
    *_, height, width = lta.shape
    head = {"tick": int(tick), "height": height, "width": width, **extra}
    if lta.ndim != 2:
        head["shape"] = [int(n) for n in lta.shape]
    return json.dumps(head, separators=(",", ":"))[:-1]


def lta_json_chunks(tick: int, lta: np.ndarray) -> Iterator[bytes]:
    """``{"tick", "height", "width", "lta": [[...], ...]}`` a few rows (3-D: slices, and
    ``"shape"``) at a time."""
    yield (_lta_head(tick, lta) + ',"lta":[').encode()
    for i in range(0, lta.shape[0], LTA_ROWS_PER_CHUNK):
        rows = (
            json.dumps(row.tolist(), separators=(",", ":"))
            for row in lta[i : i + LTA_ROWS_PER_CHUNK]
        )
        yield ((b"," if i else b"") + ",".join(rows).encode())
    yield b"]}"


LTA_JSON_PIECE_CELLS = 1 << 16  # values orjson encodes in one call (~1 ms of the GIL)


def lta_json_pieces(lta: np.ndarray) -> list[bytes]:
    """The LTA as nested JSON lists, non-finite values null (as ``PlanResult.to_dict``
    gives it), in pieces of a block of rows each: one ``orjson.dumps`` over 16.7 M values
    held the GIL, and so the event loop, for a second; between pieces the loop runs, and
    sent piece by piece no write of the answer copies all of it at once."""
    import orjson

    a = np.asarray(lta, dtype=float)
    if a.ndim <= 1 or a.size <= LTA_JSON_PIECE_CELLS:
        return [orjson.dumps(np.ascontiguousarray(a), option=orjson.OPT_SERIALIZE_NUMPY)]
    step = max(1, LTA_JSON_PIECE_CELLS // (a[0].size or 1))
    pieces = []
    for i in range(0, a.shape[0], step):
        rows = np.ascontiguousarray(a[i : i + step])
        block = orjson.dumps(rows, option=orjson.OPT_SERIALIZE_NUMPY)
        pieces.append((b"," if i else b"[") + block[1:-1])
    pieces.append(b"]")
    return pieces


def with_lta(head: bytes, lta: np.ndarray | None) -> list[bytes]:
    """The JSON object ``head`` with ``"lta"`` (nested lists, or null) added at its end, in
    pieces (:func:`lta_json_pieces`)."""
    sep = b',"lta":' if head != b"{}" else b'"lta":'
    if lta is None:
        return [head[:-1] + sep + b"null}"]
    return [head[:-1] + sep, *lta_json_pieces(lta), b"}"]


def lta_base64(lta: np.ndarray) -> str:
    """The LTA as one base64 string of little-endian float32, C order (plan answers)."""
    flat = np.asarray(lta).reshape(-1)
    return b"".join(
        base64.b64encode(flat[i : i + LTA_CELLS_PER_CHUNK].astype("<f4").tobytes())
        for i in range(0, flat.size, LTA_CELLS_PER_CHUNK)
    ).decode("ascii")


def lta_base64_chunks(tick: int, lta: np.ndarray) -> Iterator[bytes]:
    """``{"tick", "height", "width", "encoding": "base64", "dtype": "<f4", "lta": "..."}``:
    base64 of the LTA as little-endian float32, row-major (cell (r, c) at ``r * width + c``;
    3-D: C order, with ``"shape"``).
    """
    flat = lta.reshape(-1)
    yield (_lta_head(tick, lta, encoding="base64", dtype="<f4") + ',"lta":"').encode()
    for i in range(0, flat.size, LTA_CELLS_PER_CHUNK):  # small pieces: short GIL holds
        yield base64.b64encode(flat[i : i + LTA_CELLS_PER_CHUNK].astype("<f4").tobytes())
    yield b'"}'
