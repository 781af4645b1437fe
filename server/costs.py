"""The one place per-cell costs and goal lists are checked on their way in (docs/design.md §10.4).

A cost layer has the grid's shape; a move into cell ``m`` costs the metric's move cost
times ``cost[m]``; every value is ``>= 1`` or blocked. It travels as

- nested lists of numbers, one level per axis (``null`` = blocked, as JSON has no
  infinity), or
- packed: ``{"shape": [d0, ...], "dtype": "uint8"|"uint16"|"float32"|"float64",
  "data": base64 of the little-endian values in C order}`` (``inf`` = blocked in the
  float dtypes). Answers use ``float32``.

:func:`cost_from_json` checks the shape against the grid's and the text's length before it
decodes anything; every error names the field (``cost``, ``cost.data``, ...), so the
routes answer 422 with it.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Iterator, Sequence

import numpy as np
from neurofield.server.errors import on_wire
from neurofield.server.grids import decode_base64

from neurofield import core

#: Packed cost dtypes and their little-endian numpy types.
COST_DTYPES = {"uint8": "|u1", "uint16": "<u2", "float32": "<f4", "float64": "<f8"}
_NUMBER_TYPES = (int, float)


def _shape_text(shape) -> str:
    return "x".join(str(n) for n in shape)


def check_field_costs(layer: np.ndarray | None, *, field: str = "cost") -> np.ndarray | None:
    """``layer`` when a session's field can run on it (whole-number costs, ``inf`` =
    blocked), else ``ValueError`` saying what would work: a session's wave is a neural
    field whatever its ``params.engine``, so another engine is no way out there.

    >>> check_field_costs(np.array([[1.0, 2.5]]))
    Traceback (most recent call last):
    ...
    ValueError: cost: a session's wave is the neural field, ... round them (2 or 3 here), ...
    """
    if layer is None:
        return None
    finite = layer[np.isfinite(layer)]
    bad = finite[finite != np.round(finite)]
    if bad.size:
        v = float(bad[0])
        raise ValueError(
            f"{field}: a session's wave is the neural field, which realises costs as "
            "conduction delays of whole ticks, whatever params.engine says, so its cost "
            f"layer needs whole numbers (got {v:g}): round them ({math.floor(v):g} or "
            f"{math.ceil(v):g} here), or plan with these costs statelessly (POST /api/plan "
            "with engine 'exact' or 'relaxation')"
        )
    return layer


def cost_from_json(value, shape: Sequence[int], *, field: str = "cost") -> np.ndarray | None:
    """The float64 cost layer of a request's ``cost`` for a grid of ``shape`` (None stays
    None); ``ValueError`` naming ``field`` when it is not one.

    >>> cost_from_json([[1, 2], [None, 4.5]], (2, 2)).tolist()
    [[1.0, 2.0], [inf, 4.5]]
    >>> cost_from_json({"shape": [1, 3], "dtype": "uint8", "data": "AQIJ"}, (1, 3)).tolist()
    [[1.0, 2.0, 9.0]]
    """
    if value is None:
        return None
    if hasattr(value, "model_dump"):  # the request model's packed form
        value = value.model_dump()
    shape = tuple(int(n) for n in shape)
    if isinstance(value, np.ndarray):
        if value.shape != shape or value.dtype.kind not in "iuf":
            raise ValueError(
                f"{field}: expected numbers of the grid's shape {_shape_text(shape)}, got "
                f"{value.dtype} of shape {_shape_text(value.shape)}"
            )
        arr = value.astype(np.float64)
    elif isinstance(value, dict):
        arr = _packed(value, shape, field)
    elif isinstance(value, list):
        arr = _nested(value, shape, field)
    else:
        raise ValueError(
            f"{field}: expected nested lists of numbers or "
            '{"shape": [...], "dtype": "uint8"|"float32"|..., "data": "<base64>"}'
        )
    return _check_values(arr, field)


def _nested(value: list, shape: tuple, field: str) -> np.ndarray:
    try:
        obj = np.array(value, dtype=object)
    except ValueError:
        obj = None
    if obj is None or obj.shape != shape:
        got = "ragged lists" if obj is None else _shape_text(obj.shape) or "a scalar"
        raise ValueError(
            f"{field}: expected nested lists of the grid's shape {_shape_text(shape)} "
            f"(one level per axis), got {got}"
        )
    flat = obj.ravel()
    kinds = set(map(type, flat))
    if not kinds <= {int, float, type(None)}:
        bad = next(v for v in flat if not (type(v) in _NUMBER_TYPES or v is None))
        raise ValueError(f"{field}: expected numbers (or null = blocked), got {bad!r}")
    if type(None) in kinds:
        flat = np.array([math.inf if v is None else v for v in flat], dtype=np.float64)
    else:
        try:
            flat = flat.astype(np.float64)
        except OverflowError:
            raise ValueError(f"{field}: a number is too big for a cost") from None
    return flat.reshape(shape)


def _packed(value: dict, shape: tuple, field: str) -> np.ndarray:
    keys = set(value)
    if keys != {"shape", "dtype", "data"}:
        missing = sorted({"shape", "dtype", "data"} - keys)
        extra = sorted(keys - {"shape", "dtype", "data"})
        what = f"missing {', '.join(missing)}" if missing else f"unknown key {extra[0]!r}"
        raise ValueError(f'{field}: a packed cost is {{"shape", "dtype", "data"}} ({what})')
    got = value["shape"]
    if not isinstance(got, list) or not all(type(n) is int for n in got):
        raise ValueError(f"{field}.shape: expected a list of axis lengths, got {got!r}")
    if tuple(got) != shape:
        raise ValueError(
            f"{field}.shape: {_shape_text(got)} is not the grid's shape {_shape_text(shape)}"
        )
    dtype = value["dtype"]
    if dtype not in COST_DTYPES:
        raise ValueError(f"{field}.dtype: expected one of {', '.join(COST_DTYPES)}, got {dtype!r}")
    dt = np.dtype(COST_DTYPES[dtype])
    nbytes = math.prod(shape) * dt.itemsize
    raw = decode_base64(
        value["data"],
        nbytes,
        f"{field}.data",
        f"a {_shape_text(shape)} {dtype} cost is {nbytes} bytes",
    )
    return np.frombuffer(raw, dtype=dt).astype(np.float64).reshape(shape)


def _check_values(arr: np.ndarray, field: str) -> np.ndarray:
    bad = ~(arr >= 1.0)  # NaN and values below 1
    if bad.any():
        where = [int(v) for v in np.argwhere(bad)[0]]
        got = float(arr[tuple(where)])
        raise ValueError(f"{field}: every cost must be >= 1 (or blocked), got {got!r} at {where}")
    arr = np.ascontiguousarray(arr)
    arr.flags.writeable = False
    return arr


#: Stands for a big cost layer's ``data`` in a body built without it (``pieces.with_later``).
COST_LATER = "="  # never the base64 of real values
COST_MARKER = b'"data":"="'
_COST_PIECE_VALUES = 3 << 16  # float32 values per base64 piece: whole base64 groups


def cost_placeholder(cost: np.ndarray) -> dict:
    """``cost_json(cost)`` with ``COST_LATER`` for its data (sent in pieces later)."""
    return {"shape": [int(n) for n in cost.shape], "dtype": "float32", "data": COST_LATER}


def cost_base64_pieces(cost: np.ndarray) -> Iterator[bytes]:
    """The base64 text of ``cost_json(cost)["data"]`` in pieces of ~1 MB (a 4096² layer in
    one call held the GIL ~0.5 s)."""
    flat = np.ascontiguousarray(cost, dtype="<f4").reshape(-1)
    for start in range(0, flat.size, _COST_PIECE_VALUES):
        yield base64.b64encode(flat[start : start + _COST_PIECE_VALUES].tobytes())


def cost_json(cost: np.ndarray | None) -> dict | None:
    """``cost`` as an answer's packed float32 cost (``inf`` = blocked), or None."""
    if cost is None:
        return None
    data = np.ascontiguousarray(cost, dtype="<f4").tobytes()
    return {
        "shape": [int(n) for n in cost.shape],
        "dtype": "float32",
        "data": base64.b64encode(data).decode(),
    }


def check_goals(goal, free: np.ndarray, *, field: str = "goal") -> tuple[tuple[int, ...], ...]:
    """A request's ``goal`` (one cell, or a list of cells) as a non-empty tuple of free
    cells (``core.check_goals``: ``goal`` or ``goal[i]`` named when one is not)."""
    try:
        return core.check_goals(goal, free, field)
    except core.OptionError as exc:
        raise on_wire(exc) from None
