"""analog: the paper's planner on a physical circuit (``core.analog.AnalogField``).

Noise and register bits are *full-scale* bits, what a circuit's dynamic range means: the
STA register spans ``[0, 8 + 2y]`` (10 coupling currents; the ideal field's largest ``x``
is ``8 + y``), so noise of ``B`` full-scale bits has amplitude ``10 * 2**-B`` currents
(``B - log2 10`` bits in the paper's units); a ``b``-bit LTA register is a saturating
toggle counter (one level per toggle, ``2**b - 1`` at most).
"""

from __future__ import annotations

import math

import numpy as np
from neurofield.core.analog import AnalogField, climb
from neurofield.experiments._tasks import paper_map

STA_FULL_SCALE = 10.0  # 3**2 - 1 + 2y with y = 1
_MOVES = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]


def unit_noise_bits(full_scale_bits: float | None) -> float | None:
    """Noise bits in coupling-current units for ``full_scale_bits`` of the STA range.

    >>> round(unit_noise_bits(8.0), 3)
    4.678
    """
    if full_scale_bits is None:
        return None
    return float(full_scale_bits) - math.log2(STA_FULL_SCALE)


def lta_points_home(lta: np.ndarray, free: np.ndarray, dist: np.ndarray, start) -> float:
    """Fraction of the cells the robot may cross whose best neighbour is one hop closer.

    The cells are the free, non-goal ones no farther from the goal than the robot; a cell
    is right when its largest neighbouring LTA among the one-hop-closer cells is strictly
    above its own and every other neighbour's (so Eq. 7 steps toward the goal from it).
    """
    h, w = free.shape
    pad_l = np.pad(lta, 1, constant_values=-np.inf)
    pad_d = np.pad(np.where(np.isfinite(dist), dist, -9.0), 1, constant_values=-9.0)
    pad_f = np.pad(free, 1, constant_values=False)
    closer = np.full(free.shape, -np.inf)
    other = lta.astype(float).copy()
    for dr, dc in _MOVES:
        nb_l = pad_l[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        nb_d = pad_d[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        nb_f = pad_f[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        is_closer = nb_f & (nb_d == dist - 1)
        closer = np.where(is_closer, np.maximum(closer, nb_l), closer)
        other = np.where(nb_f & ~is_closer, np.maximum(other, nb_l), other)
    cells = free & np.isfinite(dist) & (dist > 0) & (dist <= dist[start])
    return float((closer > other)[cells].mean())


def analog_runs(params: dict) -> list[dict]:
    """Task: one paper map, one (A, leak, register bits), every spread x noise x seed.

    The device (mismatch draw) and the noise stream depend only on (map, seed index), so
    every setting sees the same random numbers, scaled (common random numbers).
    """
    free, start, goal, dist = paper_map(params["map_seed"])
    rho = float(dist[start])
    limit = int(2 * rho) + 20
    sta_bits, lta_bits = params["sta_bits"], params["lta_bits"]
    out = []
    for spread in params["spreads"]:
        for noise in params["noise_bits"]:
            for device_seed, noise_seed in params["run_seeds"]:
                field = AnalogField(
                    free,
                    goal,
                    inhibition=params["inhibition"],
                    threshold=params["threshold"],
                    noise_bits=unit_noise_bits(noise),
                    spread=spread,
                    leak=params["leak"],
                    sta_bits=sta_bits,
                    lta_bits=lta_bits,
                    sta_full_scale=STA_FULL_SCALE,
                    seed=noise_seed,
                    mismatch_seed=device_seed,
                )
                fired = field.run_until_active(start, max_ticks=limit)
                first = field.first_active
                early = (first >= 0) & ~(first >= np.where(np.isfinite(dist), dist, np.inf) + 1)
                lta = field.lta
                path, reached = climb(lta, free, goal, start)
                out.append(
                    {
                        "spread": spread,
                        "noise_bits": noise,
                        "fired": bool(fired),
                        "ticks_ratio": field.tick / (rho + 1),
                        "spontaneous": int((early & free).sum()),
                        "lta_right_fraction": lta_points_home(lta, free, dist, start),
                        "reached": bool(reached),
                        "optimal": bool(reached and len(path) - 1 == rho),
                    }
                )
    return out
