"""Big answers in pieces: a body built with placeholders, then the text rows of a big 2-D
grid and the base64 of a big cost layer (``costs.COST_LATER``) put in their places,
piece by piece (the routes stream them).
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
from neurofield.server import costs

#: A 2-D grid of more cells than this is answered as text rows in pieces (``with_rows``):
#: turned into JSON in one go (FastAPI renders a response model on the event loop, and one
#: ``json.dumps`` call never lets go of the GIL) a 4096² grid held the server ~0.4 s.
STREAM_CELLS = 1 << 20
ROWS_PIECE_BYTES = 1 << 20  # about this much JSON text per piece
#: Stands for the rows in a body built without them; ``with_rows`` puts them in its place.
ROWS_LATER = (".",)
_ROWS_MARKER = b'"grid":{"rows":["."]'
_DOT, _HASH, _QUOTE, _COMMA = ord("."), ord("#"), ord('"'), ord(",")


def rows_later(free: np.ndarray, form: str | None) -> bool:
    """Whether ``free``'s answer as ``form`` is text rows big enough to go out in pieces."""
    return (form or ("rows" if free.ndim == 2 else "packed")) == "rows" and (
        free.ndim == 2 and free.size > STREAM_CELLS
    )


def rows_json_pieces(free: np.ndarray) -> Iterator[bytes]:
    """The JSON text of ``format_rows(free)`` (a list of strings) in pieces of about
    ``ROWS_PIECE_BYTES``, each built by whole-array numpy operations."""
    height, width = free.shape
    step = max(1, ROWS_PIECE_BYTES // (width + 3))
    yield b"["
    for top in range(0, height, step):
        block = np.asarray(free[top : top + step], dtype=bool)
        text = np.empty((block.shape[0], width + 3), dtype=np.uint8)
        text[:, 0] = text[:, width + 1] = _QUOTE
        text[:, width + 2] = _COMMA
        chars = text[:, 1 : width + 1]
        np.multiply(block, _DOT - _HASH, out=chars, casting="unsafe")
        chars += _HASH
        piece = text.tobytes()
        yield piece[:-1] if top + step >= height else piece
    yield b"]"


def with_rows(body: bytes, free: np.ndarray) -> Iterator[bytes]:
    """``body`` (compact JSON whose first ``grid`` is ``{"rows": ROWS_LATER, ...}``) with the
    text rows of ``free`` in the placeholder's place, in pieces."""
    return with_later(body, [("rows", free)])


def with_later(body: bytes, later: list) -> Iterator[bytes]:
    """``body`` with what ``later`` holds in its placeholders, in pieces: ``("rows", free)``
    for the first ``grid``'s ``ROWS_LATER``, ``("cost", cost)`` for the ``data`` of the
    ``"cost"`` object (``costs.COST_LATER``)."""
    spans = []
    for kind, values in later:
        if kind == "rows":
            at = body.index(_ROWS_MARKER) + len(_ROWS_MARKER) - len(b'["."]')
            spans.append((at, len(b'["."]'), rows_json_pieces(values)))
        else:
            head = body.index(b'"cost":{')
            at = body.index(costs.COST_MARKER, head) + len(costs.COST_MARKER) - 2
            spans.append((at, len(costs.COST_LATER), costs.cost_base64_pieces(values)))
    done = 0
    for at, length, pieces in sorted(spans, key=lambda span: span[0]):
        yield body[done:at]
        yield from pieces
        done = at + length
    yield body[done:]
