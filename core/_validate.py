"""Input checks shared by the public entry points (errors name the argument)."""

from __future__ import annotations

import math
import numbers

import numpy as np

from ._errors import OptionError


def check_free(free, *, ndim: int | tuple[int, ...] | None = None) -> np.ndarray:
    """Return ``free`` as a C-contiguous ``bool`` array of any ndim >= 1 (or of ``ndim``
    axes, one of them for a tuple), or raise naming ``free``."""
    arr = np.asarray(free)
    if arr.dtype != np.bool_:
        raise OptionError(
            "free", f"free must be a boolean array (True = free), got dtype {arr.dtype}"
        )
    allowed = (ndim,) if isinstance(ndim, int) else ndim
    if allowed is not None and arr.ndim not in allowed:
        want = " or ".join(f"{n}-D" for n in allowed)
        raise OptionError("free", f"free must be a {want} array, got shape {arr.shape}")
    if arr.ndim < 1:
        raise OptionError("free", f"free must have at least one axis, got shape {arr.shape}")
    if min(arr.shape) < 1:
        if arr.ndim == 2:
            raise OptionError(
                "free", f"free must have at least one row and one column, got shape {arr.shape}"
            )
        raise OptionError(
            "free", f"free must have at least one cell on every axis, got shape {arr.shape}"
        )
    return np.ascontiguousarray(arr, dtype=bool)


def check_free_2d(free) -> np.ndarray:
    """:func:`check_free` for the 2-D-only parts of ``core`` (``core.analog``, the image and
    text map formats)."""
    return check_free(free, ndim=2)


def _cell_kind(ndim: int) -> str:
    return "a (row, col) pair" if ndim == 2 else f"a cell of {ndim} integers (one per axis)"


def _cell_words(ndim: int) -> str:
    """A cell of ``ndim`` axes as a JSON client writes it."""
    return "[row, col]" if ndim == 2 else f"a list of {ndim} indices"


def grid_text(shape, sep: str = " x ") -> str:
    """``shape`` as ``"2 x 3"`` (``sep="x"``: ``"2x3"``, as the service writes it)."""
    return sep.join(str(n) for n in shape)


def _json_cell(cell) -> str:
    return "[" + ", ".join(str(v) for v in cell) + "]"


def check_cell(
    cell, free: np.ndarray, name: str, *, allow_blocked: bool = False
) -> tuple[int, ...]:
    """Return ``cell`` as a tuple of ``free.ndim`` ints inside ``free`` on a free cell, or raise
    an :class:`~core._errors.OptionError` naming ``name``.

    2-D cells are ``(row, col)``; ``allow_blocked`` accepts an obstacle cell.
    """
    # the common case first (a 2-D tuple or list of plain ints, inside, free): ~0.5 us
    # instead of ~4; anything else, and every error, takes the general path below
    if (type(cell) is tuple or type(cell) is list) and len(cell) == 2 and free.ndim == 2:
        r, c = cell
        if type(r) is int and type(c) is int:
            h, w = free.shape
            if 0 <= r < h and 0 <= c < w and (allow_blocked or free[r, c]):
                return (r, c)
    ndim = free.ndim
    kind = _cell_kind(ndim)
    expected = f"expected {_cell_words(ndim)}, got {cell!r}"
    if isinstance(cell, str | bytes) or not hasattr(cell, "__len__") or len(cell) != ndim:
        raise OptionError(name, f"{name} must be {kind}, got {cell!r}", wire=expected)
    out = []
    for v in cell:
        # a plain int skips the (slow) abstract-class check; bools are never plain ints
        if type(v) is not int and (
            isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Integral)
        ):
            what = "a (row, col) pair of integers" if ndim == 2 else kind
            raise OptionError(name, f"{name} must be {what}, got {cell!r}", wire=expected)
        out.append(int(v))
    cell = tuple(out)
    if not all(0 <= v < n for v, n in zip(cell, free.shape, strict=True)):
        raise OptionError(
            name,
            f"{name} {cell!r} is outside the {grid_text(free.shape)} grid",
            wire=f"{_json_cell(cell)} is outside the {grid_text(free.shape, 'x')} grid",
        )
    if not free[cell] and not allow_blocked:
        raise OptionError(
            name, f"{name} {cell!r} is on an obstacle", wire=f"{_json_cell(cell)} is an obstacle"
        )
    return cell


def check_not_blocked(cell: tuple[int, ...], free: np.ndarray, name: str) -> tuple[int, ...]:
    """``cell`` (already checked against the obstacles) unless ``free`` blocks it (cost inf)."""
    if not free[cell]:
        raise OptionError(
            name,
            f"{name} {cell!r} is on a blocked cell (cost inf)",
            wire=f"{_json_cell(cell)} is on a blocked cell (cost inf)",
        )
    return cell


def check_real(value, name: str) -> float:
    """Return ``value`` as a finite float, or raise."""
    # plain floats and ints skip the (slow) abstract-class check; bools are neither
    if (
        type(value) is not float
        and type(value) is not int
        and (isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real))
    ):
        raise OptionError(name, f"{name} must be a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise OptionError(name, f"{name} must be finite, got {value!r}")
    return v


def check_inhibition(value, ndim: int) -> float:
    """``A`` of Eq. 4: ``None`` = the safe default ``2 * 3**ndim``; else a real > 0."""
    if value is None:
        return float(2 * 3**ndim)
    v = check_real(value, "inhibition")
    if v <= 0:
        raise OptionError("inhibition", f"inhibition must be > 0, got {value!r}")
    return v


def check_disturbance(value) -> float:
    """``y`` of Eq. 4, a real in (0, 1]."""
    v = check_real(value, "disturbance")
    if not 0 < v <= 1:
        raise OptionError("disturbance", f"disturbance must be in (0, 1], got {value!r}")
    return v


def check_bits(value, name: str) -> float | None:
    """Return a dynamic range in bits (``None`` = no noise; negative allowed), or raise."""
    if value is None:
        return None
    return check_real(value, name)


def check_int(value, name: str, *, minimum: int) -> int:
    """Return ``value`` as an int ``>= minimum``, or raise."""
    if type(value) is not int and (
        isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral)
    ):
        raise OptionError(name, f"{name} must be an integer, got {value!r}")
    if int(value) < minimum:
        raise OptionError(name, f"{name} must be >= {minimum}, got {value!r}")
    return int(value)


def check_choice(value, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``, or raise."""
    if not isinstance(value, str) or value not in choices:
        expected = ", ".join(repr(c) for c in choices)
        raise OptionError(name, f"{name} must be one of {expected}, got {value!r}")
    return value


def check_bool(value, name: str) -> bool:
    """Return ``value`` if it is a bool, or raise."""
    if not isinstance(value, bool | np.bool_):
        raise OptionError(name, f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_seed(seed, name: str = "seed"):
    """``seed`` as ``None``, an int ``>= 0`` or a numpy ``Generator``, or raise."""
    if seed is None or isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise OptionError(name, f"{name} must be None, a non-negative integer or a numpy Generator")
    return int(seed)


def make_rng(seed, name: str = "seed") -> np.random.Generator:
    """A numpy ``Generator`` from ``None``, an int or an existing ``Generator``."""
    return np.random.default_rng(check_seed(seed, name))


class LazyRng:
    """A numpy ``Generator`` made on first use from a checked seed: ``default_rng(None)``
    reads OS entropy, which costs more than a short A* search, and a noise-free plan
    never draws a number.  Copies of a problem share one (one stream, as before)."""

    def __init__(self, seed) -> None:
        self._seed = check_seed(seed)
        self._rng: np.random.Generator | None = None

    def get(self) -> np.random.Generator:
        if self._rng is None:
            self._rng = np.random.default_rng(self._seed)
        return self._rng


def check_cost(cost, free: np.ndarray, name: str = "cost") -> np.ndarray | None:
    """Per-cell traversal costs: ``None``, or a float64 array of ``free``'s shape with every
    value ``>= 1`` or ``inf`` (blocked); else raise.  Obstacle cells may hold anything.

    A move ``k -> m`` costs ``base(m - k) * cost[m]`` (docs/design.md §10.4).
    """
    if cost is None:
        return None
    if isinstance(cost, str | bytes):
        raise OptionError(name, f"{name} must be an array of numbers, got {cost!r}")
    try:
        arr = np.asarray(cost)
    except (TypeError, ValueError) as exc:
        raise OptionError(name, f"{name} must be an array of numbers: {exc}") from None
    if arr.dtype == np.bool_ or not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        raise OptionError(name, f"{name} must be an array of real numbers, got dtype {arr.dtype}")
    if arr.shape != free.shape:
        raise OptionError(name, f"{name} must have the grid's shape {free.shape}, got {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    on_free = arr[free]
    if np.isnan(on_free).any():
        raise OptionError(name, f"{name} must not be NaN on a free cell")
    if (on_free < 1.0).any():
        bad = np.argwhere(free & ~(arr >= 1.0))[0]
        where = tuple(int(v) for v in bad)
        raise OptionError(
            name,
            f"{name} must be >= 1 (or inf = blocked) on free cells, "
            f"got {float(arr[where]):g} at {where}",
        )
    return arr


def check_goals(goal, free: np.ndarray, name: str = "goal", *, allow_blocked: bool = False):
    """``goal`` as a tuple of cells: one cell, or a non-empty list of cells (duplicates
    dropped, order kept).  ``allow_blocked`` lets goals sit on obstacles (in bounds).
    Errors name ``name`` or ``name[i]``."""
    if isinstance(goal, list | tuple) and len(goal) == 0:
        raise OptionError(
            name,
            f"{name} must be a cell or a non-empty list of cells",
            wire="expected a cell or a non-empty list of cells",
        )
    if type(goal) is tuple and len(goal) == 2 and type(goal[0]) is int and type(goal[1]) is int:
        return (check_cell(goal, free, name, allow_blocked=allow_blocked),)  # the usual one
    if isinstance(goal, tuple) and all(type(v) is int for v in goal):
        depth = 1  # one cell of plain ints (the common case, without building an array)
    else:
        try:
            depth = np.asarray(goal, dtype=object).ndim
        except (TypeError, ValueError):
            depth = 2  # ragged: a list of cells of different lengths, checked one by one
    if depth <= 1:
        cells = [goal]
    else:
        cells = list(goal)
        if not cells:
            raise OptionError(
                name,
                f"{name} must be a cell or a non-empty list of cells",
                wire="expected a cell or a non-empty list of cells",
            )
    out: list[tuple[int, ...]] = []
    for i, cell in enumerate(cells):
        label = name if depth <= 1 else f"{name}[{i}]"
        c = check_cell(cell, free, label, allow_blocked=allow_blocked)
        if c not in out:
            out.append(c)
    return tuple(out)
