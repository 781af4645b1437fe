"""Checks shared by the map readers and writers (private; see `core.maps`)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

#: Largest grid the readers accept by default (matches the server's ``max_cells``).
DEFAULT_MAX_CELLS = 4096 * 4096
#: Largest text map file the readers accept by default [bytes].
DEFAULT_MAX_TEXT_BYTES = 64 * 1024 * 1024


SHOWN_CHARS = 100  # of a value quoted in an error message


def shown(value) -> str:
    """``repr(value)``, cut to about 100 characters: errors never echo unbounded input."""
    text = repr(value)
    return text if len(text) <= SHOWN_CHARS else text[: SHOWN_CHARS - 3] + "..."


class MapTooLarge(ValueError):
    """A map file over a size limit (cells or bytes); a ``ValueError`` naming the file."""


def check_cells(height: int, width: int, *, name: str, max_cells: int | None) -> None:
    """Refuse a grid of ``height x width`` cells before allocating it."""
    if height < 1 or width < 1:
        raise ValueError(f"{name}: map must be at least 1 x 1, got {height} x {width}")
    if max_cells is not None and height * width > max_cells:
        raise MapTooLarge(
            f"{name}: map is {height} x {width} = {height * width} cells, "
            f"more than the limit of {max_cells}"
        )


def check_shape_cells(shape, *, name: str, max_cells: int | None) -> None:
    """Refuse a grid of ``shape`` (any ndim) before allocating it."""
    shape = tuple(int(n) for n in shape)
    text = " x ".join(str(n) for n in shape)
    if not shape or min(shape) < 1:
        raise ValueError(f"{name}: map must have at least one cell on every axis, got {text}")
    cells = int(np.prod(shape, dtype=object))
    if max_cells is not None and cells > max_cells:
        raise MapTooLarge(
            f"{name}: map is {text} = {cells} cells, more than the limit of {max_cells}"
        )


def read_bytes(path: str | os.PathLike, *, max_bytes: int | None = DEFAULT_MAX_TEXT_BYTES) -> bytes:
    """The file's bytes, refusing files larger than ``max_bytes`` before reading them."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path.name}: is a directory, not a map file")
    size = path.stat().st_size
    if max_bytes is not None and size > max_bytes:
        raise MapTooLarge(f"{path.name}: file is {size} bytes, more than the limit of {max_bytes}")
    return path.read_bytes()


def read_text(path: str | os.PathLike, *, max_bytes: int | None = DEFAULT_MAX_TEXT_BYTES) -> str:
    """The file's text (UTF-8; ASCII is all the text formats need)."""
    path = Path(path)
    data = read_bytes(path, max_bytes=max_bytes)
    return decode_text(data, name=path.name)


def decode_text(data: bytes, *, name: str) -> str:
    """UTF-8 text, or ValueError naming the file when it is binary."""
    if b"\x00" in data[:4096]:
        raise ValueError(f"{name}: looks like a binary file, expected text")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{name}: not valid UTF-8 text (byte {exc.start})") from None
