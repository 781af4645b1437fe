"""Text rows: ``.`` free, ``#`` or ``@`` blocked, one row per line (the REST API's grid format);
3-D maps as slices of rows with a blank line between slices.

Private; the public names are re-exported by `core.maps`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._validate import check_free
from ._common import DEFAULT_MAX_CELLS, check_cells, check_shape_cells, decode_text, read_bytes

FREE_CHARS = frozenset(".")
BLOCKED_CHARS = frozenset("#@")
_FREE, _HASH, _AT = ord("."), ord("#"), ord("@")  # FREE_CHARS, BLOCKED_CHARS as bytes


def rows_to_free(rows: Sequence[str]) -> np.ndarray | None:
    """Fast path of `parse_rows` for well-formed rows: one numpy pass instead of a Python
    loop per row. ``None`` when anything is off, so that `parse_rows` (the reference)
    produces the error message.

    >>> rows_to_free(["..", "#."]).tolist()
    [[True, True], [False, True]]
    >>> rows_to_free(["..", "x."]) is None
    True
    """
    if isinstance(rows, str) or len(rows) == 0:
        return None
    try:  # C loops: a 256-row grid in ~20 us instead of ~300 us of per-row checks
        widths = list(map(len, rows))
        data = "".join(rows).encode("ascii")  # TypeError unless every row is a str
    except (TypeError, UnicodeEncodeError):
        return None
    width = widths[0]
    if width == 0 or widths.count(width) != len(widths):
        return None
    codes = np.frombuffer(data, dtype=np.uint8)
    free = codes == _FREE
    known = np.count_nonzero(free) + np.count_nonzero(codes == _HASH)
    # "@" counted only when "." and "#" leave cells over (format_rows writes no "@")
    if known != codes.size and known + np.count_nonzero(codes == _AT) != codes.size:
        return None
    return free.reshape(len(rows), width)


def parse_rows(rows: Sequence[str]) -> np.ndarray:
    """Grid from text rows: ``.`` free, ``#`` or ``@`` blocked; all rows equally long.

    >>> parse_rows(["..", "#."]).tolist()
    [[True, True], [False, True]]
    """
    if isinstance(rows, str) or len(rows) == 0:
        raise ValueError("rows must be a non-empty list of strings")
    width = len(rows[0])
    if width == 0:
        raise ValueError("rows: row 0 is empty")
    free = np.empty((len(rows), width), dtype=bool)
    for i, row in enumerate(rows):
        if not isinstance(row, str):
            raise ValueError(f"rows: row {i} is not a string")
        if len(row) != width:
            raise ValueError(f"rows: row {i} has {len(row)} cells, row 0 has {width}")
        bad = set(row) - FREE_CHARS - BLOCKED_CHARS
        if bad:
            ch = sorted(bad)[0]
            raise ValueError(
                f"rows: row {i}, column {row.index(ch)}: unknown character {ch!r} "
                "(use '.' for free, '#' or '@' for obstacles)"
            )
        free[i] = np.frombuffer(row.encode("ascii"), dtype=np.uint8) == ord(".")
    return free


def format_rows(free: np.ndarray) -> list[str]:
    """Text rows from a grid: ``.`` free, ``#`` blocked.

    >>> format_rows(np.array([[True, False]]))
    ['.#']
    """
    free = np.asarray(free, dtype=bool)
    if free.ndim != 2:
        raise ValueError(f"free must be a 2-D array, got shape {free.shape}")
    chars = np.where(free, ord("."), ord("#")).astype(np.uint8)
    return [bytes(r).decode("ascii") for r in chars]


def _parse_block(rows: list[str], *, name: str, where: str) -> np.ndarray:
    fast = rows_to_free(rows)
    if fast is not None:
        return fast
    try:
        return parse_rows(rows)
    except ValueError as exc:
        raise ValueError(f"{name}: {where}{str(exc).removeprefix('rows: ')}") from None


def parse_text_map(
    text: str, *, name: str = "map.txt", max_cells: int | None = DEFAULT_MAX_CELLS
) -> np.ndarray:
    """Grid from the text of a rows file (``.`` free, ``#``/``@`` blocked, one row a line).

    A 3-D map is its slices along axis 0, each a block of rows, one blank line between
    slices (what `format_text_map` writes); a file of one block is 2-D.

    >>> parse_text_map("..#\\n@..\\n").tolist()
    [[True, True, False], [False, True, True]]
    >>> parse_text_map("..\\n\\n#.\\n").tolist()
    [[[True, True]], [[False, True]]]
    """
    rows = [line.rstrip() for line in text.splitlines()]
    while rows and not rows[-1]:
        rows.pop()
    while rows and not rows[0]:
        rows.pop(0)
    if not rows:
        raise ValueError(f"{name}: no map rows (file is empty)")
    blocks: list[list[str]] = [[]]
    for row in rows:
        if row:
            blocks[-1].append(row)
        elif blocks[-1]:
            blocks.append([])
    if len(blocks) == 1:
        check_cells(len(rows), max(len(r) for r in rows), name=name, max_cells=max_cells)
        return _parse_block(rows, name=name, where="")
    height, width = len(blocks[0]), max(len(r) for r in blocks[0])
    for k, block in enumerate(blocks[1:], start=1):
        if len(block) != height:
            raise ValueError(
                f"{name}: slice {k} has {len(block)} rows, slice 0 has {height} "
                "(3-D maps: equal slices of rows, one blank line between slices)"
            )
    check_shape_cells((len(blocks), height, width), name=name, max_cells=max_cells)
    slices = [_parse_block(b, name=name, where=f"slice {k}, ") for k, b in enumerate(blocks)]
    for k, s in enumerate(slices):
        if s.shape != slices[0].shape:
            raise ValueError(
                f"{name}: slice {k} has {s.shape[1]} columns, slice 0 has {slices[0].shape[1]}"
            )
    return np.stack(slices)


def format_text_map(free: np.ndarray) -> str:
    """The text of a rows file for a 2-D grid, or a 3-D grid as its slices along axis 0
    with a blank line between slices (`parse_text_map` reads both back; a 3-D grid of one
    slice reads back 2-D).

    >>> print(format_text_map(np.array([[[True, False]], [[False, True]]])), end="")
    .#
    <BLANKLINE>
    #.
    """
    free = check_free(free, ndim=(2, 3))
    if free.ndim == 2:
        return "\n".join(format_rows(free)) + "\n"
    return "\n\n".join("\n".join(format_rows(s)) for s in free) + "\n"


def read_text_map(
    path: str | os.PathLike, *, max_cells: int | None = DEFAULT_MAX_CELLS
) -> np.ndarray:
    """Grid (bool H x W, or D x H x W for slices; True = free) from a text rows file."""
    path = Path(path)
    max_bytes = None if max_cells is None else 2 * max_cells + 64 * 1024
    return parse_text_map(
        decode_text(read_bytes(path, max_bytes=max_bytes), name=path.name),
        name=path.name,
        max_cells=max_cells,
    )


def write_text_map(path: str | os.PathLike, free: np.ndarray) -> None:
    """Write a 2-D or 3-D grid as text rows (``.`` free, ``#`` blocked; see
    `format_text_map`)."""
    Path(path).write_text(format_text_map(free), encoding="ascii", newline="\n")
