"""Spurious maxima of an LTA distribution (docs/design.md §4.2)."""

from __future__ import annotations

import numpy as np

from ._coupling import couplings, shifted
from ._lattice import check_periodic
from ._validate import check_bool, check_cell, check_free


def count_spurious_maxima(
    lta, free, goal, *, reached=None, corner_cutting=True, periodic=False
) -> int:
    """Count free, reached, non-goal cells whose ``w`` is ``>=`` every neighbour's.

    Parameters
    ----------
    lta : float ndarray of ``free``'s shape
        An LTA distribution (noisy or not).
    free : bool ndarray, any ndim >= 1
    goal : tuple of ints
    reached : bool ndarray of ``free``'s shape, optional
        Cells the wave reached (e.g. ``NeuralField.reached``); default: finite cells with
        ``lta != 0`` (right for noise-free field LTAs and for ``-cost`` LTAs).
    corner_cutting : bool
        When false, neighbours across a corner do not count.
    periodic : bool or sequence of bool
        Wrapped axes: neighbours across the seam count.

    Returns
    -------
    int

    Examples
    --------
    >>> free = np.ones((1, 4), dtype=bool)
    >>> count_spurious_maxima(np.array([[4.0, 3.0, 2.0, 1.0]]), free, (0, 0))
    0
    >>> count_spurious_maxima(np.array([[4.0, 3.0, 3.5, 1.0]]), free, (0, 0))
    1
    >>> count_spurious_maxima(np.array([4.0, 3.0, 2.0, 3.0]), np.ones(4, bool), (0,), periodic=True)
    0
    """
    free = check_free(free)
    goal = check_cell(goal, free, "goal")
    corner_cutting = check_bool(corner_cutting, "corner_cutting")
    periodic = check_periodic(periodic, free.shape)
    lta = np.asarray(lta, dtype=np.float64)
    if lta.shape != free.shape:
        raise ValueError(f"lta must have the shape of free {free.shape}, got {lta.shape}")
    if reached is None:
        reached = np.isfinite(lta) & (lta != 0)
    else:
        reached = np.asarray(reached)
        if reached.dtype != np.bool_ or reached.shape != free.shape:
            raise ValueError(f"reached must be a bool array of shape {free.shape}")
    is_max = free & reached
    for _j, d, mask in couplings(free, corner_cutting, periodic):
        nb = shifted(lta, d, periodic, -np.inf)
        is_max &= ~mask | (lta >= nb)
    is_max[goal] = False
    return int(is_max.sum())
