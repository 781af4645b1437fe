"""The section-4 "SIMD" relaxation network: synchronous Eq. 6 with any metric kernel.

``w_k+ = max(w_k, max_m (w_m - c(k, m)))`` over the 8 neighbours, goal clamped at 0,
unreached cells at ``-inf``, repeated until no value changes.  At the fixpoint
``w = -distance`` (tests prove it against Dijkstra).
"""

from __future__ import annotations

import numpy as np

from ._coupling import coupling_masks, shifted
from ._metrics import MOVES, move_costs


def relaxation_fixpoint(
    free: np.ndarray,
    goal: tuple[int, int],
    kernel: np.ndarray,
    corner_cutting: bool,
    max_iterations: int | None = None,
    implementation: str = "auto",
):
    """Iterate Eq. 6 synchronously to its fixpoint (inputs already checked).

    Returns
    -------
    w : (H, W) float64 ndarray
        ``-cost to goal``; ``-inf`` for obstacles and cells that cannot reach the goal.
    iterations : int
        Number of synchronous updates that changed at least one value.

    ``implementation="auto"`` runs the compiled kernel of ``_relax_fast`` (same values and
    counts) unless ``max_iterations`` is given; ``"reference"`` this numpy loop.
    """
    if implementation == "auto" and max_iterations is None:
        from ._relax_fast import relax_sweeps

        return relax_sweeps(free, goal[0], goal[1], move_costs(kernel), corner_cutting)
    costs = move_costs(kernel)
    masks = coupling_masks(free, corner_cutting)
    moves = [(k, dr, dc, costs[k]) for k, (dr, dc) in enumerate(MOVES) if np.isfinite(costs[k])]
    w = np.full(free.shape, -np.inf)
    w[goal] = 0.0
    limit = max_iterations if max_iterations is not None else free.size + 1
    iterations = 0
    while iterations < limit:
        new = w.copy()
        for k, dr, dc, c in moves:
            # neuron k hears m = k + (dr, dc): the move k -> m costs c
            cand = np.where(masks[k], shifted(w, dr, dc, -np.inf) - c, -np.inf)
            np.maximum(new, cand, out=new)
        new[goal] = 0.0  # clamped
        if np.array_equal(new, w):
            break
        w = new
        iterations += 1
    return w, iterations
