"""Map formats: one reader and one writer per format (maps helper extends this module).

Grids are ``bool`` arrays, ``True`` = free, indexed ``(row, col)`` with (0, 0) top-left.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from core._maps_common import DEFAULT_MAX_CELLS
from core._maps_movingai import (
    MOVINGAI_BLOCKED,
    MOVINGAI_FREE,
    Scenario,
    format_movingai_map,
    format_movingai_scen,
    length_matches,
    length_tolerance,
    parse_movingai_map,
    parse_movingai_scen,
    printed_decimals,
    read_movingai_map,
    read_movingai_scen,
    write_movingai_map,
    write_movingai_scen,
)

__all__ = [
    "BLOCKED_CHARS",
    "DEFAULT_MAX_CELLS",
    "FREE_CHARS",
    "MOVINGAI_BLOCKED",
    "MOVINGAI_FREE",
    "Scenario",
    "format_movingai_map",
    "format_movingai_scen",
    "format_rows",
    "length_matches",
    "length_tolerance",
    "parse_movingai_map",
    "parse_movingai_scen",
    "parse_rows",
    "printed_decimals",
    "read_movingai_map",
    "read_movingai_scen",
    "write_movingai_map",
    "write_movingai_scen",
]

FREE_CHARS = frozenset(".")
BLOCKED_CHARS = frozenset("#@")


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
