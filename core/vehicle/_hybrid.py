"""The ``"hybrid"`` engine's kernel: weighted A* on the heading lattice with analytic
expansions, nav2 Smac Hybrid-A*'s two shortcuts, with the bound they keep stated and kept.

**Weighted A*.** The key of a state is ``g + weight * h`` with ``h`` the exact engine's
admissible bound (:func:`._search._heuristic`: the max of the obstacle-free Dubins /
Reeds-Shepp distance and the cached 2-D distance field).  A state whose cost falls after it
was expanded is queued again, as in :func:`._search.best_first`, so the classic argument
holds: until the goal is popped some state ``n`` on a cheapest path is queued with its exact
cost ``g*(n)``, and its key ``g*(n) + weight * h(n) <= weight * (g*(n) + h(n)) <= weight *
C*`` (``C*`` the lattice optimum), so the goal pops with a cost at most ``weight * C*``.

**Analytic expansion** (Smac's ``analytic_expansion_ratio``): now and then (every
``max(1, floor(d / ratio))`` expansions, ``d`` the smallest bound in cells seen so far, so
more often near the goal) the expanded state tries the shortest obstacle-free Dubins (forward
only) or Reeds-Shepp (with reverse) curve to the goal state's pose.  The curve is sampled
every ``step`` cells of arc length, and at every sample the footprint grown by the lattice's
``margin`` is tested against the blocked cells (and off the map) with the same separating-axis
tests the primitives' swept cells are built with (:mod:`._geometry`), so the curve is as safe
as a primitive.  A free curve gives a path of cost ``U = g(s) + curve``; it is returned once
``U`` is no more than the smallest key in the queue (at once when ``U <= key(s)``, which is
the usual case for ``weight > 1``), so the same argument bounds it: ``U <= min key <= weight *
C*``.  With ``weight = 1`` a curve is taken only when it is no dearer than the lattice
optimum.

The states and work arrays are those of :func:`._search.best_first` (which see).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .._exact import _heap_pop, _heap_push
from ._dubins import SEGMENTS, dubins_shortest
from ._geometry import polygon_touches_square, rect_touches_square
from ._reeds_shepp import _relative, _shortest_normalised
from ._search import INF, _clear, _heuristic, move_ticks


@numba.njit(cache=True, nogil=True)
def _blocked(prefix, pad, cx, cy):
    """Whether cell ``(cx, cy)`` (``x`` right = col, ``y`` up = -row) is blocked or off the
    map (the padded prefix sums of :func:`._search.blocked_prefix`; beyond the pad too)."""
    i = -cy + pad
    j = cx + pad
    if i < 0 or i >= prefix.shape[0] or j < 0 or j + 1 >= prefix.shape[1]:
        return True
    return prefix[i, j + 1] - prefix[i, j] != 0


@numba.njit(cache=True, nogil=True)
def pose_clear(prefix, pad, x, y, th, kind, half_length, half_width, outline, half, xs, ys):
    """Whether the grown footprint at pose ``(x, y, th)`` (cells, ``y`` up) touches no
    blocked cell: ``kind`` 0 the rectangle of half extents ``half_length`` x ``half_width``
    (:func:`._geometry.rect_touches_square`), 1 the polygon ``outline`` against squares of
    half side ``half`` (:func:`._geometry.polygon_touches_square`; ``xs``, ``ys`` scratch)."""
    if kind == 0:
        reach = math.hypot(half_length, half_width) + 1.0
        for cx in range(math.floor(x - reach), math.ceil(x + reach) + 1):
            for cy in range(math.floor(y - reach), math.ceil(y + reach) + 1):
                if _blocked(prefix, pad, cx, cy) and rect_touches_square(
                    x, y, th, half_length, half_width, cx, cy
                ):
                    return False
        return True
    c, s = math.cos(th), math.sin(th)
    k = outline.shape[0]
    for j in range(k):
        xs[j] = x + c * outline[j, 0] - s * outline[j, 1]
        ys[j] = y + s * outline[j, 0] + c * outline[j, 1]
    for cx in range(math.floor(xs[:k].min() - half), math.ceil(xs[:k].max() + half) + 1):
        for cy in range(math.floor(ys[:k].min() - half), math.ceil(ys[:k].max() + half) + 1):
            if _blocked(prefix, pad, cx, cy) and polygon_touches_square(
                xs[:k], ys[:k], cx, cy, half
            ):
                return False
    return True


@numba.njit(cache=True, nogil=True)
def drive(x, y, th, letter, length, r):
    """The pose after driving signed ``length`` (cells; negative backwards) along one segment
    ``letter`` (0 = L, 1 = S, 2 = R) of radius ``r`` from ``(x, y, th)``."""
    if letter == 1:
        return x + length * math.cos(th), y + length * math.sin(th), th
    if letter == 0:
        a = length / r
        return (
            x + r * (math.sin(th + a) - math.sin(th)),
            y + r * (math.cos(th) - math.cos(th + a)),
            th + a,
        )
    a = -length / r
    return (
        x - r * (math.sin(th + a) - math.sin(th)),
        y - r * (math.cos(th) - math.cos(th + a)),
        th + a,
    )


@numba.njit(cache=True, nogil=True)
def analytic_curve(model, x0, y0, th0, x1, y1, th1, r, letters, lengths):
    """The shortest obstacle-free curve from ``(x0, y0, th0)`` to ``(x1, y1, th1)`` (cells):
    Dubins (``model`` 1) or Reeds-Shepp (``model`` 2).  Writes its segments' letters (-1 past
    the end) and signed lengths in cells into ``letters`` / ``lengths`` (5 each) and returns
    how many there are (0: none)."""
    for i in range(5):
        letters[i] = -1
        lengths[i] = 0.0
    if model == 1:
        word, t, p, q, _ = dubins_shortest(x0, y0, th0, x1, y1, th1, r)
        if word < 0:
            return 0
        for i in range(3):
            letters[i] = SEGMENTS[word, i]
        lengths[0], lengths[1], lengths[2] = t * r, p * r, q * r
        return 3
    x, y, phi = _relative(x0, y0, th0, x1, y1, th1, r)
    total = _shortest_normalised(x, y, phi, letters, lengths)
    if not math.isfinite(total):
        return 0
    k = 0
    for i in range(5):
        if letters[i] >= 0:
            lengths[i] *= r
            k = i + 1
    return k


@numba.njit(cache=True, nogil=True)
def curve_clear(
    prefix, pad, x, y, th, letters, lengths, k, r, step, kind, hl, hw, outline, half, xs, ys
):
    """Whether the grown footprint is clear at every sample of the curve (every ``<= step``
    cells of arc length, each segment from its own start; the start pose not tested)."""
    for i in range(k):
        sl = lengths[i]
        n = math.ceil(abs(sl) / step - 1e-9)
        for j in range(1, n + 1):
            px, py, pth = drive(x, y, th, letters[i], sl * j / n, r)
            if not pose_clear(prefix, pad, px, py, pth, kind, hl, hw, outline, half, xs, ys):
                return False
        if n > 0:
            x, y, th = drive(x, y, th, letters[i], sl, r)
    return True


@numba.njit(cache=True, nogil=True)
def curve_ticks(
    x, y, th, letters, lengths, k, r, step, q, reverse_penalty, change, gear, wcost, pad
):
    """The curve's cost in whole ticks (``q`` per cell): its length, reverse segments times
    ``reverse_penalty``, rounded up, plus ``change`` per change of direction (against the
    state's ``gear`` first; ``change`` is 0 unless the lattice has two gears).  With a cost
    grid (``wcost``, padded by ``pad`` as :func:`._search.move_ticks` reads it) each piece
    between samples (at most ``step`` of arc) is charged its length times the cost of the
    cell holding its midpoint."""
    total = 0.0
    changes = 0
    last = gear
    for i in range(k):
        sl = lengths[i]
        if abs(sl) <= 1e-12:
            continue
        g = 1 if sl < 0 else 0
        scale = q * (reverse_penalty if g == 1 else 1.0)
        if g != last:
            changes += 1
        last = g
        if wcost.shape[0] == 0:
            total += abs(sl) * scale
        else:
            n = math.ceil(abs(sl) / step - 1e-9)
            for j in range(n):
                mx, my, _ = drive(x, y, th, letters[i], sl * (j + 0.5) / n, r)
                row = -math.floor(my + 0.5) + pad
                col = math.floor(mx + 0.5) + pad
                c = 1.0
                if 0 <= row < wcost.shape[0] and 0 <= col < wcost.shape[1]:
                    c = wcost[row, col]
                total += abs(sl) / n * c * scale
        x, y, th = drive(x, y, th, letters[i], sl, r)
    return np.int64(math.ceil(total - 1e-9)) + changes * change


@numba.njit(cache=True, nogil=True)
def hybrid_first(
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
    starts,
    goal_mask,
    mode,
    h2d,
    kappa_q,
    goal,
    radius,
    q,
    weight,
    analytic,
    ratio,
    reverse_penalty,
    cell_ticks,
    step,
    kind,
    half_length,
    half_width,
    outline,
    half,
    g,
    key,
    parent,
    via,
    heap,
    pos,
    touched,
):
    """Weighted A* with analytic expansions (module docstring) from ``starts`` to the first
    goal state popped or the first curve accepted; ``analytic`` 0 (none), 1 (Dubins) or 2
    (Reeds-Shepp) to the pose ``goal`` (cells, ``y`` up).

    ``q`` scales the obstacle-free bound (ticks per cell times the least cell cost, as for
    :func:`._search.best_first`); ``cell_ticks`` is the ticks per cell a curve is charged.

    Returns ``(state, cost, primitives, expansions, tries, letters, lengths, k)``: ``state =
    -1`` when no goal is reachable, else the lattice state the primitives reach; ``k > 0``
    when the path goes on from there along the curve ``letters`` / ``lengths`` (cells) to
    the goal.  ``tries`` counts the curves tried.  The work arrays are
    :func:`._search.best_first`'s, clean in and out.
    """
    layer = h * w * bins
    bin_width = 2.0 * math.pi / bins
    nv = outline.shape[0]
    xs = np.empty(max(nv, 1))
    ys = np.empty(max(nv, 1))
    letters = np.full(5, -1, dtype=np.int64)
    lengths = np.zeros(5)
    best_letters = np.full(5, -1, dtype=np.int64)
    best_lengths = np.zeros(5)
    best_k = 0
    best_state = -1
    best_cost = INF
    size = 0
    nt = 0
    for s in starts:
        if g[s] == INF:
            touched[nt] = s
            nt += 1
        g[s] = 0
        key[s] = weight * _heuristic(mode, s, h, w, bins, h2d, kappa_q, goal, radius, q, bin_width)
        size = _heap_push(heap, pos, key, size, s)
    expansions = 0
    tries = 0
    countdown = 0
    closest = np.inf
    found = -1
    while size > 0:
        if best_state >= 0 and key[heap[0]] >= best_cost:
            break  # the curve found is within the bound: no queued state can beat it by more
        s, size = _heap_pop(heap, pos, key, size, -2)
        if goal_mask[s % layer]:
            found = s
            break
        expansions += 1
        gear = s // layer
        cell = (s - gear * layer) // bins
        b = s % bins
        row = cell // w
        col = cell - row * w
        if analytic > 0:
            countdown -= 1
            if countdown <= 0:
                hs = (key[s] - g[s]) / weight / q  # the bound in cells
                closest = min(closest, hs)
                countdown = max(1, math.floor(min(closest, 1e9) / ratio))
                tries += 1
                x, y, th = float(col), float(-row), b * bin_width
                k = analytic_curve(
                    analytic, x, y, th, goal[0], goal[1], goal[2], radius, letters, lengths
                )
                if k > 0:
                    u = g[s] + curve_ticks(
                        x,
                        y,
                        th,
                        letters,
                        lengths,
                        k,
                        radius,
                        step,
                        cell_ticks,
                        reverse_penalty,
                        change,
                        gear,
                        wcost,
                        pad,
                    )
                    if u < best_cost and curve_clear(
                        prefix,
                        pad,
                        x,
                        y,
                        th,
                        letters,
                        lengths,
                        k,
                        radius,
                        step,
                        kind,
                        half_length,
                        half_width,
                        outline,
                        half,
                        xs,
                        ys,
                    ):
                        best_cost = u
                        best_state = s
                        best_k = k
                        best_letters[:] = letters
                        best_lengths[:] = lengths
                        if u <= key[s]:
                            break  # key[s] was the smallest key queued
        for p in range(by_start[b], by_start[b + 1]):
            nr, nc = row + drow[p], col + dcol[p]
            if nr < 0 or nr >= h or nc < 0 or nc >= w or not free[nr, nc, end[p]]:
                continue
            ng = rev[p] if gears == 2 else 0
            step_ticks = move_ticks(p, row, col, delay, pad, wcost, cptr, ccell, cw, qscale)
            cost = g[s] + step_ticks + (change if ng != gear else 0)
            t = ((ng * h + nr) * w + nc) * bins + end[p]
            if cost < g[t] and cost < best_cost and _clear(prefix, pad, ptr, runs, p, row, col):
                if g[t] != INF:
                    hv = key[t] - g[t]  # its weighted bound, from its key
                else:
                    hv = weight * _heuristic(
                        mode, t, h, w, bins, h2d, kappa_q, goal, radius, q, bin_width
                    )
                if not math.isfinite(hv):
                    continue
                if g[t] == INF:
                    touched[nt] = t
                    nt += 1
                g[t] = cost
                parent[t] = s
                via[t] = p
                key[t] = cost + hv
                size = _heap_push(heap, pos, key, size, t)
    total = INF
    curve = 0
    if found >= 0 and g[found] < best_cost:
        total = g[found]
    elif best_state >= 0:
        found = best_state
        total = best_cost
        curve = best_k
    else:
        found = -1
    steps = 0
    if found >= 0:
        s = found
        while parent[s] >= 0:
            steps += 1
            s = parent[s]
    prims = np.empty(steps, dtype=np.int64)
    if found >= 0:
        s = found
        k = steps
        while parent[s] >= 0:
            k -= 1
            prims[k] = via[s]
            s = parent[s]
    for i in range(nt):
        s = touched[i]
        g[s] = INF
        key[s] = np.inf
        parent[s] = -1
        via[s] = -1
        pos[s] = -1
    return found, total, prims, expansions, tries, best_letters, best_lengths, curve


#: Smac's default ``analytic_expansion_ratio``: try a curve every ``d / ratio`` expansions.
RATIO = 3.5
#: The weight ``engine="hybrid"`` uses unless told.
DEFAULT_WEIGHT = 2.0
#: The largest weight taken.
MAX_WEIGHT = 100.0


def check_weight(value) -> float:
    """``heuristic_weight``: a finite number in ``[1, MAX_WEIGHT]``."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | float | np.number):
        raise ValueError(f"heuristic_weight must be a number >= 1, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or not 1.0 <= v <= MAX_WEIGHT:
        raise ValueError(f"heuristic_weight must be in [1, {MAX_WEIGHT:g}], got {value!r}")
    return v


def curve_poses(x, y, th, letters, lengths, k, r, step) -> np.ndarray:
    """Poses ``(n, 3)`` (cells, ``y`` up, ``theta`` continuous) along the curve every ``<=
    step`` of arc length, its start left out, and per pose whether it is driven backwards."""
    out, back = [], []
    for i in range(k):
        sl = float(lengths[i])
        n = math.ceil(abs(sl) / step - 1e-9)
        for j in range(1, n + 1):
            out.append(drive(x, y, th, int(letters[i]), sl * j / n, r))
            back.append(sl < 0)
        if n > 0:
            x, y, th = drive(x, y, th, int(letters[i]), sl, r)
    return np.array(out, dtype=np.float64).reshape(-1, 3), np.array(back, dtype=bool)


def plan_hybrid(space, common, args, *, weight, analytic, step):
    """:func:`hybrid_first` on ``space``'s work arrays; ``common`` and ``args`` are what
    :meth:`CarSpace.plan` passes :func:`._search.best_first` (``args[-7:]``: the starts,
    goal mask, mode, 2-D bound, its scale, the goal in cells, the radius and ``q``).
    Returns ``(state, cost, primitives, expansions, tries, curve)``, ``curve`` ``None`` or
    its ``(letters, lengths)`` in cells."""
    v = space.vehicle
    shape = v.footprint_shape(space.margin, space.resolution)
    if shape[0] == "rect":
        kind, hl, hw, outline, half = 0, shape[1], shape[2], np.zeros((0, 2)), 0.0
    else:
        kind, hl, hw, half = 1, 0.0, 0.0, float(shape[2])
        outline = np.ascontiguousarray(np.asarray(shape[1], dtype=np.float64).reshape(-1, 2))
    model = (2 if v.reverse else 1) if analytic else 0
    space._search_arrays()
    found, total, via, expansions, tries, letters, lengths, k = hybrid_first(
        *common,
        *args,
        weight,
        model,
        RATIO,
        float(v.reverse_penalty),
        float(space.ticks_per_cell),
        step,
        kind,
        float(hl),
        float(hw),
        outline,
        half,
        *space._work,
    )
    curve = (letters[:k].copy(), lengths[:k].copy()) if k > 0 and found >= 0 else None
    return found, total, via, expansions, tries, curve


def add_curve(space, path, letters, lengths, goal_state, goal_report, step):
    """``path`` (a :class:`CarPath` to the state the curve starts from) with the curve to
    ``goal_state`` appended: its poses, one move per segment (``analytic: true``; ``start`` /
    ``end`` the heading bins nearest the segment's ends, ``dx`` / ``dy`` the cells between
    them), and the goal state."""
    import dataclasses

    res = space.resolution
    r = space.vehicle.turning_radius / res
    h = space.grid.shape[0]
    bins = space.vehicle.headings
    ox, oy = space.origin
    row, col, _b = (int(v) for v in path.states[-1])
    th = float(path.poses[-1, 2])  # continuous: the bin's heading up to whole turns
    x, y = float(col), float(-row)
    poses, back = curve_poses(x, y, th, letters, lengths, len(letters), r, step)
    moves = []
    for letter, sl in zip(letters.tolist(), lengths.tolist(), strict=True):
        if abs(sl) <= 1e-12:
            continue
        x1, y1, th1 = drive(x, y, th, int(letter), sl, r)
        moves.append(
            {
                "start": round(th / space.bin_width) % bins,
                "end": round(th1 / space.bin_width) % bins,
                "dx": round(x1) - round(x),
                "dy": round(y1) - round(y),
                "word": "LSR"[int(letter)],
                "reverse": bool(sl < 0),
                "length": abs(sl) * res,
                "analytic": True,
            }
        )
        x, y, th = x1, y1, th1
    metres = np.empty_like(poses)
    metres[:, 0] = ox + (poses[:, 0] + 0.5) * res
    metres[:, 1] = oy + (h + poses[:, 1] - 0.5) * res  # y = -row
    metres[:, 2] = poses[:, 2]
    reverse = np.concatenate([path.reverse, back])
    if not path.primitives and len(back):
        reverse[0] = back[0]  # the first pose takes the first move's gear
    return dataclasses.replace(
        path,
        poses=np.concatenate([path.poses, metres]),
        reverse=reverse,
        states=np.concatenate([path.states, np.array([goal_state], dtype=np.int64)]),
        primitives=[*path.primitives, *moves],
        length=path.length + float(np.abs(lengths).sum() * res),
        goal=goal_report,
    )
