"""JSON request bodies that may hold a big array, parsed off the event loop.

FastAPI parses a body with ``json.loads`` and validates it with pydantic on the event loop,
both holding the GIL: a 1 M-cell paint took ~3 s, and no other request (``/api/health``
included) was answered meanwhile, even from another thread. The routes that take big
arrays (``cells`` of a paint, ``rows`` of a grid) read their raw body with
:func:`read_body` instead:

- small bodies are parsed exactly as FastAPI would (``json.loads`` + the model);
- big ones in a worker thread: the big array by numpy (``np.frombuffer`` and whole-array
  operations, which release the GIL), the small rest by the model, with a placeholder in
  the array's place. Anything unusual (escapes, ragged rows, numbers out of range, a key
  seen twice) goes the ordinary way, so every answer and every error message is the one
  the model gives.

The routes document their body with :func:`openapi_body`; ``RAW_BODY_MODELS`` are added
to the schema's components by the app.
"""

from __future__ import annotations

import email.message
import json
import re

import numpy as np
from fastapi import Request
from fastapi.exceptions import RequestValidationError
from neurofield.server.errors import Cancelled, json_error_reason
from neurofield.server.offload import heavy
from neurofield.server.schemas import (
    Grid,
    MapPut,
    PaintRequest,
    PlanManyRequest,
    PlanRequest,
    SessionCreate,
    SessionPatch,
)
from pydantic import BaseModel, ValidationError
from starlette.requests import ClientDisconnect

SMALL_BYTES = 64 * 1024  # below this a body is parsed on the loop
#: Below this a body is parsed by pydantic's JSON parser in one call (which holds the GIL
#: throughout: ~1 ms at 1 MiB), at and above it the big array by numpy, in pieces.
NUMPY_BYTES = 1 << 20
CHUNK = 1 << 18  # bytes of a big array numpy takes in one pass
ROWS_PLACEHOLDER = "\x00rows parsed by server.bodies\x00"
RAW_BODY_MODELS = (PaintRequest, PlanRequest, PlanManyRequest, SessionCreate, SessionPatch, MapPut)
_NOT_AN_OBJECT = {
    "type": "model_attributes_type",
    "loc": ("body",),
    "msg": "Input should be a valid dictionary or object to extract fields from",
    "input": None,
}

_ARRAY_AFTER_KEY = re.compile(rb"\s*:\s*\[")
# byte classes inside the big arrays
_WS, _DIGIT, _OPEN, _CLOSE, _COMMA, _QUOTE, _CELL = 1, 2, 3, 4, 5, 6, 7
_CLASS = np.zeros(256, dtype=np.uint8)  # 0: not allowed here
_CLASS[[ord(c) for c in " \t\n\r"]] = _WS
_CLASS[ord("0") : ord("9") + 1] = _DIGIT
_CLASS[ord("[")], _CLASS[ord("]")], _CLASS[ord(",")] = _OPEN, _CLOSE, _COMMA
_CLASS[ord('"')] = _QUOTE
_CLASS[[ord(c) for c in ".#@"]] = _CELL
_DOT, _HASH, _AT, _QUOTE_BYTE = (ord(c) for c in '.#@"')


def add_body_schemas(schema: dict) -> dict:
    """Put ``RAW_BODY_MODELS`` (and the models they use) in an OpenAPI ``schema``'s
    components, where :func:`openapi_body` refers to them."""
    components = schema.setdefault("components", {}).setdefault("schemas", {})
    for model in RAW_BODY_MODELS:
        body = model.model_json_schema(ref_template="#/components/schemas/{model}")
        for name, sub in body.pop("$defs", {}).items():
            components.setdefault(name, sub)
        components.setdefault(model.__name__, body)
    return schema


def openapi_body(model: type[BaseModel]) -> dict:
    """``openapi_extra`` documenting a route's JSON body read by :func:`read_body`."""
    ref = {"$ref": f"#/components/schemas/{model.__name__}"}
    return {"requestBody": {"required": True, "content": {"application/json": {"schema": ref}}}}


async def read_raw(request: Request) -> bytes:
    """The request's raw body after checking it is JSON (422 as FastAPI answers), for
    routes that parse it themselves off the loop (:func:`parse`)."""
    ctype = request.headers.get("content-type")
    if ctype is not None and ctype != "application/json":  # the usual value: no parsing
        message = email.message.Message()
        message["content-type"] = ctype
        subtype = message.get_content_subtype()
        if message.get_content_maintype() != "application" or not (
            subtype == "json" or subtype.endswith("+json")
        ):
            raise RequestValidationError([_NOT_AN_OBJECT])
    try:
        return await request.body()
    except ClientDisconnect:  # gone, or refused mid-body by BodyLimit (which answered)
        raise Cancelled("body: the client went away") from None


async def read_body(request: Request, model: type[BaseModel]):
    """The request's JSON body validated as ``model`` (422 ``RequestValidationError`` as
    FastAPI raises it); a big one is parsed in a worker thread."""
    raw = await read_raw(request)
    if len(raw) < SMALL_BYTES:
        return parse(model, raw)
    return await heavy(request, parse, model, raw)


def parse(model: type[BaseModel], raw: bytes):
    """``model`` from a raw JSON body, the big array by numpy when it can be."""
    if not raw.strip():
        raise RequestValidationError(
            [{"type": "missing", "loc": ("body",), "msg": "Field required", "input": None}]
        )
    if len(raw) < NUMPY_BYTES:
        try:
            # pydantic's own JSON parser, straight to the model: a 256² grid as rows in
            # ~40 us (json.loads and the model take ~10x that); any problem goes the
            # ordinary way below, which names it as FastAPI would
            return model.model_validate_json(raw)
        except ValidationError:
            pass
    else:
        fast = _parse_fast(model, raw)
        if fast is not None:
            return fast
    try:
        data = json.loads(raw)
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise RequestValidationError([_json_error(exc)]) from None
    return _validate(model, data)


def _validate(model: type[BaseModel], data):
    if not isinstance(data, dict):
        raise RequestValidationError([_NOT_AN_OBJECT])
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = [{**e, "loc": ("body", *e["loc"])} for e in exc.errors()]
        raise RequestValidationError(errors) from None


def _json_error(exc: Exception) -> dict:
    if isinstance(exc, json.JSONDecodeError):
        return {
            "type": "json_invalid",
            "loc": ("body", exc.pos),
            "msg": "JSON decode error",
            "input": {},
            "ctx": {"error": exc.msg},
        }
    reason = json_error_reason(exc)
    return {
        "type": "json_invalid",
        "loc": ("body",),
        "msg": "",
        "input": {},
        "ctx": {"error": reason},
    }


def _parse_fast(model: type[BaseModel], raw: bytes):
    key = b'"cells"' if model is PaintRequest else b'"rows"'
    if raw.count(key) != 1:
        return None
    found = _ARRAY_AFTER_KEY.match(raw, raw.index(key) + len(key))
    if found is None:
        return None
    start = found.end() - 1  # the array's "["
    if model is PaintRequest:
        end, cells = _cells(raw, start)
        if cells is None:
            return None
        rest = raw[:start] + b"[]" + raw[end:]
    else:
        end, free = _rows(raw, start)
        if free is None:
            return None
        rest = raw[:start] + json.dumps([ROWS_PLACEHOLDER]).encode() + raw[end:]
    try:
        data = json.loads(rest)
        body = _validate(model, data)
    except (RequestValidationError, ValueError, RecursionError):
        return None  # let the ordinary path name the problem
    if model is PaintRequest:
        if body.cells != []:
            return None
        body._cells = cells
    else:
        grid = getattr(body, "grid", None)
        if not isinstance(grid, Grid) or grid.rows != [ROWS_PLACEHOLDER]:
            return None
        grid._free = free
    return body


def _bytes(raw: bytes, a: int, b: int) -> np.ndarray:
    return np.frombuffer(raw, dtype=np.uint8, count=b - a, offset=a)


def _pieces(raw: bytes, a: int, b: int, after: bytes):
    """``(start, stop)`` pieces of ``raw[a:b]`` of about ``CHUNK`` bytes, each ending just
    after a byte ``after`` (or at ``b``): numpy works on one piece at a time, so no single
    call holds the GIL for long."""
    while a < b:
        cut = min(a + CHUNK, b)
        if cut < b:
            found = raw.find(after, cut, b)
            cut = b if found < 0 else found + 1
        yield a, cut
        a = cut


def _closing(raw: bytes, start: int) -> int | None:
    """Index just past the ``]`` that closes the ``[`` at ``raw[start]``."""
    depth = 0
    for a, b in _pieces(raw, start, len(raw), b"]"):
        piece = _bytes(raw, a, b)
        level = depth + np.cumsum((piece == ord("[")).astype(np.int64) - (piece == ord("]")))
        zeros = np.flatnonzero(level == 0)
        if zeros.size:
            return a + int(zeros[0]) + 1
        depth = int(level[-1])
    return None


def _cells(raw: bytes, start: int) -> tuple[int, np.ndarray | None]:
    """``[[r, c], ...]`` from ``raw[start]`` on: (end, int64 (k, 2)) or (0, None)."""
    end = _closing(raw, start)
    if end is None:
        return 0, None
    parts = []
    for a, b in _pieces(raw, start + 1, end - 1, b"]"):
        values = _cell_piece(_bytes(raw, a, b), leading_comma=bool(parts))
        if values is None:
            return 0, None
        parts.append(values)
    if not parts:
        return end, np.zeros((0, 2), dtype=np.int64)
    if any(p.size == 0 for p in parts[:-1]) or (parts[0].size == 0 and len(parts) > 1):
        return 0, None
    return end, np.concatenate(parts).reshape(-1, 2)


def _cell_piece(buf: np.ndarray, *, leading_comma: bool) -> np.ndarray | None:
    """The numbers of ``[r, c], [r, c], ...`` (complete cells), or None."""
    kind = _CLASS[buf]
    if (kind == 0).any() or (kind >= _QUOTE).any():
        return None
    text = buf[kind != _WS]
    if leading_comma and text.size:
        if text[0] != ord(","):
            return None
        text = text[1:]
    if text.size == 0:
        return np.zeros(0, dtype=np.int64)
    digit = _CLASS[text] == _DIGIT
    first = digit & ~np.concatenate(([False], digit[:-1]))
    tokens = np.where(first, ord("d"), text)[~digit | first]
    shape = b"[d,d],"
    if (tokens.size + 1) % len(shape):
        return None
    rows = np.append(tokens, ord(",")).reshape(-1, len(shape))
    if not (rows == np.frombuffer(shape, dtype=np.uint8)).all():
        return None
    starts = np.flatnonzero(first)
    non = np.flatnonzero(~digit)  # every run ends before a non-digit ("," or "]")
    lengths = non[np.searchsorted(non, starts)] - starts
    if (lengths > 5).any() or ((text[starts] == ord("0")) & (lengths > 1)).any():
        return None  # too big for a cell, or a leading zero (not JSON)
    values = np.zeros(starts.size, dtype=np.int64)
    for k in range(5):  # at most 5 digits: add each digit place in turn
        has = lengths > k
        values[has] = values[has] * 10 + (text[starts[has] + k] - ord("0"))
    return None if (values > 65535).any() else values


def _rows(raw: bytes, start: int) -> tuple[int, np.ndarray | None]:
    """``["..#", ...]`` (equal rows) from ``raw[start]`` on: (end, bool (h, w)) or (0, None)."""
    end = raw.find(b"]", start)  # rows hold no brackets
    if end < 0:
        return 0, None
    free = _even_rows(raw, start + 1, end)
    if free is not None:
        return end + 1, free
    parts: list[np.ndarray] = []
    width = None
    for a, b in _pieces(raw, start + 1, end, b","):
        rows = _row_piece(_bytes(raw, a, b), trailing_comma=b < end)
        if rows is None or (width is not None and rows.shape[1] != width):
            return 0, None
        width = rows.shape[1]
        parts.append(rows)
    if not parts:
        return 0, None
    return end + 1, np.concatenate(parts)


_WS_BYTES = b" \t\n\r"


def _even_rows(raw: bytes, a: int, b: int) -> np.ndarray | None:
    """The cells of ``"..#", "#..", ...`` in ``raw[a:b]`` when every row is as wide and every
    separator the same bytes (as a JSON writer lays out a list, compact or indented), or None.

    A few strided passes per block of rows over the text itself (no copy of it): each row
    starts and ends with a quote, each separator equals the first one (a comma in white
    space), every cell is one of ``.#@``.
    """
    first = raw.find(b'"', a, b)
    if first < 0 or raw[a:first].strip(_WS_BYTES):
        return None
    close = raw.find(b'"', first + 1, b)
    last = raw.rfind(b'"', first + 1, b)  # the last row's closing quote
    if close < 0 or raw[last + 1 : b].strip(_WS_BYTES):
        return None
    width, span = close - first - 1, last + 1 - first
    following = raw.find(b'"', close + 1, b)
    sep = b"" if following < 0 else raw[close + 1 : following]
    if width < 1 or (following >= 0 and sep.strip(_WS_BYTES) != b","):
        return None
    stride = width + 2 + len(sep)
    height, extra = divmod(span + len(sep), stride)
    if extra or (following < 0 and height != 1):
        return None
    text = np.frombuffer(raw, dtype=np.uint8, count=span, offset=first)
    rows = np.lib.stride_tricks.as_strided(
        text, shape=(height, width + 2), strides=(stride, 1), writeable=False
    )
    gaps = np.lib.stride_tricks.as_strided(
        text[width + 2 :] if height > 1 else text,
        shape=(height - 1, len(sep)),
        strides=(stride, 1),
        writeable=False,
    )
    want_gap = np.frombuffer(sep, dtype=np.uint8)
    free = np.empty((height, width), dtype=bool)
    step = max(1, CHUNK // stride)  # rows per pass: no single call holds the GIL for long
    for top in range(0, height, step):
        block = rows[top : top + step]
        cells = block[:, 1 : width + 1]
        out = free[top : top + step]
        np.equal(cells, _DOT, out=out)
        known = (
            np.count_nonzero(out)
            + np.count_nonzero(cells == _HASH)
            + np.count_nonzero(cells == _AT)
        )
        if (
            known != cells.size
            or not (block[:, 0] == _QUOTE_BYTE).all()
            or not (block[:, width + 1] == _QUOTE_BYTE).all()
            or not (gaps[top : top + step] == want_gap).all()
        ):
            return None
    return free


def _row_piece(buf: np.ndarray, *, trailing_comma: bool) -> np.ndarray | None:
    """The cells of ``"..#", "#..", ...`` (whole rows, equally long), or None."""
    kind = _CLASS[buf]
    if (kind == 0).any() or ((kind != _WS) & (kind != _COMMA) & (kind < _QUOTE)).any():
        return None
    text = buf[kind != _WS]  # cell characters hold no white space
    if trailing_comma:
        if text.size == 0 or text[-1] != ord(","):
            return None
        text = text[:-1]
    quotes = np.flatnonzero(text == ord('"'))
    if quotes.size < 2 or quotes.size % 2:
        return None
    width = int(quotes[1] - quotes[0] - 1)
    height = quotes.size // 2
    if width < 1 or text.size != height * (width + 3) - 1:
        return None
    table = np.append(text, ord(",")).reshape(height, width + 3)
    inner = table[:, 1 : width + 1]
    ok = (
        (table[:, 0] == ord('"')).all()
        and (table[:, width + 1] == ord('"')).all()
        and (table[:, width + 2] == ord(",")).all()
        and (_CLASS[inner] == _CELL).all()
    )
    return (inner == ord(".")) if ok else None
