"""The robot's controller: generalised Eq. 7 ascent of the LTA (docs/design.md §4).

From cell ``p`` the robot scores every legal neighbour ``m`` by ``w_m - c(p, m) + v_m``
and itself by ``w_p - c_min + v_p`` (waiting costs one cheapest move, so with the
chebyshev metric the rule is exactly Eq. 7: maximise ``w + v`` over N_p), with fresh
selection noise ``v ~ U[0, 2**-bits]`` each step.  It stops at a goal, at a spurious
maximum (a non-goal cell whose ``w`` is ``>=`` every legal neighbour's), or when it would
wait forever (self chosen without selection noise) or the step limit runs out.

Ties.  Eq. 7 leaves the choice among equally scored moves open, and on a grid there are
many (every chebyshev path of the same length is optimal).  The robot takes the tied move
whose cell is nearest the goal in straight-line (Euclidean, wrapped on periodic axes)
distance, then the one that repeats its last move (fewest turns), then the first in move
order.  Scores within ``TIE_TOLERANCE`` (relative) of the best count as tied, so rounding
in summed float costs does not decide.  This module is the readable reference; the
compiled ascent (``_ascent_fast``) follows it step for step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._cancel import checkpoint
from ._constants import SELECTIONS
from ._lattice import moves

__all__ = ["SELECTIONS", "TIE_TOLERANCE", "Ascent", "ascend", "maxnet_winner"]

#: Scores ``>= best - TIE_TOLERANCE * max(1, |best|)`` are tied with the best.
TIE_TOLERANCE = 1e-10


@dataclass
class Ascent:
    """Outcome of one ascent: visited cells, summed move cost and why it ended."""

    path: list[tuple[int, ...]] | np.ndarray  # visited cells, first = where it began
    cost: float
    status: str  # "reached" | "spurious" | "stuck" | "steps"
    steps: int


def move_table(costs, ndim):
    """``[(j, d, cost)]``: the allowed moves ``d = moves(ndim)[j]`` with their costs."""
    return [(j, d, float(costs[j])) for j, d in enumerate(moves(ndim)) if np.isfinite(costs[j])]


def legal_moves(free, cell, table, corner_cutting, periodic):
    """``[(j, m, cost)]`` for the moves of ``table`` (see :func:`move_table`) allowed from
    ``cell``: ``m`` free and, without corner cutting, every cell on the way free."""
    shape = free.shape
    out = []
    for j, d, cost in table:
        m = _step(cell, d, shape, periodic)
        if m is None or not free[m]:
            continue
        if not corner_cutting and not _sides_free(free, cell, d, periodic):
            continue
        out.append((j, m, cost))
    return out


def _step(cell, d, shape, periodic):
    """``cell + d``, wrapped on periodic axes; ``None`` off the grid."""
    out = []
    for a, v in enumerate(cell):
        u = v + d[a]
        if not 0 <= u < shape[a]:
            if not periodic[a]:
                return None
            u %= shape[a]
        out.append(u)
    return tuple(out)


def _sides_free(free, cell, d, periodic):
    """Every cell reached from ``cell`` by changing a non-empty proper subset of ``d``'s axes."""
    axes = [a for a, v in enumerate(d) if v]
    for mask in range(1, 2 ** len(axes) - 1):
        s = [0] * len(d)
        for bit, a in enumerate(axes):
            if mask >> bit & 1:
                s[a] = d[a]
        m = _step(cell, s, free.shape, periodic)
        if m is None or not free[m]:
            return False
    return True


def straight_line_distance2(cell, goals, shape, periodic) -> int:
    """Squared Euclidean distance from ``cell`` to the nearest goal (wrapped where periodic)."""
    best = None
    for g in goals:
        total = 0
        for v, gv, n, wrap in zip(cell, g, shape, periodic, strict=True):
            dv = abs(v - gv)
            if wrap:
                dv = min(dv, n - dv)
            total += dv * dv
        best = total if best is None else min(best, total)
    return best


def break_tie(scores, best, legal, prev_move, goals, shape, periodic):
    """Index into ``legal`` (``(j, cell, cost)`` moves) of the move to take, or ``None``
    to wait.  ``scores[i]`` is move ``i``'s score, ``best`` the winning score (moves and
    waiting).  See the module docstring."""
    tol = TIE_TOLERANCE * max(1.0, abs(best)) if np.isfinite(best) else 0.0
    tied = [i for i in range(len(legal)) if scores[i] >= best - tol]
    if len(tied) <= 1:
        return tied[0] if tied else None
    pick = None
    pick_key = None
    for i in tied:
        j, cell, _cost = legal[i]
        key = (straight_line_distance2(cell, goals, shape, periodic), 0 if j == prev_move else 1)
        if pick is None or key < pick_key:
            pick, pick_key = i, key
    return pick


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
    goals,
    start,
    costs,
    corner_cutting,
    periodic,
    *,
    rng,
    selection="argmax",
    selection_noise_bits=None,
    max_steps=1000,
    cell_cost=None,
    tolerance2=0.0,
) -> Ascent:
    """Climb ``w`` from ``start`` (inputs already checked); see the module docstring.

    ``costs`` are the move costs in ``moves(ndim)`` order, ``goals`` a list of cells.
    ``cell_cost`` (grid-shaped, or None) multiplies the cost of a move into each cell
    (docs/design.md §10.4); the walk ends within ``sqrt(tolerance2)`` (Euclidean, wrapped on
    periodic axes) of a goal.
    """
    table = move_table(costs, free.ndim)
    wait_cost = min(c for _, _, c in table)
    vmax = None if selection_noise_bits is None else 2.0 ** (-selection_noise_bits)
    goals = [tuple(g) for g in goals]
    cell = tuple(start)
    path = [cell]
    total = 0.0
    steps = 0
    prev = -1
    while True:
        if cell in goals or (
            tolerance2 > 0
            and straight_line_distance2(cell, goals, free.shape, periodic) <= tolerance2
        ):
            return Ascent(path, total, "reached", steps)
        legal = legal_moves(free, cell, table, corner_cutting, periodic)
        if cell_cost is not None:
            legal = [(j, m, c * float(cell_cost[m])) for j, m, c in legal]
        here = w[cell]
        if not legal or all(here >= w[m] for _, m, _ in legal):
            return Ascent(path, total, "spurious", steps)
        if steps >= max_steps:
            return Ascent(path, total, "steps", steps)
        if steps & 4095 == 4095:
            checkpoint(f"after {steps + 1} steps")
        scores = np.array([w[m] - c for _, m, c in legal] + [here - wait_cost])
        if vmax is not None:
            scores = scores + rng.uniform(0.0, vmax, size=scores.size)
        if selection == "maxnet":
            ok = np.isfinite(scores)
            idx = np.flatnonzero(ok)
            best = scores[idx[maxnet_winner(scores[ok])]]
        else:
            best = scores.max()
        choice = break_tie(scores[:-1], best, legal, prev, goals, free.shape, periodic)
        steps += 1
        if choice is None:  # wait
            if vmax is None:
                return Ascent(path, total, "stuck", steps)
            continue
        prev, cell, c = legal[choice]
        path.append(cell)
        total += c
