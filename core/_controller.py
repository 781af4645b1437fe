"""The robot's controller: generalised Eq. 7 ascent of the LTA (DESIGN.md §4).

From cell ``p`` the robot scores every legal neighbour ``m`` by ``w_m - c(p, m) + v_m``
and itself by ``w_p - c_min + v_p`` (waiting costs one cheapest move, so with the
chebyshev metric the rule is exactly Eq. 7: maximise ``w + v`` over N_ij), with fresh
selection noise ``v ~ U[0, 2**-bits]`` each step.  It stops at the goal, at a spurious
maximum (a non-goal cell whose ``w`` is ``>=`` every legal neighbour's), or when it would
wait forever (self chosen without selection noise) or the step limit runs out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._metrics import MOVES, move_costs

SELECTIONS = ("argmax", "maxnet")


@dataclass
class Ascent:
    """Outcome of one ascent: visited cells, summed move cost and why it ended."""

    path: list[tuple[int, int]]
    cost: float
    status: str  # "reached" | "spurious" | "stuck" | "steps"
    steps: int


def legal_moves(free, cell, costs, corner_cutting):
    """``[(m, cost)]`` for the moves allowed from ``cell`` (in ``MOVES`` order)."""
    h, w = free.shape
    r, c = cell
    out = []
    for k, (dr, dc) in enumerate(MOVES):
        cost = costs[k]
        nr, nc = r + dr, c + dc
        if not np.isfinite(cost) or not (0 <= nr < h and 0 <= nc < w) or not free[nr, nc]:
            continue
        if dr and dc and not corner_cutting and not (free[nr, c] and free[r, nc]):
            continue
        out.append(((nr, nc), float(cost)))
    return out


def maxnet_winner(scores: np.ndarray, max_iterations: int = 100_000) -> int:
    """Index of the largest score found by simulated MAXNET dynamics.

    Each unit inhibits the others: ``a_k <- max(0, a_k - eps * sum_{j != k} a_j)`` with
    ``eps = 1 / (2 n)``, from inputs shifted to be positive, until one unit is left.  Exact
    ties never separate; the first of the tied survivors wins (as ``np.argmax``).

    >>> maxnet_winner(np.array([0.2, 0.9, 0.5]))
    1
    """
    a = np.asarray(scores, dtype=np.float64)
    n = a.size
    if n == 1:
        return 0
    a = a - a.min() + 1.0
    eps = 1.0 / (2 * n)
    for _ in range(max_iterations):
        alive = a > 0
        if alive.sum() <= 1 or np.all(a[alive] == a[alive][0]):
            break
        nxt = np.maximum(a - eps * (a.sum() - a), 0.0)
        if not (nxt > 0).any():  # every survivor was tied and hit zero together
            break
        a = nxt
    return int(np.argmax(a))


def ascend(
    w,
    free,
    goal,
    start,
    kernel,
    corner_cutting,
    *,
    rng,
    selection="argmax",
    selection_noise_bits=None,
    max_steps=1000,
) -> Ascent:
    """Climb ``w`` from ``start`` (inputs already checked); see the module docstring."""
    costs = move_costs(kernel)
    finite = costs[np.isfinite(costs)]
    wait_cost = float(finite.min())
    vmax = None if selection_noise_bits is None else 2.0 ** (-selection_noise_bits)
    cell = tuple(start)
    path = [cell]
    total = 0.0
    steps = 0
    while True:
        if cell == tuple(goal):
            return Ascent(path, total, "reached", steps)
        moves = legal_moves(free, cell, costs, corner_cutting)
        here = w[cell]
        if not moves or all(here >= w[m] for m, _ in moves):
            return Ascent(path, total, "spurious", steps)
        if steps >= max_steps:
            return Ascent(path, total, "steps", steps)
        scores = np.array([w[m] - c for m, c in moves] + [here - wait_cost])
        if vmax is not None:
            scores = scores + rng.uniform(0.0, vmax, size=scores.size)
        if selection == "maxnet":
            finite_scores = np.where(np.isfinite(scores), scores, np.nan)
            ok = ~np.isnan(finite_scores)
            idx = np.flatnonzero(ok)
            choice = int(idx[maxnet_winner(finite_scores[ok])])
        else:
            choice = int(np.argmax(scores))
        steps += 1
        if choice == len(moves):  # wait
            if vmax is None:
                return Ascent(path, total, "stuck", steps)
            continue
        cell, c = moves[choice]
        path.append(cell)
        total += c
