"""Reeds-Shepp curves: the shortest paths of bounded curvature between two poses when the car
may also drive backwards.

Reeds & Shepp (1990) showed that such a shortest path is one of 48 words of at most five
segments (arcs of radius exactly ``r`` and straights, with at most two cusps), in five
families ``CSC``, ``CCC``, ``CCCC``, ``CCSC`` and ``CCSCC``.  Their paper solves eight base
words in closed form (its formulas 8.1-8.11; two carry a known typo, corrected here as in
OMPL) in the frame of the start normalised by ``r``; the other words follow from three
symmetries of the problem, each a change of the goal ``(x, y, phi)``:

* **timeflip** ``(-x, y, -phi)``: the same word driven the other way (every segment's sign
  flips);
* **reflect** ``(x, -y, -phi)``: the mirror word (``L`` and ``R`` swap);
* **backwards** ``(x cos phi + y sin phi, x sin phi - y cos phi, phi)``: the word read from
  its end (segments in reverse order), for the families that are not their own reverse
  (``CCC``, ``CCSC``).

:func:`reeds_shepp_shortest` tries every base word under every symmetry and keeps the
shortest; :func:`reeds_shepp_length` is its length, the obstacle-free lower bound of the
heading lattice's A* for a car that may reverse (every lattice path is such a curve, so it
is never shorter).  Segments are ``0 = L`` (counter-clockwise), ``1 = S``, ``2 = R``, each
with a signed length in units of ``r`` (negative: driven backwards), as :mod:`._dubins`
numbers them.  The tests integrate every word back to its goal and check the length against
Dubins', the straight line and the heading change; ``benchmarks/bench_car.py`` compares it
with OMPL's ``ReedsSheppStateSpace``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

PI = math.pi
HALF_PI = 0.5 * math.pi
_ZERO = 1e-10  # a segment this short counts as zero length (rounding)

L, S, R = 0, 1, 2

#: The eight base words (Reeds & Shepp's numbering in the comment): their letters (-1 past
#: the end) and how the segments follow from the formula's ``(t, u, v)``: each entry names
#: ``t``, ``u``, ``v``, ``-u`` or ``-pi/2`` (0, 1, 2, 3, 4; -1 past the end).
_LETTERS = np.array(
    [
        [L, S, L, -1, -1],  # 8.1  L+ S+ L+
        [L, S, R, -1, -1],  # 8.2  L+ S+ R+
        [L, R, L, -1, -1],  # 8.3  L+ R- L
        [L, R, L, R, -1],  # 8.7  L+ R+ L- R-
        [L, R, L, R, -1],  # 8.8  L+ R- L- R+
        [L, R, S, L, -1],  # 8.9  L+ R-(pi/2) S- L-
        [L, R, S, R, -1],  # 8.10 L+ R-(pi/2) S- R-
        [L, R, S, L, R],  # 8.11 L+ R-(pi/2) S- L-(pi/2) R+
    ],
    dtype=np.int64,
)
_PATTERN = np.array(
    [
        [0, 1, 2, -1, -1],
        [0, 1, 2, -1, -1],
        [0, 1, 2, -1, -1],
        [0, 1, 3, 2, -1],
        [0, 1, 1, 2, -1],
        [0, 4, 1, 2, -1],
        [0, 4, 1, 2, -1],
        [0, 4, 1, 4, 2],
    ],
    dtype=np.int64,
)
#: The base words whose family is not its own reverse: tried "backwards" as well.
_BACKWARDS = np.array([False, False, True, False, False, True, True, False])


@numba.njit(cache=True, nogil=True)
def _wrap(a):
    """``a`` wrapped to ``[-pi, pi]``."""
    v = a - 2.0 * PI * math.trunc(a / (2.0 * PI))  # C's fmod
    if v < -PI:
        v += 2.0 * PI
    elif v > PI:
        v -= 2.0 * PI
    return v


@numba.njit(cache=True, nogil=True)
def _tau_omega(u, v, xi, eta, phi):
    """The first and last arcs of the CCCC words (Reeds & Shepp's tau and omega)."""
    delta = _wrap(u - v)
    a = math.sin(u) - math.sin(delta)
    b = math.cos(u) - math.cos(delta) - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
    tau = _wrap(t1 + PI) if t2 < 0.0 else _wrap(t1)
    return tau, _wrap(tau - u + v - phi)


@numba.njit(cache=True, nogil=True)
def _base(k, x, y, phi, sp, cp):
    """``(ok, t, u, v)`` of base word ``k`` to ``(x, y, phi)`` with ``r = 1`` (``sp``, ``cp``:
    the sine and cosine of ``phi``)."""
    if k == 0:  # 8.1
        u = math.hypot(x - sp, y - 1.0 + cp)
        t = math.atan2(y - 1.0 + cp, x - sp)
        v = _wrap(phi - t)
        return t >= -_ZERO and v >= -_ZERO, t, u, v
    if k == 1:  # 8.2
        xi, eta = x + sp, y - 1.0 - cp
        rho2 = xi * xi + eta * eta
        if rho2 < 4.0:
            return False, 0.0, 0.0, 0.0
        u = math.sqrt(rho2 - 4.0)
        t = _wrap(math.atan2(eta, xi) + math.atan2(2.0, u))
        v = _wrap(t - phi)
        return t >= -_ZERO and v >= -_ZERO, t, u, v
    if k == 2:  # 8.3 / 8.4
        xi, eta = x - sp, y - 1.0 + cp
        rho = math.hypot(xi, eta)
        if rho > 4.0:
            return False, 0.0, 0.0, 0.0
        u = -2.0 * math.asin(0.25 * rho)
        t = _wrap(math.atan2(eta, xi) + 0.5 * u + PI)
        v = _wrap(phi - t + u)
        return t >= -_ZERO and u <= _ZERO, t, u, v
    if k == 3:  # 8.7
        xi, eta = x + sp, y - 1.0 - cp
        rho = 0.25 * (2.0 + math.hypot(xi, eta))
        if rho > 1.0:
            return False, 0.0, 0.0, 0.0
        u = math.acos(rho)
        t, v = _tau_omega(u, -u, xi, eta, phi)
        return t >= -_ZERO and v <= _ZERO, t, u, v
    if k == 4:  # 8.8
        xi, eta = x + sp, y - 1.0 - cp
        rho = (20.0 - xi * xi - eta * eta) / 16.0
        if rho < 0.0 or rho > 1.0:
            return False, 0.0, 0.0, 0.0
        u = -math.acos(rho)
        if u < -HALF_PI:
            return False, 0.0, 0.0, 0.0
        t, v = _tau_omega(u, u, xi, eta, phi)
        return t >= -_ZERO and v >= -_ZERO, t, u, v
    if k == 5:  # 8.9
        xi, eta = x - sp, y - 1.0 + cp
        rho = math.hypot(xi, eta)
        if rho < 2.0:
            return False, 0.0, 0.0, 0.0
        r = math.sqrt(rho * rho - 4.0)
        u = 2.0 - r
        t = _wrap(math.atan2(eta, xi) + math.atan2(r, -2.0))
        v = _wrap(phi - HALF_PI - t)
        return t >= -_ZERO and u <= _ZERO and v <= _ZERO, t, u, v
    if k == 6:  # 8.10
        xi, eta = x + sp, y - 1.0 - cp
        rho = math.hypot(xi, eta)
        if rho < 2.0:
            return False, 0.0, 0.0, 0.0
        t = math.atan2(xi, -eta)
        u = 2.0 - rho
        v = _wrap(t + HALF_PI - phi)
        return t >= -_ZERO and u <= _ZERO and v <= _ZERO, t, u, v
    # k == 7: 8.11
    xi, eta = x + sp, y - 1.0 - cp
    rho = math.hypot(xi, eta)
    if rho < 2.0:
        return False, 0.0, 0.0, 0.0
    u = 4.0 - math.sqrt(rho * rho - 4.0)
    if u > _ZERO:
        return False, 0.0, 0.0, 0.0
    t = _wrap(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _wrap(t - phi)
    return t >= -_ZERO and v >= -_ZERO, t, u, v


@numba.njit(cache=True, nogil=True)
def _segment(pattern, t, u, v):
    if pattern == 0:
        return t
    if pattern == 1:
        return u
    if pattern == 2:
        return v
    if pattern == 3:
        return -u
    return -HALF_PI


@numba.njit(cache=True, nogil=True)
def _shortest_normalised(x, y, phi, letters, lengths):
    """The shortest word to ``(x, y, phi)`` with ``r = 1``: its length, and its letters and
    signed segment lengths written into ``letters`` / ``lengths`` (5 each, -1 / 0 past the
    end)."""
    best = np.inf
    xb = x * math.cos(phi) + y * math.sin(phi)
    yb = x * math.sin(phi) - y * math.cos(phi)
    for k in range(8):
        for back in range(2 if _BACKWARDS[k] else 1):
            bx, by = (xb, yb) if back else (x, y)
            for sym in range(4):  # identity, timeflip, reflect, both
                flip = sym == 1 or sym == 3
                mirror = sym >= 2
                gx = -bx if flip else bx
                gy = -by if mirror else by
                gphi = -phi if flip != mirror else phi
                ok, t, u, v = _base(k, gx, gy, gphi, math.sin(gphi), math.cos(gphi))
                if not ok:
                    continue
                total = 0.0
                for i in range(5):
                    if _PATTERN[k, i] >= 0:
                        total += abs(_segment(_PATTERN[k, i], t, u, v))
                if total >= best:
                    continue
                best = total
                n = 0
                for i in range(5):
                    if _PATTERN[k, i] >= 0:
                        n += 1
                for i in range(5):
                    letters[i] = -1
                    lengths[i] = 0.0
                for i in range(n):
                    j = n - 1 - i if back else i
                    seg = _segment(_PATTERN[k, j], t, u, v)
                    letter = _LETTERS[k, j]
                    if mirror and letter != S:
                        letter = R if letter == L else L
                    letters[i] = letter
                    lengths[i] = -seg if flip else seg
    return best


@numba.njit(cache=True, nogil=True)
def _relative(x0, y0, th0, x1, y1, th1, r):
    dx, dy = x1 - x0, y1 - y0
    c, s = math.cos(th0), math.sin(th0)
    return (c * dx + s * dy) / r, (-s * dx + c * dy) / r, th1 - th0


@numba.njit(cache=True, nogil=True)
def _length_normalised(x, y, phi):
    """:func:`_shortest_normalised`'s length alone, for the A* heuristic's hot path: no
    arrays, the sine and cosine of ``phi`` taken once, and a family skipped when its fixed
    quarter turns alone (``CCSC`` pi/2, ``CCSCC`` pi) are no shorter than the best so far
    (the tests check it agrees with :func:`_shortest_normalised`)."""
    best = np.inf
    sp, cp = math.sin(phi), math.cos(phi)
    xb = x * cp + y * sp
    yb = x * sp - y * cp
    for k in range(8):
        if (k == 5 or k == 6) and best <= HALF_PI:
            continue
        if k == 7 and best <= PI:
            continue
        for back in range(2 if _BACKWARDS[k] else 1):
            bx, by = (xb, yb) if back else (x, y)
            for sym in range(4):
                flip = sym == 1 or sym == 3
                mirror = sym >= 2
                neg = flip != mirror  # the goal's heading is -phi
                ok, t, u, v = _base(
                    k,
                    -bx if flip else bx,
                    -by if mirror else by,
                    -phi if neg else phi,
                    -sp if neg else sp,
                    cp,
                )
                if ok:
                    total = 0.0
                    for i in range(5):
                        if _PATTERN[k, i] >= 0:
                            total += abs(_segment(_PATTERN[k, i], t, u, v))
                    best = min(best, total)
    return best


@numba.njit(cache=True, nogil=True)
def reeds_shepp_length(x0, y0, th0, x1, y1, th1, r):
    """The length of the shortest Reeds-Shepp curve between two poses (radius ``r``)."""
    x, y, phi = _relative(x0, y0, th0, x1, y1, th1, r)
    return r * _length_normalised(x, y, phi)


def reeds_shepp_shortest(pose0, pose1, r: float):
    """The shortest Reeds-Shepp curve from ``pose0`` to ``pose1`` (``(x, y, theta)`` each) of
    radius ``r``: ``(word, lengths)``, the word as a string of ``L`` / ``S`` / ``R`` and the
    segments' signed lengths in the units of ``r`` (negative: backwards), their absolute sum
    the curve's length."""
    if not r > 0 or not math.isfinite(r):
        raise ValueError(f"r: a positive finite turning radius, got {r!r}")
    x, y, phi = _relative(*(float(v) for v in pose0), *(float(v) for v in pose1), float(r))
    letters = np.empty(5, dtype=np.int64)
    lengths = np.empty(5)
    _shortest_normalised(x, y, phi, letters, lengths)
    keep = letters >= 0
    word = "".join("LSR"[k] for k in letters[keep])
    return word, lengths[keep] * r


def reeds_shepp_end(pose0, word: str, lengths, r: float) -> tuple[float, float, float]:
    """The pose reached from ``pose0`` by driving ``word`` with signed ``lengths`` (in the
    units of ``r``), each segment integrated in closed form (an independent check)."""
    x, y, th = (float(v) for v in pose0)
    for letter, length in zip(word, lengths, strict=True):
        if letter == "S":
            x, y = x + length * math.cos(th), y + length * math.sin(th)
            continue
        a = length / r if letter == "L" else -length / r
        x += r * (math.sin(th + a) - math.sin(th)) * (1 if letter == "L" else -1)
        y += r * (math.cos(th) - math.cos(th + a)) * (1 if letter == "L" else -1)
        th += a
    return x, y, th
