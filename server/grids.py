"""The one place grids and cells are checked on their way in.

Sessions, the routes, the map library and map-file imports all call these, so a grid
over a limit is a ``TooLarge`` (HTTP 413) wherever it comes from, and a bad cell reads
the same everywhere. Shapes and cells have any number of axes (up to ``max_ndim``);
sessions ask for 2 or 3.

A grid arrives as text rows (2-D) or packed (docs/design.md §10.2, any ndim):
``{"shape": [d0, d1, ...], "packed": base64 of np.packbits(free.ravel(), bitorder="little")}``,
C order, bit 1 = free. :func:`grid_from_packed` checks the shape (no zero, ndim, cells,
sides) and the text's length before it decodes or allocates anything.
"""

from __future__ import annotations

import base64
import binascii
import math
from collections.abc import Sequence

import numpy as np
from neurofield.core.maps import format_rows, parse_rows, rows_to_free
from neurofield.server.errors import TooLarge, on_wire
from neurofield.server.wire import MAX_SIDE

from neurofield import core

#: Largest ndim a grid may have unless the settings say otherwise (``max_ndim``).
DEFAULT_MAX_NDIM = 4
#: Base64 characters decoded in one call (a multiple of 4: whole groups), so no single
#: call holds the GIL for long on a big grid.
B64_CHUNK = 1 << 20


def check_shape(
    shape: Sequence[int], *, max_cells: int, field: str = "grid", max_ndim: int | None = None
) -> tuple:
    """``shape`` as a tuple when it has cells and fits the limits (TooLarge / ValueError)."""
    shape = tuple(int(n) for n in shape)
    if not shape or min(shape) < 1:
        raise ValueError(f"{field}: must have at least one cell on every axis, got {shape}")
    if max_ndim is not None and len(shape) > max_ndim:
        raise ValueError(f"{field}: {len(shape)} axes, more than the limit of {max_ndim}")
    cells = math.prod(shape)  # Python ints: exact however big
    if cells > max_cells:
        text = _shape_text(shape)
        raise TooLarge(f"{field}: {text} = {cells} cells is over the limit of {max_cells} cells")
    if max(shape) > MAX_SIDE:
        raise TooLarge(f"{field}: {_shape_text(shape)} has a side over {MAX_SIDE} cells")
    return shape


def check_grid(
    free, *, max_cells: int, ndim: int | Sequence[int] = 2, field: str = "grid"
) -> np.ndarray:
    """``free`` as a fresh bool array of ``ndim`` axes (one of them, for a sequence)
    within the limits."""
    free = np.array(free, dtype=bool, copy=True)
    allowed = (ndim,) if isinstance(ndim, int) else tuple(ndim)
    if free.ndim not in allowed or free.size == 0:
        words = " or ".join(f"{n}-D" for n in allowed)
        raise ValueError(
            f"{field}: must be a non-empty {words} grid, got shape {tuple(free.shape)}"
        )
    check_shape(free.shape, max_cells=max_cells, field=field)
    return free


def grid_from_rows(rows: Sequence[str], *, max_cells: int, field: str = "grid") -> np.ndarray:
    """The bool grid of text rows (size checked before parsing; 422 naming the row)."""
    check_shape((len(rows), len(rows[0]) if rows else 0), max_cells=max_cells, field=field)
    free = rows_to_free(rows)
    if free is not None:
        return free
    try:
        return parse_rows(rows)
    except ValueError as exc:
        raise ValueError(f"{field}.{exc}") from None


def decode_base64(text, nbytes: int, field: str, what: str) -> bytes:
    """The ``nbytes`` bytes of the base64 ``text`` (request field ``field``), decoded in
    pieces; its exact length is checked before anything is decoded (``what`` says why that
    many bytes: "a 2x3 grid packs into 1 bytes"), ValueError naming ``field`` otherwise."""
    chars = 4 * -(-nbytes // 3)
    if not isinstance(text, str):
        raise ValueError(f"{field}: expected a base64 string")
    if len(text) != chars:
        raise ValueError(f"{field}: {what} = {chars} base64 characters, got {len(text)}")
    try:
        data = text.encode("ascii")
        raw = b"".join(
            base64.b64decode(data[i : i + B64_CHUNK], validate=True)
            for i in range(0, len(data), B64_CHUNK)
        )
    except (UnicodeEncodeError, binascii.Error) as exc:
        raise ValueError(f"{field}: not valid base64 ({exc})") from None
    if len(raw) != nbytes:  # padding in the middle of the text
        raise ValueError(f"{field}: not valid base64 (decodes to {len(raw)} bytes)")
    return raw


def grid_from_packed(
    shape: Sequence[int],
    packed: str,
    *,
    max_cells: int,
    max_ndim: int = DEFAULT_MAX_NDIM,
    field: str = "grid",
) -> np.ndarray:
    """The bool grid of a packed grid: ``shape`` and the base64 of its packbits.

    The shape (``<field>.shape``: no zero, at most ``max_ndim`` axes, at most
    ``max_cells`` cells: else ``TooLarge``) and the text's exact length
    (``<field>.packed``) are checked before anything is decoded; bits past the last cell
    (the last byte's padding) are ignored.

    >>> grid_from_packed([2, 3], "Lw==", max_cells=6).tolist()
    [[True, True, True], [True, False, True]]
    """
    if isinstance(shape, str | bytes) or not isinstance(shape, Sequence):
        raise ValueError(f"{field}.shape: expected a list of axis lengths, got {shape!r}")
    shape = check_shape(shape, max_cells=max_cells, field=f"{field}.shape", max_ndim=max_ndim)
    cells = math.prod(shape)
    nbytes = -(-cells // 8)
    raw = decode_base64(
        packed, nbytes, f"{field}.packed", f"a {_shape_text(shape)} grid packs into {nbytes} bytes"
    )
    bits = np.unpackbits(np.frombuffer(raw, dtype=np.uint8), count=cells, bitorder="little")
    return bits.view(bool).reshape(shape)


def free_from_grid(
    grid, *, max_cells: int, max_ndim: int = DEFAULT_MAX_NDIM, field: str = "grid"
) -> np.ndarray:
    """The bool grid a request's ``Grid`` model carries: text rows (2-D; rows already
    parsed by ``server.bodies`` are only checked against the limits) or packed (any ndim)."""
    free = getattr(grid, "_free", None)
    if free is not None:
        check_shape(free.shape, max_cells=max_cells, field=field)
        return free
    if getattr(grid, "packed", None) is not None:
        return grid_from_packed(
            grid.shape, grid.packed, max_cells=max_cells, max_ndim=max_ndim, field=field
        )
    return grid_from_rows(grid.rows, max_cells=max_cells, field=field)


def check_cell(name: str, cell, free: np.ndarray) -> tuple[int, ...] | None:
    """``cell`` as a tuple when it is a free cell of ``free`` (``core.check_cell``, its
    error as the wire says it); None stays None."""
    if cell is None:
        return None
    try:
        return core.check_cell(cell, free, name)
    except core.OptionError as exc:
        raise on_wire(exc) from None


def plane(shape) -> tuple[int, int]:
    """``(height, width)`` of a shape: its last two axes (1 x n for 1-D), the plane a page
    or a frame shows."""
    shape = tuple(int(n) for n in shape)
    return (1, shape[0]) if len(shape) == 1 else shape[-2:]


def check_periodic(periodic, shape: tuple, *, field: str = "periodic") -> tuple[bool, ...]:
    """``periodic`` (a bool, or one bool per axis) as one bool per axis of ``shape``
    (``core.check_periodic``: a wrapped axis needs at least 3 cells), its error as the wire
    says it."""
    try:
        return core.check_periodic(periodic, tuple(shape), field)
    except core.OptionError as exc:
        raise on_wire(exc) from None


def check_cells(cells, shape: tuple, *, field: str = "cells") -> np.ndarray:
    """``cells`` as an int64 ``(k, ndim)`` array of cells inside ``shape``."""
    ndim = len(shape)
    try:
        if isinstance(cells, np.ndarray) and cells.dtype.kind in "iu":
            arr = cells.astype(np.int64, copy=False)
        else:
            arr = np.asarray(list(cells if cells is not None else ()), dtype=np.int64)
    except (TypeError, ValueError, OverflowError):
        raise ValueError(f"{field}: expected a list of {_cells_words(ndim)}") from None
    if arr.size == 0:
        arr = np.zeros((0, ndim), dtype=np.int64)
    if arr.ndim != 2 or arr.shape[1] != ndim:
        raise ValueError(f"{field}: expected a list of {_cells_words(ndim)}")
    bad = ((arr < 0) | (arr >= np.asarray(shape))).any(axis=1)
    if bad.any():
        text = "[" + ", ".join(map(str, arr[np.argmax(bad)])) + "]"
        raise ValueError(f"{field}: {text} is outside the {_shape_text(shape)} grid")
    return arr


def _shape_text(shape) -> str:
    return "x".join(str(n) for n in shape)


def _cell_words(ndim: int) -> str:
    return "[row, col]" if ndim == 2 else f"a list of {ndim} indices"


def _cells_words(ndim: int) -> str:
    return "[row, col] pairs" if ndim == 2 else f"cells of {ndim} indices"


def packed_grid(free: np.ndarray) -> dict:
    """``free`` as a packed grid (docs/design.md §10.2): ``{"shape", "packed"}``, the base64 of
    ``np.packbits(free.ravel(), bitorder="little")`` in C order, bit 1 = free."""

    bits = np.packbits(np.ascontiguousarray(free, dtype=bool).ravel(), bitorder="little")
    return {"shape": [int(n) for n in free.shape], "packed": base64.b64encode(bits).decode()}


#: How a grid is answered: ``rows`` (2-D only), ``packed``, or None = rows in 2-D and
#: packed otherwise (GET ``?grid=``).
GRID_FORMS = ("rows", "packed")


def grid_json(free: np.ndarray, form: str | None = None, *, field: str = "grid") -> dict:
    """``free`` as an answer's ``grid``: text rows (2-D) or packed (docs/design.md §10.2)."""
    if form is None:
        form = "rows" if free.ndim == 2 else "packed"
    if form == "packed":
        return packed_grid(free)
    if form != "rows":
        raise ValueError(f"{field}: expected one of {', '.join(GRID_FORMS)}, got {form!r}")
    if free.ndim != 2:
        raise ValueError(
            f"{field}: text rows are 2-D and this grid is {free.ndim}-D "
            f"({_shape_text(free.shape)}); ask for grid=packed"
        )
    return {"rows": format_rows(free)}
