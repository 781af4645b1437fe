"""MovingAI grid benchmark files: ``.map`` grids and ``.map.scen`` scenario lists.

Format (N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012)::

    type octile
    height H
    width W
    map
    <H rows of W characters>

``.``, ``G`` and ``S`` are passable; ``@``, ``O``, ``T`` and ``W`` are blocked (water is not
passable from normal terrain). Scenario lines are tab-separated
``bucket map width height start_x start_y goal_x goal_y optimal_length`` with x the column
and y the row; we convert them to ``(row, col)`` on reading.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validate import check_free_2d
from ._common import DEFAULT_MAX_CELLS, check_cells, read_text, shown

MOVINGAI_FREE = frozenset(".GS")
MOVINGAI_BLOCKED = frozenset("@OTW")
#: Slack beyond half a unit of the last printed digit, in units of that digit.
TIE_SLACK = 0.05


@dataclass(frozen=True)
class Scenario:
    """One MovingAI problem: a start, a goal and the published optimal octile length.

    ``start`` and ``goal`` are ``(row, col)``; ``length_text`` is the length exactly as
    printed, which fixes the precision it can be compared with (see `length_matches`).
    """

    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float
    length_text: str


def parse_movingai_map(text: str, *, name: str = "map", max_cells: int | None = None) -> np.ndarray:
    """Grid (bool H x W, True = free) from the text of a MovingAI ``.map`` file.

    >>> parse_movingai_map("type octile\\nheight 2\\nwidth 3\\nmap\\n.@T\\nGSW\\n").tolist()
    [[True, False, False], [True, True, False]]
    """
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        if line.lower() == "map":
            break
        key, _, value = line.partition(" ")
        key = key.lower()
        if key not in ("type", "height", "width"):
            raise ValueError(
                f"{name}: line {i}: expected 'type', 'height', 'width' or 'map', got {line[:40]!r}"
            )
        header[key] = value.strip()
    else:
        raise ValueError(f"{name}: no 'map' line (is this a MovingAI .map file?)")
    dims = {}
    for key in ("height", "width"):
        if key not in header:
            raise ValueError(f"{name}: header has no '{key}' line")
        try:
            dims[key] = int(header[key])
        except ValueError:
            got = shown(header[key])
            raise ValueError(f"{name}: {key} must be an integer, got {got}") from None
        if dims[key] < 1:
            raise ValueError(f"{name}: {key} must be >= 1, got {dims[key]}")
    height, width = dims["height"], dims["width"]
    check_cells(height, width, name=name, max_cells=max_cells)
    rows = [line.rstrip("\r\n") for line in lines[i:]]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) != height:
        raise ValueError(f"{name}: header says height {height}, found {len(rows)} map rows")
    free = np.empty((height, width), dtype=bool)
    allowed = MOVINGAI_FREE | MOVINGAI_BLOCKED
    for r, row in enumerate(rows):
        row = row.rstrip()
        if len(row) != width:
            raise ValueError(
                f"{name}: map row {r} (line {i + r + 1}) has {len(row)} cells, "
                f"header says width {width}"
            )
        bad = set(row) - allowed
        if bad:
            ch = sorted(bad)[0]
            raise ValueError(
                f"{name}: map row {r}, column {row.index(ch)}: unknown terrain "
                f"{ch!r} (free: . G S, blocked: @ O T W)"
            )
        codes = np.frombuffer(row.encode("ascii"), dtype=np.uint8)
        free[r] = np.isin(codes, [ord(c) for c in MOVINGAI_FREE])
    return free


def read_movingai_map(
    path: str | os.PathLike, *, max_cells: int | None = DEFAULT_MAX_CELLS
) -> np.ndarray:
    """Grid (bool H x W, True = free, (row, col), (0, 0) top-left) from a MovingAI ``.map``.

    Parameters
    ----------
    path : path of the ``.map`` file.
    max_cells : refuse maps with more cells than this (None = no limit).

    Raises
    ------
    ValueError naming the file and the problem (bad header, wrong row length, unknown
    terrain character).
    """
    path = Path(path)
    return parse_movingai_map(read_text(path), name=path.name, max_cells=max_cells)


def format_movingai_map(free: np.ndarray, *, map_type: str = "octile") -> str:
    """Text of a MovingAI ``.map`` file for a grid: ``.`` free, ``@`` blocked.

    >>> print(format_movingai_map(np.array([[True, False]])), end="")
    type octile
    height 1
    width 2
    map
    .@
    """
    free = check_free_2d(free)
    chars = np.where(free, ord("."), ord("@")).astype(np.uint8)
    body = "\n".join(bytes(r).decode("ascii") for r in chars)
    return f"type {map_type}\nheight {free.shape[0]}\nwidth {free.shape[1]}\nmap\n{body}\n"


def write_movingai_map(
    path: str | os.PathLike, free: np.ndarray, *, map_type: str = "octile"
) -> None:
    """Write a grid as a MovingAI ``.map`` file (``.`` free, ``@`` blocked)."""
    Path(path).write_text(format_movingai_map(free, map_type=map_type), encoding="ascii")


def parse_movingai_scen(text: str, *, name: str = "scen") -> list[Scenario]:
    """Scenarios from the text of a MovingAI ``.map.scen`` file (start/goal as (row, col)).

    >>> s = parse_movingai_scen("version 1\\n0\\tm.map\\t4\\t3\\t1\\t2\\t3\\t0\\t2.82843\\n")
    >>> s[0].start, s[0].goal, s[0].optimal_length, s[0].length_text
    ((2, 1), (0, 3), 2.82843, '2.82843')
    """
    lines = text.splitlines()
    start = 0
    if lines and lines[0].strip().lower().startswith("version"):
        version = lines[0].split()[1:] or ["?"]
        if version[0] not in ("1", "1.0"):
            raise ValueError(
                f"{name}: unsupported scenario version {shown(version[0])} (expected 'version 1')"
            )
        start = 1
    scenarios = []
    for lineno, line in enumerate(lines[start:], start=start + 1):
        if not line.strip():
            continue
        fields = line.split("\t") if "\t" in line else line.split()
        fields = [f.strip() for f in fields]
        if len(fields) != 9:
            raise ValueError(
                f"{name}: line {lineno}: expected 9 tab-separated fields "
                "(bucket map width height start_x start_y goal_x goal_y "
                f"optimal_length), got {len(fields)}"
            )
        try:
            bucket, width, height, sx, sy, gx, gy = (int(fields[k]) for k in (0, 2, 3, 4, 5, 6, 7))
        except ValueError:
            raise ValueError(
                f"{name}: line {lineno}: bucket, width, height and coordinates must be integers"
            ) from None
        try:
            length = float(fields[8])
        except ValueError:
            raise ValueError(
                f"{name}: line {lineno}: optimal_length must be a number, got {shown(fields[8])}"
            ) from None
        if not math.isfinite(length) or length < 0:
            raise ValueError(
                f"{name}: line {lineno}: optimal_length must be finite and >= 0, "
                f"got {shown(fields[8])}"
            )
        for label, x, y in (("start", sx, sy), ("goal", gx, gy)):
            if not (0 <= x < width and 0 <= y < height):
                raise ValueError(
                    f"{name}: line {lineno}: {label} (x={x}, y={y}) is outside "
                    f"the {width} x {height} map"
                )
        scenarios.append(
            Scenario(
                bucket=bucket,
                map_name=fields[1],
                width=width,
                height=height,
                start=(sy, sx),
                goal=(gy, gx),
                optimal_length=length,
                length_text=fields[8],
            )
        )
    return scenarios


def read_movingai_scen(path: str | os.PathLike) -> list[Scenario]:
    """Scenarios of a MovingAI ``.map.scen`` file; start/goal converted to ``(row, col)``.

    Raises
    ------
    ValueError naming the file, the line and the problem.
    """
    path = Path(path)
    return parse_movingai_scen(read_text(path), name=path.name)


def format_length(length: float) -> str:
    """A length the way MovingAI prints it: 6 significant digits (``%g``)."""
    return f"{length:g}" if length != int(length) else str(int(length))


def format_movingai_scen(scenarios: Iterable[Scenario]) -> str:
    """Text of a ``.map.scen`` file (``version 1`` then one tab-separated line each)."""
    out = ["version 1"]
    for s in scenarios:
        (sr, sc), (gr, gc) = s.start, s.goal
        text = s.length_text or format_length(s.optimal_length)
        out.append(
            "\t".join(
                str(v) for v in (s.bucket, s.map_name, s.width, s.height, sc, sr, gc, gr, text)
            )
        )
    return "\n".join(out) + "\n"


def write_movingai_scen(path: str | os.PathLike, scenarios: Iterable[Scenario]) -> None:
    """Write scenarios as a MovingAI ``.map.scen`` file (x = column, y = row)."""
    Path(path).write_text(format_movingai_scen(scenarios), encoding="ascii")


def printed_decimals(text: str) -> int:
    """How many decimals a printed number carries (``"320.764"`` -> 3, ``"4787"`` -> 0)."""
    mantissa, _, exponent = text.strip().lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return decimals - int(exponent) if exponent else decimals


def length_tolerance(length_text: str) -> float:
    """Half a unit in the last printed digit, plus 5 % of a unit of slack for ties.

    The published lengths carry summation error of their own: a true length just above a
    tie (95 + 96 sqrt(2) = 230.7645020 printed ``230.764``, random512-10-0) can print
    rounded down, 0.502 units away, and 8-decimal lengths (Berlin_0_256) are off by up to
    ~1e-7; hence also 1e-9 relative slack. Distinct octile lengths a + b sqrt(2) of these
    maps differ by far more than either.
    """
    value = abs(float(length_text))
    unit = 10.0 ** -printed_decimals(length_text)
    return (0.5 + TIE_SLACK) * unit + 1e-9 * max(1.0, value)


def length_matches(ours: float, scenario: Scenario | str) -> bool:
    """Whether our path length equals the scenario's printed length within its precision.

    ``|ours - printed| <= 0.55 * 10**-decimals`` (half a unit plus slack for ties).

    >>> s = parse_movingai_scen("version 1\\n0\\tm\\t4\\t4\\t0\\t0\\t2\\t1\\t2.41421\\n")[0]
    >>> length_matches(1 + 2 ** 0.5, s), length_matches(2.4143, s)
    (True, False)
    """
    text = scenario if isinstance(scenario, str) else scenario.length_text
    ours = float(ours)
    if not math.isfinite(ours):
        return False
    return abs(ours - float(text)) <= length_tolerance(text)
