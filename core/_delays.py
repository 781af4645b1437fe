"""Costs as conduction delays: how the oscillatory field itself realises per-cell costs and
general integer metrics (docs/design.md §10.4, ``docs/cost_field.md``).

Neuron ``m``'s output reaches a coupled neighbour ``k`` after ``delay(k, m) = base(m - k) *
cost[m]`` ticks, the cost the robot pays to move from ``k`` into ``m`` (the wave pays it as
it *leaves* ``m``).  In Eq. 4, ``k``'s neighbourhood sum reads ``f_m(t - delay(k, m) + 1)``
instead of ``f_m(t)``; with every delay 1 this is the paper's field.  Delays are whole
ticks, so every allowed ``base * cost`` must be a whole number.

This module checks that, builds the per-move delay arrays of the numpy reference and keeps
its ring buffer of past outputs.  The theorem (LTA = ``max(0, n - D)``, ``D`` the cost to
the goal, for ``A >= 3^N - 1 + 2y``) is proved in ``docs/cost_field.md``.
"""

from __future__ import annotations

import numpy as np

from ._coupling import shifted
from ._errors import OptionError
from ._lattice import moves
from ._metrics import move_costs

#: The largest delay the field accepts (ticks); the ring buffer holds this many outputs.
MAX_DELAY = 1 << 20


def _whole(values: np.ndarray) -> bool:
    return bool(np.all(values == np.round(values)))


def max_delay(
    kernel: np.ndarray, cost: np.ndarray | None, free: np.ndarray, *, field: bool = False
) -> int:
    """The longest conduction delay (ticks) of a field with this metric and cost, after
    checking that every delay is a whole number of ticks; else ``ValueError`` naming
    ``cost`` (non-integer costs) or ``metric`` (non-integer move costs), with advice for
    ``plan`` (another engine) or, ``field=True``, for a ``NeuralField`` (which has none).

    >>> from neurofield.core import metric_kernel
    >>> max_delay(metric_kernel("diagonal"), None, np.ones((2, 2), bool))
    3
    >>> max_delay(metric_kernel("chebyshev"), np.full((2, 2), 4.0), np.ones((2, 2), bool))
    4
    """
    base = move_costs(kernel)
    base = base[np.isfinite(base)]
    values = np.ones(1) if cost is None else np.unique(cost[free & np.isfinite(cost)])
    if values.size == 0:
        values = np.ones(1)
    if not _whole(values):
        bad = values[values != np.round(values)][0]
        fix = (
            "round the costs (a NeuralField has no other engine; plan() with engine='exact' "
            "or 'relaxation' takes any cost)"
            if field
            else "use engine='exact' or 'relaxation', or round the costs"
        )
        raise OptionError(
            "cost",
            "cost: the field realises costs as conduction delays of whole ticks, so it needs "
            f"whole-number costs (got {bad:g}); {fix}",
        )
    products = np.multiply.outer(base, values)
    if not _whole(products):
        bad = base[[not _whole(p) for p in products]][0]
        fix = (
            "give the field a whole-number metric (plan() with engine='exact' or "
            "'relaxation' takes this one)"
            if field
            else "use engine='exact' or 'relaxation' for this metric"
        )
        raise OptionError(
            "metric",
            "metric: the field realises move costs as conduction delays of whole ticks, so "
            f"every move cost must be a whole number (got {bad:g}); {fix}",
        )
    longest = float(products.max())
    if longest > MAX_DELAY:
        raise OptionError(
            "cost",
            f"cost: the field's longest conduction delay would be {longest:g} ticks, more "
            f"than {MAX_DELAY}; use engine='exact'",
        )
    return int(longest)


def delay_arrays(
    kernel: np.ndarray, cost: np.ndarray | None, masks: np.ndarray, periodic
) -> np.ndarray:
    """``delays[j, i] = base(d_j) * cost[i + d_j]`` (int64) where neuron ``i`` hears
    ``i + d_j`` (``masks`` from :func:`~core.coupling_masks`), 0 elsewhere."""
    ndim = masks.ndim - 1
    base = move_costs(kernel)
    ones = np.ones(masks.shape[1:])
    cell = ones if cost is None else np.where(np.isfinite(cost), cost, 0.0)
    out = np.zeros(masks.shape, dtype=np.int64)
    for j, d in enumerate(moves(ndim)):
        if not np.isfinite(base[j]):
            continue
        there = shifted(cell, d, periodic, 0.0)
        out[j] = np.where(masks[j], np.round(base[j] * there), 0).astype(np.int64)
    return out


class OutputHistory:
    """A ring buffer of the last ``depth`` output arrays ``f(t)`` (``f(t) = 0`` for ``t <= 0``,
    the field at rest), for the delayed neighbourhood sum."""

    def __init__(self, shape: tuple[int, ...], depth: int):
        self.depth = max(1, int(depth))
        self.ring = np.zeros((self.depth, *shape), dtype=bool)

    def push(self, tick: int, f: np.ndarray) -> None:
        """Record ``f(tick)``."""
        self.ring[tick % self.depth] = f

    def get(self, tick: int) -> np.ndarray:
        """``f(tick)`` for ``tick > tick_now - depth`` (all zeros before the first push)."""
        return self.ring[tick % self.depth]


def delayed_lateral(history: OutputHistory, tick, masks, delays, periodic) -> np.ndarray:
    """``sum_j mask_j(i) f_{i + d_j}(tick - delay_j(i) + 1)``: how many coupled neighbours'
    delayed outputs arrive at each neuron at ``tick`` (float64).  ``history`` holds
    ``f`` up to ``tick``; a time before the first tick reads the rest state (0)."""
    ndim = masks.ndim - 1
    lateral = np.zeros(masks.shape[1:])
    for j, d in enumerate(moves(ndim)):
        for v in np.unique(delays[j][masks[j]]):
            sent = tick - int(v) + 1
            if sent <= 0:
                continue  # the neighbour was still at rest then
            heard = shifted(history.get(sent), d, periodic, False)
            lateral += masks[j] & (delays[j] == v) & heard
    return lateral
