"""Maps of any ndim: numpy ``.npy`` files and MovingAI's 3-D voxel ``.3dmap`` files.

Private; the public names are re-exported by `core.maps`.

``.npy``: one array as ``np.save`` writes it (``allow_pickle=False``), any ndim >= 1, either
``bool`` (True = free) or integers that are all 0 (blocked) or 1 (free). The header's shape
and dtype are checked before the data is read.

``.3dmap`` (Brewer & Sturtevant, "Benchmarks for Pathfinding in 3D Voxel Space", SoCS 2018;
the Warframe maps on movingai.com)::

    voxel X Y Z
    x y z
    x y z
    ...

one line per *blocked* voxel, 0-based, ``0 <= x < X`` and so on (a ``rev_voxel X Y Z``
header, used by some dense 3-D maps, lists the *free* voxels instead; it is read, and
written back as ``voxel``). Read as ``free`` of shape
``(X, Y, Z)`` with ``free[x, y, z] == False`` for each listed voxel: axes in the file's
order, nothing transposed (for our buildings, whose axis 0 is up, pass
``free.transpose(2, 0, 1)`` if the file's z is up). Writing lists the blocked voxels in C
order (x, then y, then z ascending), so reading a written file and writing it again gives
the same bytes; a listed voxel may repeat on reading (it is blocked once).
"""

from __future__ import annotations

import io
import os
import re
from pathlib import Path
from tokenize import TokenError

import numpy as np

from .._validate import check_free
from ._common import (
    DEFAULT_MAX_CELLS,
    DEFAULT_MAX_TEXT_BYTES,
    SHOWN_CHARS,
    check_shape_cells,
    decode_text,
    read_bytes,
    shown,
)

NPY_MAGIC = b"\x93NUMPY"
_VOXEL_HEADER = re.compile(r"(voxel|rev_voxel)[ \t]+(\d+)[ \t]+(\d+)[ \t]+(\d+)")
# every line after the header: blank, or three non-negative integers
_VOXEL_BODY = re.compile(r"(?:[ \t]*(?:\d+[ \t]+\d+[ \t]+\d+)?[ \t]*\r?(?:\n|\Z))*")


# --- .npy -----------------------------------------------------------------------------


def _invalid(name: str, exc: BaseException) -> ValueError:
    """``"<name>: not a valid .npy file (<why>)"``, the why cut to about 100 characters
    (numpy quotes the whole header, which the upload may make any length)."""
    why = str(exc).replace("\n", " ")
    if len(why) > SHOWN_CHARS:
        why = why[: SHOWN_CHARS - 3] + "..."
    return ValueError(f"{name}: not a valid .npy file ({why})")


def _npy_header(fh, name: str) -> tuple[tuple[int, ...], bool, np.dtype]:
    try:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            return np.lib.format.read_array_header_1_0(fh)
        if version == (2, 0):
            return np.lib.format.read_array_header_2_0(fh)
    except (ValueError, SyntaxError, TokenError, RecursionError, MemoryError) as exc:
        # numpy parses the header as a Python literal: any of these may come out of it
        raise _invalid(name, exc) from None
    raise ValueError(f"{name}: .npy format version {version[0]}.{version[1]} is not supported")


def decode_npy_map(
    data: bytes, *, name: str = "map.npy", max_cells: int | None = DEFAULT_MAX_CELLS
) -> np.ndarray:
    """Grid (bool, any ndim >= 1, True = free) from the bytes of a ``.npy`` file.

    >>> import io
    >>> buf = io.BytesIO(); np.save(buf, np.array([[1, 0, 1]], dtype=np.uint8))
    >>> decode_npy_map(buf.getvalue()).tolist()
    [[True, False, True]]
    """
    if not data.startswith(NPY_MAGIC):
        raise ValueError(f"{name}: not a .npy file (no \\x93NUMPY magic)")
    fh = io.BytesIO(data)
    shape, _fortran, dtype = _npy_header(fh, name)
    if len(shape) == 0:
        raise ValueError(f"{name}: holds a single value; a map needs at least one axis")
    check_shape_cells(shape, name=name, max_cells=max_cells)
    if dtype.kind not in "biu":
        raise ValueError(
            f"{name}: dtype {dtype} is not a map (use bool, True = free, or integers 0/1)"
        )
    fh.seek(0)
    try:
        arr = np.load(fh, allow_pickle=False)
    except ValueError as exc:  # truncated data
        raise _invalid(name, exc) from None
    if arr.dtype.kind != "b":
        bad = (arr != 0) & (arr != 1)
        if bad.any():
            where = tuple(int(i) for i in np.argwhere(bad)[0])
            raise ValueError(
                f"{name}: value {arr[where]} at {list(where)}; integer maps hold 0 (blocked) "
                "or 1 (free)"
            )
    return np.ascontiguousarray(arr != 0)


def read_npy_map(
    path: str | os.PathLike,
    *,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = None,
) -> np.ndarray:
    """Grid (bool, any ndim >= 1, True = free) from a ``.npy`` file (see the module doc)."""
    path = Path(path)
    if max_bytes is None and max_cells is not None:
        max_bytes = 8 * max_cells + 64 * 1024  # int64 cells and the header
    with open(path, "rb") as fh:  # the header first: refuse a huge array before reading it
        head = fh.read(64 * 1024)
    if head.startswith(NPY_MAGIC):
        shape, _, _ = _npy_header(io.BytesIO(head), path.name)
        check_shape_cells(shape, name=path.name, max_cells=max_cells)
    return decode_npy_map(
        read_bytes(path, max_bytes=max_bytes), name=path.name, max_cells=max_cells
    )


def encode_npy_map(free: np.ndarray) -> bytes:
    """The bytes of a ``.npy`` file holding ``free`` (bool, C order)."""
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(check_free(free)), allow_pickle=False)
    return buf.getvalue()


# --- .3dmap ---------------------------------------------------------------------------


def _voxel_line_error(lines: list[str], shape: tuple[int, int, int], name: str) -> str:
    """The message for the first bad line after the header (the slow, exact check)."""
    for number, line in enumerate(lines[1:], start=2):
        words = line.split()
        if not words:
            continue
        if len(words) != 3 or not all(w.isdigit() and w.isascii() for w in words):
            got = shown(line)
            return f"{name}: line {number}: expected 'x y z' (three integers >= 0), got {got}"
        for axis, (word, size) in enumerate(zip(words, shape, strict=True)):
            if int(word) >= size:
                return (
                    f"{name}: line {number}: {'xyz'[axis]} = {word} is outside the map "
                    f"(0..{size - 1})"
                )
    return f"{name}: malformed voxel list"


def parse_voxel_map(
    text: str, *, name: str = "map.3dmap", max_cells: int | None = DEFAULT_MAX_CELLS
) -> np.ndarray:
    """Grid (bool X x Y x Z, True = free) from the text of a MovingAI ``.3dmap`` file.

    >>> free = parse_voxel_map("voxel 2 1 3\\n0 0 2\\n1 0 0\\n")
    >>> free.shape, free.tolist()
    ((2, 1, 3), [[[True, True, False]], [[False, True, True]]])
    """
    first, _, body = text.partition("\n")
    match = _VOXEL_HEADER.fullmatch(first.strip())
    if match is None:
        raise ValueError(
            f"{name}: line 1: expected 'voxel X Y Z' (a MovingAI .3dmap), got {shown(first)}"
        )
    listed_free = match.group(1) == "rev_voxel"
    shape = tuple(int(v) for v in match.groups()[1:])
    check_shape_cells(shape, name=name, max_cells=max_cells)
    if _VOXEL_BODY.fullmatch(body) is None:
        raise ValueError(_voxel_line_error(text.splitlines(), shape, name))
    coords = np.array(body.split(), dtype=np.int64).reshape(-1, 3)
    if (coords >= np.array(shape)).any():
        raise ValueError(_voxel_line_error(text.splitlines(), shape, name))
    free = np.full(shape, not listed_free, dtype=bool)  # voxel: listed = blocked
    free[coords[:, 0], coords[:, 1], coords[:, 2]] = listed_free
    return free


def read_voxel_map(
    path: str | os.PathLike,
    *,
    max_cells: int | None = DEFAULT_MAX_CELLS,
    max_bytes: int | None = DEFAULT_MAX_TEXT_BYTES,
) -> np.ndarray:
    """Grid (bool X x Y x Z, True = free) from a MovingAI ``.3dmap`` file."""
    path = Path(path)
    data = read_bytes(path, max_bytes=max_bytes)
    return parse_voxel_map(decode_text(data, name=path.name), name=path.name, max_cells=max_cells)


def format_voxel_map(free: np.ndarray) -> str:
    """The text of a ``.3dmap`` file for a 3-D grid: the header, then every blocked voxel
    in C order.

    >>> print(format_voxel_map(np.array([[[True, False]], [[False, True]]])), end="")
    voxel 2 1 2
    0 0 1
    1 0 0
    """
    free = check_free(free, ndim=3)
    head = "voxel {} {} {}\n".format(*free.shape)
    blocked = np.argwhere(~free)
    if not len(blocked):
        return head
    buf = io.StringIO()
    np.savetxt(buf, blocked, fmt="%d", delimiter=" ", newline="\n")
    return head + buf.getvalue()


def write_voxel_map(path: str | os.PathLike, free: np.ndarray) -> None:
    """Write a 3-D grid as a MovingAI ``.3dmap`` file."""
    Path(path).write_text(format_voxel_map(free), encoding="ascii", newline="\n")
