"""noise_scaling: how many bits an LTA-noise model needs as the run gets longer.

A run of ``n`` ticks (until the robot's neuron fires) on a square map with random
obstacles gives, with unit noise (``lta_noise_bits=0``), ``w = clean + U`` where
``clean = max(0, n - rho)`` and ``U`` is the noise the model put on each neuron. Noise of
``2**-bits`` scales ``U`` (the generator draws ``low + (high - low) * u``), so one run tells
for every bits at once where the LTA has spurious maxima: a reached cell ``i`` is one at
amplitude ``a`` iff ``clean_i - clean_j + a (U_i - U_j) >= 0`` for every coupled
neighbour ``j``, an interval of ``a``. The run's critical bits ``b*`` is ``-log2`` of the
smallest amplitude with a spurious maximum: above ``b*`` bits the run has none.
"""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np
from neurofield.core._constants import STATE_LTA_NOISE_MODELS

from neurofield import core

MODELS = ("state", "state_positive", "readout")
MODEL_KEY = {"state": 0, "state_positive": 1, "readout": 2}  # stable seed keys
DENSITY = 0.2  # obstacle probability of the square maps
_MOVES = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def _shift(a: np.ndarray, dr: int, dc: int, fill) -> np.ndarray:
    """``out[i, j] = a[i + dr, j + dc]`` (``fill`` off the grid)."""
    h, w = a.shape
    out = np.full_like(a, fill)
    r0, r1 = max(0, -dr), min(h, h - dr)
    c0, c1 = max(0, -dc), min(w, w - dc)
    out[r0:r1, c0:c1] = a[r0 + dr : r1 + dr, c0 + dc : c1 + dc]
    return out


@lru_cache(maxsize=32)
def square_map(side: int, map_seed: int):
    """``(free, start, goal, dist)``: a ``side`` x ``side`` map, 20 % random obstacles.

    Goal top-left, robot bottom-right, connected (the first connected draw of the
    seed's stream); ``dist`` is the hop distance to the goal (``inf`` unreachable).
    """
    rng = np.random.default_rng(map_seed)
    goal, start = (0, 0), (side - 1, side - 1)
    while True:
        free = core.random_map((side, side), DENSITY, seed=rng, keep_free=[start, goal])
        dist = core.exact_distance(free, goal, metric="chebyshev")
        if np.isfinite(dist[start]):
            free.setflags(write=False)
            dist.setflags(write=False)
            return free, start, goal, dist


_MOVE_ARRAY = np.array(_MOVES, dtype=np.int64)


@numba.njit(cache=True, nogil=True)
def _intervals(unit, clean, free, candidate):  # pragma: no cover - compiled
    """:func:`spurious_intervals_reference`, cell by cell, in the same float operations."""
    h, w = free.shape
    lo = np.zeros((h, w))
    hi = np.full((h, w), np.inf)
    for k in range(8):
        dr, dc = _MOVE_ARRAY[k, 0], _MOVE_ARRAY[k, 1]
        for i in range(h):
            for j in range(w):
                ni, nj = i + dr, j + dc
                inside = 0 <= ni < h and 0 <= nj < w
                if not (free[i, j] and inside and free[ni, nj]):
                    continue
                d = clean[i, j] - clean[ni, nj]
                e = unit[i, j] - unit[ni, nj]
                need_lo = -d / e if (e > 0 and d < 0) else 0.0
                cap = (d / -e if d >= 0 else -np.inf) if e < 0 else np.inf
                if e == 0 and d < 0:
                    cap = -np.inf
                a, b = lo[i, j], need_lo  # np.maximum / np.minimum (NaN wins)
                lo[i, j] = a if (a >= b or np.isnan(a)) else b
                a, b = hi[i, j], cap
                hi[i, j] = a if (a <= b or np.isnan(a)) else b
    out_lo = np.full((h, w), np.inf)
    out_hi = np.full((h, w), -np.inf)
    for i in range(h):
        for j in range(w):
            if candidate[i, j] and lo[i, j] <= hi[i, j] and hi[i, j] > 0:
                out_lo[i, j] = lo[i, j]
                out_hi[i, j] = hi[i, j]
    return out_lo, out_hi


def spurious_intervals(unit: np.ndarray, clean: np.ndarray, free, goal, reached):
    """:func:`spurious_intervals_reference`, compiled (the same arrays, float for float)."""
    candidate = np.asarray(free & reached)
    candidate[goal] = False
    return _intervals(
        np.ascontiguousarray(unit, dtype=np.float64),
        np.ascontiguousarray(clean, dtype=np.float64),
        np.ascontiguousarray(free, dtype=np.bool_),
        candidate,
    )


def spurious_intervals_reference(unit: np.ndarray, clean: np.ndarray, free, goal, reached):
    """Per cell, the amplitudes ``[lo, hi]`` at which it is a spurious maximum.

    ``unit`` is the noise at amplitude 1, ``clean`` the noise-free LTA; cells that can
    never be one get ``lo = inf``. Neighbours are the coupled ones of
    ``core.count_spurious_maxima`` (free, in the grid, corner cutting allowed).
    """
    lo = np.zeros(free.shape)
    hi = np.full(free.shape, np.inf)
    for dr, dc in _MOVES:
        coupled = free & _shift(free, dr, dc, False)
        d = clean - _shift(clean, dr, dc, 0.0)
        e = unit - _shift(unit, dr, dc, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            need_lo = np.where((e > 0) & (d < 0), -d / e, 0.0)  # a >= -d/e
            cap = np.where(e < 0, np.where(d >= 0, d / -e, -np.inf), np.inf)  # a <= d/-e
        cap = np.where((e == 0) & (d < 0), -np.inf, cap)
        lo = np.where(coupled, np.maximum(lo, need_lo), lo)
        hi = np.where(coupled, np.minimum(hi, cap), hi)
    candidate = free & reached
    candidate[goal] = False
    ok = candidate & (lo <= hi) & (hi > 0)
    return np.where(ok, lo, np.inf), np.where(ok, hi, -np.inf)


def critical_bits(lo: np.ndarray) -> float:
    """``b*``: above it no spurious maximum (``-inf`` if no amplitude makes one)."""
    a = float(lo.min())
    if not np.isfinite(a):
        return float("-inf")
    return float("inf") if a == 0 else float(-np.log2(a))


def spurious_count(lo: np.ndarray, hi: np.ndarray, bits: float) -> int:
    """Spurious maxima at ``bits`` (what ``core.count_spurious_maxima`` would count)."""
    a = 2.0 ** (-bits)
    return int(((lo <= a) & (a <= hi)).sum())


@numba.njit(cache=True, nogil=True)
def _accumulate(lta, u, low, span, dist, lam, tick):  # pragma: no cover - compiled
    """Eq. 5 with state noise for the ticks ``tick + 1 ...`` of the draws ``u``: per
    cell ``(w + toggle) + lam * (low + span * u)``, the operations of
    ``core._field_binary.add_toggles_and_noise`` on numpy's ``uniform(low, low + span)``."""
    for t in range(u.shape[0]):
        n = tick + t + 1  # after tick n every neuron with rho < n toggles
        for i in range(lta.size):
            toggle = 1.0 if dist[i] < n else 0.0
            lta[i] = (lta[i] + toggle) + lam[i] * (low + span * u[t, i])


_CHUNK = 16  # ticks of noise drawn at once (one draw of _CHUNK grids: the same stream)


def unit_noise_run(free, start, goal, dist, model: str, seed: int):
    """One run's ``(ticks, unit noise, clean LTA, reached)``, the numbers of
    :func:`unit_noise_run_reference` (``core.plan``) without the field.

    A per-tick model's noise does not touch the wave, so the run lasts ``dist[start] + 1``
    ticks and the LTA is the toggles plus the noise the field would draw: ``n`` grids of
    ``uniform(low, high)`` from ``default_rng(seed)``, drawn here as ``low + span * u`` of
    the same stream (numpy computes them so). Readout noise goes through ``core.plan``.
    """
    if model not in STATE_LTA_NOISE_MODELS:
        return unit_noise_run_reference(free, start, goal, dist, model, seed)
    n = int(dist[start]) + 1
    low, span = (0.0, 1.0) if model == "state_positive" else (-1.0, 2.0)
    rng = np.random.default_rng(seed)
    size = free.size
    lta = np.zeros(size)
    flat_dist = np.where(np.isfinite(dist), dist, np.inf).ravel()
    lam = free.astype(np.float64).ravel()
    u = np.empty((_CHUNK, size))
    for tick in range(0, n, _CHUNK):
        k = min(_CHUNK, n - tick)
        rng.random(out=u[:k])
        _accumulate(lta, u[:k], low, span, flat_dist, lam, tick)
    lta = lta.reshape(free.shape)
    reached = np.isfinite(dist) & (dist < n)
    clean = np.where(reached, n - np.where(reached, dist, 0.0), 0.0)
    unit = np.where(free, lta - clean, 0.0)
    return n, unit, clean, reached


def unit_noise_run_reference(free, start, goal, dist, model: str, seed: int):
    """One run's ``(ticks, unit noise, clean LTA, reached)`` through ``core.plan``."""
    r = core.plan(free, start, goal, lta_noise_bits=0.0, lta_noise_model=model, seed=seed)
    n = int(r.ticks)
    reached = np.isfinite(dist) & (dist < n)
    clean = np.where(reached, n - np.where(reached, dist, 0.0), 0.0)
    unit = np.where(free, r.lta - clean, 0.0)
    return n, unit, clean, reached


def scaling_runs(params: dict) -> list[dict]:
    """Task: the critical bits of each noise seed on one square map, one model."""
    free, start, goal, dist = square_map(params["side"], params["map_seed"])
    out = []
    for seed in params["run_seeds"]:
        n, unit, clean, reached = unit_noise_run(free, start, goal, dist, params["model"], seed)
        lo, hi = spurious_intervals(unit, clean, free, goal, reached)
        out.append(
            {
                "map": params["map"],
                "ticks": n,
                "cells": int(reached.sum()),
                "critical_bits": critical_bits(lo),
                "spurious_at_3": spurious_count(lo, hi, 3.0),
            }
        )
    return out
