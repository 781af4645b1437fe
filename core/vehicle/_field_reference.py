"""The neural field on the heading lattice, written literally: Eq. 4 and 5 with conduction
delays (``docs/cost_field.md``) over the lattice's explicit graph.  It is the reference the
fast path (:func:`._search.field_wave`) is tested against, on small maps.  With a cost grid
a link's delay is the move's cost-weighted ticks from where it starts
(:func:`._search.move_ticks`), so delays differ from state to state; the theorem needs no
more than whole delays >= 1 per link.

Neuron ``k`` (a free lattice state) hears neuron ``m`` through each primitive usable from
``k`` that ends on ``m``; the link's delay is the move's cost in ticks.  Then

    x_k(t+1) = G(x_k(t) + y_k + s_k(t) - A f_k(t)),   s_k(t) = sum_links f_m(t - delay + 1)
    w_k(t+1) = w_k(t) + |f_k(t+1) - f_k(t)|

and the theorem of ``docs/cost_field.md`` holds with ``K`` the most links a neuron hears:
for ``A >= K + 2y``, ``w_k(n) = max(0, n - D_k)``, ``D_k`` the lattice cost from ``k`` to
the goal in ticks.  The proof there uses only that each link has a fixed whole delay >= 1
and that a neuron is never active at two consecutive ticks, so it carries over from the
grid's Moore couplings to the primitives unchanged.
"""

from __future__ import annotations

import numba
import numpy as np

from ._search import _clear, move_ticks


@numba.njit(cache=True, nogil=True)
def _edges(
    h,
    w,
    bins,
    gears,
    prefix,
    pad,
    free,
    by_start,
    drow,
    dcol,
    end,
    delay,
    rev,
    ptr,
    runs,
    change,
    wcost,
    cptr,
    ccell,
    cw,
    qscale,
):
    layer = h * w * bins
    src = []
    dst = []
    cost = []
    for gear in range(gears):
        for row in range(h):
            for col in range(w):
                for b in range(bins):
                    if not free[row, col, b]:
                        continue
                    s = ((gear * h + row) * w + col) * bins + b
                    for p in range(by_start[b], by_start[b + 1]):
                        if not _clear(prefix, pad, ptr, runs, p, row, col):
                            continue
                        ng = rev[p] if gears == 2 else 0
                        t = ((ng * h + row + drow[p]) * w + col + dcol[p]) * bins + end[p]
                        src.append(s)
                        dst.append(t)
                        step = move_ticks(p, row, col, delay, pad, wcost, cptr, ccell, cw, qscale)
                        cost.append(step + (change if ng != gear else 0))
    n = len(src)
    out = np.empty((3, n), dtype=np.int64)
    for i in range(n):
        out[0, i] = src[i]
        out[1, i] = dst[i]
        out[2, i] = cost[i]
    return out, layer * gears


def lattice_edges(space) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Every usable move of ``space`` as ``(src, dst, delay, n_states)``: the robot may go
    from state ``src[i]`` to ``dst[i]`` at a cost of ``delay[i]`` ticks (flat state indices
    of ``core.vehicle._search``), the space's cost grid included."""
    h, w, bins = space.free.shape
    out, n = _edges(
        h,
        w,
        bins,
        space.gears,
        space._prefix,
        space._pad,
        space.free,
        space._by_start,
        space._drow,
        space._dcol,
        space._end,
        space._delay,
        space._rev,
        space._ptr,
        space._runs,
        space._change,
        *space._costing,
    )
    return out[0], out[1], out[2], int(n)


def reference_field(
    n: int,
    src: np.ndarray,
    dst: np.ndarray,
    delay: np.ndarray,
    goals,
    ticks: int,
    *,
    inhibition: float | None = None,
    disturbance: float = 1.0,
) -> dict:
    """Run the delayed field on an explicit graph for ``ticks`` ticks from rest.

    Neuron ``src[i]`` hears ``dst[i]`` after ``delay[i] >= 1`` ticks; ``goals`` get the
    disturbance ``y``.  ``inhibition`` defaults to ``K + 2y``, ``K`` the most links one
    neuron hears (the theorem's bound).  Returns ``{"lta": (ticks + 1, n) float64, "active":
    (ticks + 1, n) bool, "inhibition": A}`` (row ``t`` = after ``t`` ticks).
    """
    src = np.asarray(src, dtype=np.int64)
    dst = np.asarray(dst, dtype=np.int64)
    delay = np.asarray(delay, dtype=np.int64)
    if delay.size and delay.min() < 1:
        raise ValueError("delay: every conduction delay must be a whole number of ticks >= 1")
    heard = np.bincount(src, minlength=n).max(initial=0)
    y = float(disturbance)
    a = float(heard + 2 * y) if inhibition is None else float(inhibition)
    depth = int(delay.max(initial=1)) + 1
    ring = np.zeros((depth, n), dtype=bool)  # f(t) at row t % depth; f(t <= 0) = 0
    x = np.zeros(n)
    lta = np.zeros((ticks + 1, n))
    active = np.zeros((ticks + 1, n), dtype=bool)
    drive = np.zeros(n)
    drive[np.asarray(goals, dtype=np.int64)] = y
    for t in range(ticks):
        f = x > 0
        sent = t - delay + 1
        arrived = np.where(sent >= 0, ring[sent % depth, dst], False)
        s = np.bincount(src, weights=arrived.astype(np.float64), minlength=n)
        x = np.maximum(x + drive + s - a * f, 0.0)
        f_next = x > 0
        lta[t + 1] = lta[t] + (f_next != f)
        active[t + 1] = f_next
        ring[(t + 1) % depth] = f_next
    return {"lta": lta, "active": active, "inhibition": a}
