"""Which neighbours are coupled: the 8 neighbours, minus corner-cut diagonals if asked."""

from __future__ import annotations

import numpy as np

from ._metrics import MOVES


def shifted(a: np.ndarray, dr: int, dc: int, fill=0) -> np.ndarray:
    """``out[i, j] = a[i + dr, j + dc]``, with ``fill`` off the grid."""
    h, w = a.shape
    out = np.full_like(a, fill)
    r0, r1 = max(0, -dr), min(h, h - dr)
    c0, c1 = max(0, -dc), min(w, w - dc)
    if r0 < r1 and c0 < c1:
        out[r0:r1, c0:c1] = a[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
    return out


def coupling_masks(free: np.ndarray, corner_cutting: bool) -> np.ndarray:
    """``mask[k, i, j]``: neuron ``(i, j)`` hears neighbour ``(i, j) + MOVES[k]``.

    Both neurons must be free (obstacles have lambda = 0 and stay silent) and, without
    corner cutting, a diagonal pair also needs both cells beside it free.
    """
    masks = np.empty((8, *free.shape), dtype=bool)
    for k, (dr, dc) in enumerate(MOVES):
        m = free & shifted(free, dr, dc, False)
        if dr != 0 and dc != 0 and not corner_cutting:
            m &= shifted(free, dr, 0, False) & shifted(free, 0, dc, False)
        masks[k] = m
    return masks
