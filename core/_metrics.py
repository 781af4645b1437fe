"""Path metrics: the cost of each of the 8 moves as a 3 x 3 kernel (DESIGN.md §3).

The kernel entry ``kernel[1 + d_row, 1 + d_col]`` is the cost of the move
``(d_row, d_col)``; ``inf`` means the move is forbidden and the centre is unused (0).
"""

from __future__ import annotations

import math

import numpy as np

METRIC_PRESETS = ("chebyshev", "octile", "manhattan", "diagonal")

# d_row, d_col of the 8 moves, in the order every engine and the controller use.
MOVES = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
MOVE_ARRAY = np.array(MOVES, dtype=np.int64)

_SQRT2 = math.sqrt(2.0)
_INF = math.inf
_PRESETS = {
    "chebyshev": [[1, 1, 1], [1, 0, 1], [1, 1, 1]],
    "octile": [[_SQRT2, 1, _SQRT2], [1, 0, 1], [_SQRT2, 1, _SQRT2]],
    "manhattan": [[_INF, 1, _INF], [1, 0, 1], [_INF, 1, _INF]],
    "diagonal": [[1, 3, 1], [3, 0, 3], [1, 3, 1]],
}


def metric_kernel(metric="chebyshev") -> np.ndarray:
    """The 3 x 3 move-cost kernel of a metric.

    Parameters
    ----------
    metric : str or array_like
        A preset name from ``METRIC_PRESETS`` or a 3 x 3 array of positive move costs,
        ``inf`` or ``None`` for forbidden moves; the centre is ignored.

    Returns
    -------
    kernel : (3, 3) float64 ndarray
        ``kernel[1 + d_row, 1 + d_col]`` is the cost of the move ``(d_row, d_col)``;
        centre 0.

    Examples
    --------
    >>> metric_kernel("manhattan")
    array([[inf,  1., inf],
           [ 1.,  0.,  1.],
           [inf,  1., inf]])
    >>> metric_kernel([[2, 1, 2], [1, None, 1], [2, 1, None]])[2, 2]
    np.float64(inf)
    """
    if isinstance(metric, str):
        if metric not in _PRESETS:
            names = ", ".join(repr(n) for n in METRIC_PRESETS)
            raise ValueError(f"metric must be one of {names} or a 3 x 3 kernel, got {metric!r}")
        return np.array(_PRESETS[metric], dtype=np.float64)
    try:
        raw = np.array(metric, dtype=object)
    except (TypeError, ValueError) as exc:  # pragma: no cover - ragged input
        raise ValueError(f"metric kernel must be a 3 x 3 array: {exc}") from None
    if raw.shape != (3, 3):
        raise ValueError(f"metric kernel must have shape (3, 3), got {raw.shape}")
    kernel = np.empty((3, 3), dtype=np.float64)
    for (i, j), v in np.ndenumerate(raw):
        if i == 1 and j == 1:
            kernel[i, j] = 0.0
            continue
        if v is None:
            kernel[i, j] = _INF
            continue
        try:
            kernel[i, j] = float(v)
        except (TypeError, ValueError):
            raise ValueError(f"metric kernel entry [{i}, {j}] is not a number: {v!r}") from None
        if math.isnan(kernel[i, j]) or kernel[i, j] <= 0:
            raise ValueError(
                f"metric kernel entry [{i}, {j}] must be a positive cost or inf, got {v!r}"
            )
    if not np.isfinite(move_costs(kernel)).any():
        raise ValueError("metric kernel forbids every move")
    return kernel


def move_costs(kernel: np.ndarray) -> np.ndarray:
    """The costs of ``MOVES`` (float64, length 8) read from a kernel."""
    return np.array([kernel[1 + dr, 1 + dc] for dr, dc in MOVES], dtype=np.float64)


def is_chebyshev(kernel: np.ndarray) -> bool:
    """True when all 8 moves cost exactly 1 (the oscillatory field's metric)."""
    return bool(np.all(move_costs(kernel) == 1.0))


def uniform_cost(kernel: np.ndarray) -> float | None:
    """The common cost when every allowed move costs the same (then BFS is exact)."""
    costs = move_costs(kernel)
    finite = costs[np.isfinite(costs)]
    return float(finite[0]) if np.all(finite == finite[0]) else None
