"""Path metrics: the cost of each Moore move as a ``(3,) * ndim`` kernel (docs/design.md §3, §10.1).

``kernel[tuple(1 + d)]`` is the cost of the move ``d`` (in 2-D ``kernel[1 + d_row,
1 + d_col]``); ``inf`` means the move is forbidden and the centre is unused (0).
Presets, for a move changing ``k`` of the ``ndim`` axes:

* ``chebyshev``: 1 (the paper's field, fig. 5 "no direction favoured");
* ``octile``: ``sqrt(k)`` (straight 1, diagonal sqrt 2 in 2-D; MovingAI's metric);
* ``manhattan``: 1 if ``k == 1`` else forbidden (the ``2 * ndim`` axis moves);
* ``diagonal``: 3 if ``k == 1`` else 1 (fig. 6 "strong penalty for horizontal or vertical
  moves"; in 1-D every move changes one axis, so it is chebyshev times 3).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ._constants import METRIC_PRESETS
from ._errors import OptionError
from ._lattice import move_array, moves

__all__ = ["METRIC_PRESETS", "MOVES", "metric_kernel", "move_costs"]

# d_row, d_col of the 8 moves of the 2-D grid, in the order every engine uses (moves(2)).
MOVES = moves(2)


@functools.cache
def _preset(name: str, ndim: int) -> np.ndarray:
    k = np.abs(move_array(ndim)).sum(axis=1)  # axes changed by each move
    if name == "chebyshev":
        costs = np.ones(k.size)
    elif name == "octile":
        costs = np.sqrt(k.astype(np.float64))
    elif name == "manhattan":
        costs = np.where(k == 1, 1.0, math.inf)
    else:  # "diagonal"
        costs = np.where(k == 1, 3.0, 1.0)
    return _kernel_from_costs(costs, ndim)


def _kernel_from_costs(costs: np.ndarray, ndim: int) -> np.ndarray:
    flat = np.zeros(3**ndim)
    flat[_move_index(ndim)] = costs
    out = flat.reshape((3,) * ndim)
    out.flags.writeable = False
    return out


@functools.cache
def _move_index(ndim: int) -> np.ndarray:
    """Where each of ``moves(ndim)`` sits in a raveled kernel (all but the centre)."""
    index = np.delete(np.arange(3**ndim), (3**ndim) // 2)
    index.flags.writeable = False
    return index


def metric_kernel(metric="chebyshev", ndim: int = 2) -> np.ndarray:
    """The ``(3,) * ndim`` move-cost kernel of a metric.

    Parameters
    ----------
    metric : str or array_like
        A preset name from ``METRIC_PRESETS`` or a ``(3,) * ndim`` array of positive move
        costs, ``inf`` or ``None`` for forbidden moves; the centre is ignored.
    ndim : int
        The grid's number of axes (default 2).

    Returns
    -------
    kernel : (3,) * ndim float64 ndarray
        ``kernel[tuple(1 + d)]`` is the cost of the move ``d``; centre 0.

    Examples
    --------
    >>> metric_kernel("manhattan")
    array([[inf,  1., inf],
           [ 1.,  0.,  1.],
           [inf,  1., inf]])
    >>> metric_kernel([[2, 1, 2], [1, None, 1], [2, 1, None]])[2, 2]
    np.float64(inf)
    >>> metric_kernel("octile", ndim=3)[0, 1, 2] == np.sqrt(2)
    np.True_
    >>> metric_kernel("chebyshev", ndim=1)
    array([1., 0., 1.])
    """
    if isinstance(ndim, bool) or not isinstance(ndim, int) or ndim < 1:
        raise OptionError("ndim", f"ndim must be an integer >= 1, got {ndim!r}")
    want = (3,) * ndim
    shape_text = "(" + ", ".join("3" for _ in want) + ("," if ndim == 1 else "") + ")"
    if isinstance(metric, str):
        if metric not in METRIC_PRESETS:
            names = ", ".join(repr(n) for n in METRIC_PRESETS)
            raise OptionError(
                "metric",
                f"metric must be one of {names} or a kernel of shape {shape_text}, got {metric!r}",
            )
        return _preset(metric, ndim).copy()
    try:
        raw = np.array(metric, dtype=object)
    except (TypeError, ValueError) as exc:  # pragma: no cover - ragged input
        raise OptionError("metric", f"metric kernel must be a {shape_text} array: {exc}") from None
    if raw.shape != want:
        raise OptionError("metric", f"metric kernel must have shape {shape_text}, got {raw.shape}")
    kernel = np.empty(want, dtype=np.float64)
    centre = (1,) * ndim
    for index, v in np.ndenumerate(raw):
        where = list(index)
        if index == centre:
            kernel[index] = 0.0
            continue
        if v is None:
            kernel[index] = math.inf
            continue
        try:
            kernel[index] = float(v)
        except (TypeError, ValueError):
            raise OptionError(
                "metric", f"metric kernel entry {where} is not a number: {v!r}"
            ) from None
        if math.isnan(kernel[index]) or kernel[index] <= 0:
            raise OptionError(
                "metric", f"metric kernel entry {where} must be a positive cost or inf, got {v!r}"
            )
    if not np.isfinite(move_costs(kernel)).any():
        raise OptionError("metric", "metric kernel forbids every move")
    return kernel


def move_costs(kernel: np.ndarray) -> np.ndarray:
    """The costs of ``moves(kernel.ndim)`` (float64, in that order) read from a kernel."""
    kernel = np.asarray(kernel, dtype=np.float64)
    return kernel.reshape(-1)[_move_index(kernel.ndim)]


def is_chebyshev(kernel: np.ndarray) -> bool:
    """True when every move costs exactly 1 (the oscillatory field's metric)."""
    return bool(np.all(move_costs(kernel) == 1.0))


def uniform_cost(kernel: np.ndarray) -> float | None:
    """The common cost when every allowed move costs the same (then BFS is exact)."""
    costs = move_costs(kernel)
    finite = costs[np.isfinite(costs)]
    return float(finite[0]) if np.all(finite == finite[0]) else None
