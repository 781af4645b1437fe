"""Bit-parallel fast path of Eq. 4-5, exact when ``A >= 18`` and there is no STA noise.

Why it is exact: with ``A >= 18`` a neuron that turns on (``x <= 8 + y``) always turns off
on the next tick, so an inactive neuron has ``x = 0`` and becomes active iff it is the goal
or hears an active neighbour, with ``x = y [goal] + (active neighbours last tick)``.  The
active outputs are packed 64 per ``uint64`` word and a whole row of words is updated with
shifts and ORs.  The LTA (Eq. 5 toggle count) is kept as "ticks since the first toggle
minus ticks without a toggle", both counted exactly; tests check every tick against
``reference_step``.
"""

from __future__ import annotations

import numba
import numpy as np

_U0 = np.uint64(0)
_U1 = np.uint64(1)
_U63 = np.uint64(63)
_DIAGONALS = (0, 2, 5, 7)  # MOVES indices of NW, NE, SW, SE


@numba.njit(cache=True, nogil=True)
def pack_bits(a):
    """Pack a (H, W) bool array into (H, ceil(W / 64)) uint64 words, column c -> bit c % 64."""
    h, w = a.shape
    nw = (w + 63) // 64
    out = np.zeros((h, nw), dtype=np.uint64)
    for r in range(h):
        for c in range(w):
            if a[r, c]:
                out[r, c >> 6] |= np.uint64(1) << np.uint64(c & 63)
    return out


@numba.njit(cache=True, nogil=True)
def unpack_bits(words, w):
    """Inverse of :func:`pack_bits` for width ``w``."""
    h = words.shape[0]
    out = np.zeros((h, w), dtype=np.bool_)
    for r in range(h):
        for c in range(w):
            out[r, c] = (words[r, c >> 6] >> np.uint64(c & 63)) & np.uint64(1) != 0
    return out


# De Bruijn lookup: the index of a word's lowest set bit without scanning all 64 bits
_DEBRUIJN = np.uint64(0x03F79D71B4CB0A89)
_DEBRUIJN_INDEX = np.zeros(64, dtype=np.int64)
for _i in range(64):  # Python ints: the product wraps modulo 2**64 as in the kernel
    _DEBRUIJN_INDEX[(((1 << _i) * 0x03F79D71B4CB0A89) % 2**64) >> 58] = _i


@numba.njit(cache=True, nogil=True)
def _lowest_bit(x):
    b = x & (~x + np.uint64(1))
    return _DEBRUIJN_INDEX[(b * _DEBRUIJN) >> np.uint64(58)]


@numba.njit(cache=True, nogil=True)
def _scatter_set(word, r, k, w, target, value):
    while word:
        c = k * 64 + _lowest_bit(word)
        if c < w:
            target[r, c] = value
        word &= word - np.uint64(1)


@numba.njit(cache=True, nogil=True)
def _scatter_add(word, r, k, w, target):
    while word:
        c = k * 64 + _lowest_bit(word)
        if c < w:
            target[r, c] += 1
        word &= word - np.uint64(1)


@numba.njit(cache=True, nogil=True)
def _tick(
    act,
    new,
    free_b,
    goal_r,
    goal_k,
    goal_bit,
    diag,
    corner_cutting,
    ever,
    t0,
    missed,
    tick_after,
    w,
):
    h, nw = act.shape
    one = np.uint64(1)
    top = np.uint64(63)
    zero = np.uint64(0)
    for r in range(h):
        for k in range(nw):
            # (row word, its west-shifted and east-shifted versions) for rows r-1, r, r+1
            c = act[r, k]
            lo = act[r, k - 1] >> top if k > 0 else zero
            hi = act[r, k + 1] << top if k + 1 < nw else zero
            hear = ((c << one) | lo) | ((c >> one) | hi)
            if r > 0:
                u = act[r - 1, k]
                ulo = act[r - 1, k - 1] >> top if k > 0 else zero
                uhi = act[r - 1, k + 1] << top if k + 1 < nw else zero
                uw = (u << one) | ulo
                ue = (u >> one) | uhi
                if corner_cutting:
                    hear |= u | uw | ue
                else:
                    hear |= u | (uw & diag[0, r, k]) | (ue & diag[1, r, k])
            if r + 1 < h:
                d = act[r + 1, k]
                dlo = act[r + 1, k - 1] >> top if k > 0 else zero
                dhi = act[r + 1, k + 1] << top if k + 1 < nw else zero
                dw = (d << one) | dlo
                de = (d >> one) | dhi
                if corner_cutting:
                    hear |= d | dw | de
                else:
                    hear |= d | (dw & diag[2, r, k]) | (de & diag[3, r, k])
            if r == goal_r and k == goal_k:
                hear |= goal_bit
            nv = ~c & free_b[r, k] & hear
            new[r, k] = nv
            e = ever[r, k]
            anomaly = e & ~(nv ^ c)  # reached earlier, did not toggle now
            if anomaly != zero:
                _scatter_add(anomaly, r, k, w, missed)
            fresh = nv & ~e
            if fresh != zero:
                _scatter_set(fresh, r, k, w, t0, tick_after)
                ever[r, k] = e | fresh


@numba.njit(cache=True, nogil=True)
def _row_spread(act, r, out, q, nw):
    """``out[q] = west | row | east`` of row ``r``: the cell or a horizontal neighbour is on."""
    one = np.uint64(1)
    top = np.uint64(63)
    if nw == 1:
        c = act[r, 0]
        out[q, 0] = c | (c << one) | (c >> one)
        return
    c = act[r, 0]
    out[q, 0] = c | (c << one) | (c >> one) | (act[r, 1] << top)
    for k in range(1, nw - 1):
        c = act[r, k]
        out[q, k] = c | (c << one) | (c >> one) | (act[r, k - 1] >> top) | (act[r, k + 1] << top)
    c = act[r, nw - 1]
    out[q, nw - 1] = c | (c << one) | (c >> one) | (act[r, nw - 2] >> top)


@numba.njit(cache=True, nogil=True)
def _tick_corner_cutting(
    act, new, free_b, goal_r, goal_k, goal_bit, ever, t0, missed, tick_after, w, spread
):
    # With corner cutting every neighbour couples, so "hears an active neighbour" is the
    # OR of the three rows' horizontal spreads (the cell's own bit is harmless: an active
    # cell turns off whatever it hears).  spread: (4, nw) scratch; rows 0-2 roll through
    # the grid, row 3 stays zero (the rows beyond the edges).  2-D indexing throughout:
    # numba row views cost more than the work here.
    h, nw = act.shape
    zero = np.uint64(0)
    _row_spread(act, 0, spread, 1, nw)
    for r in range(h):
        p = 3 if r == 0 else r % 3
        cur = (r + 1) % 3
        q = 3
        if r + 1 < h:
            q = (r + 2) % 3
            _row_spread(act, r + 1, spread, q, nw)
        flag = zero  # does any word of the row need Eq. 5 bookkeeping?
        for k in range(nw):  # branch-free: the whole of Eq. 4 for 64 neurons
            c = act[r, k]
            nv = ~c & free_b[r, k] & (spread[p, k] | spread[cur, k] | spread[q, k])
            new[r, k] = nv
            e = ever[r, k]
            flag |= (e & ~(nv ^ c)) | (nv & ~e)
        if r == goal_r:  # the disturbance: the goal turns on whenever it is off
            c = act[r, goal_k]
            nv = new[r, goal_k] | (~c & goal_bit)
            new[r, goal_k] = nv
            e = ever[r, goal_k]
            flag |= (e & ~(nv ^ c)) | (nv & ~e)
        if flag == zero:
            continue
        for k in range(nw):  # Eq. 5 bookkeeping: first toggles and missed toggles
            e = ever[r, k]
            nv = new[r, k]
            anomaly = e & ~(nv ^ act[r, k])
            fresh = nv & ~e
            if (anomaly | fresh) != zero:
                if anomaly != zero:
                    _scatter_add(anomaly, r, k, w, missed)
                if fresh != zero:
                    _scatter_set(fresh, r, k, w, t0, tick_after)
                    ever[r, k] = e | fresh


@numba.njit(cache=True, nogil=True)
def _run(
    bufs,
    cur,
    free_b,
    goal_r,
    goal_k,
    goal_bit,
    diag,
    corner_cutting,
    ever,
    t0,
    missed,
    tick,
    w,
    max_ticks,
    stop_r,
    stop_c,
):
    """Tick up to ``max_ticks`` times, stopping once (stop_r, stop_c) is active (stop_r < 0:
    never).  Returns ``(ticks done, index of the current buffer)``."""
    sk = stop_c >> 6
    sb = np.uint64(stop_c & 63)
    spread = np.zeros((4, bufs.shape[2]), dtype=np.uint64)
    for t in range(max_ticks):
        if corner_cutting:
            _tick_corner_cutting(
                bufs[cur],
                bufs[1 - cur],
                free_b,
                goal_r,
                goal_k,
                goal_bit,
                ever,
                t0,
                missed,
                tick + t + 1,
                w,
                spread,
            )
        else:
            _tick(
                bufs[cur],
                bufs[1 - cur],
                free_b,
                goal_r,
                goal_k,
                goal_bit,
                diag,
                False,
                ever,
                t0,
                missed,
                tick + t + 1,
                w,
            )
        cur = 1 - cur
        if stop_r >= 0 and (bufs[cur][stop_r, sk] >> sb) & np.uint64(1):
            return t + 1, cur
    return max_ticks, cur


@numba.njit(cache=True, nogil=True)
def add_toggles_and_noise(lta, before, after, lam, noise):
    """``lta = (lta + |f(after) - f(before)|) + lam * noise`` per cell, in place: the float
    operations of ``reference_step``'s Eq. 5 with state noise, in the same order."""
    h, w = lta.shape
    for r in range(h):
        for c in range(w):
            k = c >> 6
            b = np.uint64(c & 63)
            t = ((before[r, k] ^ after[r, k]) >> b) & np.uint64(1)
            lta[r, c] = (lta[r, c] + (1.0 if t else 0.0)) + lam[r, c] * noise[r, c]


@numba.njit(cache=True, nogil=True)
def _lta(t0, missed, tick):
    h, w = t0.shape
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if t0[r, c] > 0:
                out[r, c] = tick - t0[r, c] + 1 - missed[r, c]
    return out


@numba.njit(cache=True, nogil=True)
def _sta(act, prev, w, goal_r, goal_c, y, masks):
    # x = y [goal] + (coupled neighbours active last tick) on active cells, 0 elsewhere
    h = act.shape[0]
    a = unpack_bits(act, w)
    p = unpack_bits(prev, w)
    out = np.zeros((h, w))
    for r in range(h):
        for c in range(w):
            if not a[r, c]:
                continue
            s = 0.0
            k = 0
            for dr in range(-1, 2):
                for dc in range(-1, 2):
                    if dr == 0 and dc == 0:
                        continue
                    if masks[k, r, c] and p[r + dr, c + dc]:
                        s += 1.0
                    k += 1
            out[r, c] = (y if (r == goal_r and c == goal_c) else 0.0) + s
    return out


class BinaryState:
    """Packed field state for :class:`NeuralField` (see the module docstring)."""

    def __init__(self, free, goal, disturbance, masks, corner_cutting):
        h, w = free.shape
        self.w = w
        self.goal = goal
        self.y = float(disturbance)
        self.masks = masks  # callable: the (8, H, W) coupling masks, computed on demand
        self.free_b = pack_bits(free)
        nw = self.free_b.shape[1]
        self.bufs = np.zeros((2, h, nw), dtype=np.uint64)
        self.cur = 0
        self.ever = np.zeros((h, nw), dtype=np.uint64)
        self.t0 = np.zeros((h, w), dtype=np.int32)
        self.missed = np.zeros((h, w), dtype=np.int32)
        if corner_cutting:
            self.diag = np.zeros((4, 1, 1), dtype=np.uint64)  # unused
        else:
            m = masks()
            self.diag = np.stack([pack_bits(m[i]) for i in _DIAGONALS])
        self.corner_cutting = bool(corner_cutting)
        self.goal_k = goal[1] >> 6
        self.goal_bit = np.uint64(1) << np.uint64(goal[1] & 63)
        self.tick = 0

    def run_until(self, r, c, max_ticks):
        done, self.cur = _run(
            self.bufs,
            self.cur,
            self.free_b,
            self.goal[0],
            self.goal_k,
            self.goal_bit,
            self.diag,
            self.corner_cutting,
            self.ever,
            self.t0,
            self.missed,
            self.tick,
            self.w,
            max_ticks,
            r,
            c,
        )
        self.tick += done
        return done

    def step_with_lta_noise(self, lta, lam, noise):
        """One tick, then Eq. 5 with state noise on the float ``lta`` (in place)."""
        before = self.cur
        self.run_until(-1, 0, 1)
        add_toggles_and_noise(lta, self.bufs[before], self.bufs[self.cur], lam, noise)

    def step(self):
        self.run_until(-1, 0, 1)

    def is_active(self, r, c):
        return bool((self.bufs[self.cur][r, c >> 6] >> np.uint64(c & 63)) & np.uint64(1))

    def active(self):
        return unpack_bits(self.bufs[self.cur], self.w)

    def reached(self):
        return unpack_bits(self.ever, self.w)

    def lta(self, tick):
        return _lta(self.t0, self.missed, tick)

    def sta(self):
        return _sta(
            self.bufs[self.cur],
            self.bufs[1 - self.cur],
            self.w,
            self.goal[0],
            self.goal[1],
            self.y,
            self.masks(),
        )
