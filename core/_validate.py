"""Input checks shared by the public entry points (errors name the argument)."""

from __future__ import annotations

import math
import numbers

import numpy as np


def check_free(free) -> np.ndarray:
    """Return ``free`` as a C-contiguous 2-D ``bool`` array, or raise ``ValueError``."""
    arr = np.asarray(free)
    if arr.dtype != np.bool_:
        raise ValueError(f"free must be a boolean array (True = free), got dtype {arr.dtype}")
    if arr.ndim != 2:
        raise ValueError(f"free must be a 2-D array, got shape {arr.shape}")
    if arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ValueError(f"free must have at least one row and one column, got shape {arr.shape}")
    return np.ascontiguousarray(arr, dtype=bool)


def check_cell(cell, free: np.ndarray, name: str) -> tuple[int, int]:
    """Return ``cell`` as ``(row, col)`` inside ``free`` on a free cell, or raise."""
    if isinstance(cell, str | bytes) or not hasattr(cell, "__len__") or len(cell) != 2:
        raise ValueError(f"{name} must be a (row, col) pair, got {cell!r}")
    out = []
    for v in cell:
        if isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Integral):
            raise ValueError(f"{name} must be a (row, col) pair of integers, got {cell!r}")
        out.append(int(v))
    r, c = out
    h, w = free.shape
    if not (0 <= r < h and 0 <= c < w):
        raise ValueError(f"{name} {(r, c)} is outside the {h} x {w} grid")
    if not free[r, c]:
        raise ValueError(f"{name} {(r, c)} is on an obstacle")
    return r, c


def check_real(value, name: str) -> float:
    """Return ``value`` as a finite float, or raise."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def check_bits(value, name: str) -> float | None:
    """Return a dynamic range in bits (``None`` = no noise; negative allowed), or raise."""
    if value is None:
        return None
    return check_real(value, name)


def check_int(value, name: str, *, minimum: int) -> int:
    """Return ``value`` as an int ``>= minimum``, or raise."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if int(value) < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def check_choice(value, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``, or raise."""
    if not isinstance(value, str) or value not in choices:
        expected = ", ".join(repr(c) for c in choices)
        raise ValueError(f"{name} must be one of {expected}, got {value!r}")
    return value


def check_bool(value, name: str) -> bool:
    """Return ``value`` if it is a bool, or raise."""
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def make_rng(seed, name: str = "seed") -> np.random.Generator:
    """A numpy ``Generator`` from ``None``, an int or an existing ``Generator``."""
    if seed is None or isinstance(seed, np.random.Generator):
        return np.random.default_rng(seed)
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"{name} must be None, a non-negative integer or a numpy Generator")
    return np.random.default_rng(int(seed))
