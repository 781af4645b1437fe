"""Dubins curves: the shortest forward paths of bounded curvature between two poses.

Dubins (1957) showed that a shortest path of curvature at most ``1 / r`` between two poses is
one of six words of three segments: ``LSL, LSR, RSL, RSR`` (arc, straight, arc) and ``RLR,
LRL`` (three arcs), every arc of radius exactly ``r``.  :func:`dubins_word` solves one word in
closed form in the frame normalised by ``r`` (the formulas of Shkel & Lumelsky, 2001, as
written in A. Walker's ``dubins.c``); :func:`dubins_shortest` keeps the shortest feasible
one.  The motion primitives are Dubins curves between lattice states, and the A*
heuristic's obstacle-free part is :func:`dubins_length`.

Segments are ``L`` (turn left, counter-clockwise), ``S`` (straight) and ``R`` (turn right);
a word's parameters ``(t, p, q)`` are its segments' lengths divided by ``r`` (the arcs' turn
angles in radians).
"""

from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi

#: The six words, in :func:`dubins_word`'s numbering; a segment is 0 = L, 1 = S, 2 = R.
WORDS = ("LSL", "LSR", "RSL", "RSR", "RLR", "LRL")
SEGMENTS = np.array([[0, 1, 0], [0, 1, 2], [2, 1, 0], [2, 1, 2], [2, 0, 2], [0, 2, 0]])


@numba.njit(cache=True, nogil=True)
def mod2pi(a):
    """``a`` wrapped to ``[0, 2 pi)``; a value within 1e-10 of a full turn is 0 (rounding)."""
    v = a - TWO_PI * math.floor(a / TWO_PI)
    if v > TWO_PI - 1e-10:
        v = 0.0
    return v


@numba.njit(cache=True, nogil=True)
def dubins_word(d, alpha, beta, word):
    """``(t, p, q)`` of ``word`` from ``(0, 0, alpha)`` to ``(d, 0, beta)`` with ``r = 1``, or
    ``(-1, -1, -1)`` when that word cannot join them."""
    sa, sb = math.sin(alpha), math.sin(beta)
    ca, cb = math.cos(alpha), math.cos(beta)
    cab = math.cos(alpha - beta)
    if word == 0:  # LSL
        p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb)
        if p2 < 0.0:
            return -1.0, -1.0, -1.0
        tmp = math.atan2(cb - ca, d + sa - sb)
        return mod2pi(tmp - alpha), math.sqrt(max(p2, 0.0)), mod2pi(beta - tmp)
    if word == 3:  # RSR
        p2 = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa)
        if p2 < 0.0:
            return -1.0, -1.0, -1.0
        tmp = math.atan2(ca - cb, d - sa + sb)
        return mod2pi(alpha - tmp), math.sqrt(max(p2, 0.0)), mod2pi(tmp - beta)
    if word == 1:  # LSR
        p2 = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb)
        if p2 < 0.0:
            return -1.0, -1.0, -1.0
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        return mod2pi(tmp - alpha), p, mod2pi(tmp - mod2pi(beta))
    if word == 2:  # RSL
        p2 = d * d - 2.0 + 2.0 * cab - 2.0 * d * (sa + sb)
        if p2 < 0.0:
            return -1.0, -1.0, -1.0
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        return mod2pi(alpha - tmp), p, mod2pi(beta - tmp)
    if word == 4:  # RLR
        c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0
        if abs(c) > 1.0:
            return -1.0, -1.0, -1.0
        phi = math.atan2(ca - cb, d - sa + sb)
        p = mod2pi(TWO_PI - math.acos(c))
        t = mod2pi(alpha - phi + mod2pi(p / 2.0))
        return t, p, mod2pi(alpha - beta - t + mod2pi(p))
    # LRL
    c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0
    if abs(c) > 1.0:
        return -1.0, -1.0, -1.0
    phi = math.atan2(ca - cb, d + sa - sb)
    p = mod2pi(TWO_PI - math.acos(c))
    t = mod2pi(-alpha - phi + p / 2.0)
    return t, p, mod2pi(mod2pi(beta) - alpha - t + mod2pi(p))


@numba.njit(cache=True, nogil=True)
def dubins_shortest(x0, y0, th0, x1, y1, th1, r):
    """The shortest Dubins curve from ``(x0, y0, th0)`` to ``(x1, y1, th1)`` of radius ``r``:
    ``(word, t, p, q, length)``, ``length = (t + p + q) * r`` in the poses' unit."""
    dx, dy = x1 - x0, y1 - y0
    d = math.hypot(dx, dy) / r
    phi = math.atan2(dy, dx) if d > 0.0 else 0.0
    alpha = mod2pi(th0 - phi)
    beta = mod2pi(th1 - phi)
    best = math.inf
    bw, bt, bp, bq = -1, 0.0, 0.0, 0.0
    for w in range(6):
        t, p, q = dubins_word(d, alpha, beta, w)
        if t < 0.0:
            continue
        total = t + p + q
        if total < best - 1e-12:
            best, bw, bt, bp, bq = total, w, t, p, q
    return bw, bt, bp, bq, best * r


@numba.njit(cache=True, nogil=True)
def dubins_length(x0, y0, th0, x1, y1, th1, r):
    """The length of the shortest Dubins curve between two poses (radius ``r``)."""
    return dubins_shortest(x0, y0, th0, x1, y1, th1, r)[4]


def segment_end(x, y, th, kind: int, length: float, r: float):
    """The pose after driving ``length`` along one segment (0 = L, 1 = S, 2 = R) of radius
    ``r`` from ``(x, y, th)`` (numpy arrays or floats)."""
    if kind == 1:
        return x + length * np.cos(th), y + length * np.sin(th), th + 0.0 * length
    a = length / r
    if kind == 0:
        return x + r * (np.sin(th + a) - np.sin(th)), y + r * (np.cos(th) - np.cos(th + a)), th + a
    return x + r * (np.sin(th) - np.sin(th - a)), y + r * (np.cos(th - a) - np.cos(th)), th - a


def sample_curve(pose, word: int, params, r: float, step: float) -> np.ndarray:
    """Poses ``(k, 3)`` along a Dubins curve from ``pose`` every ``<= step`` of arc length,
    both ends included; each segment is integrated in closed form from its own start, so the
    last pose is the curve's end up to rounding. ``theta`` is continuous (not wrapped)."""
    x, y, th = (float(v) for v in pose)
    out = [np.array([[x, y, th]])]
    for kind, u in zip(SEGMENTS[word], params, strict=True):
        length = float(u) * r
        if length <= 1e-12:
            continue
        n = max(1, math.ceil(length / step - 1e-9))
        s = length * np.arange(1, n + 1) / n
        xs, ys, ts = segment_end(x, y, th, int(kind), s, r)
        out.append(np.stack([xs, ys, ts], axis=1))
        x, y, th = float(xs[-1]), float(ys[-1]), float(ts[-1])
    return np.concatenate(out)
