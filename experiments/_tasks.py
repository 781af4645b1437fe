"""The units of work of each sweep: module-level functions of a dict of plain values.

They run on Dask workers, so they take and return only numbers, lists and dicts, and
build maps from seeds (cached per worker) instead of shipping arrays.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from neurofield.experiments._config import SWEEP
from neurofield.experiments._sweep import task_seed

from neurofield import core


def map_seed(seed: int, m: int) -> int:
    """Seed of the m-th paper-style map; map 0 is ``core.paper_setup(seed=seed)`` itself."""
    return int(seed) if m == 0 else task_seed(seed, SWEEP["maps"], m)


@lru_cache(maxsize=64)
def paper_map(map_seed: int):
    """``(free, start, goal, dist)`` of ``core.paper_setup(seed=map_seed)``, read-only.

    ``dist`` is the chebyshev (hop) distance to the goal, ``inf`` where unreachable.
    """
    free, start, goal = core.paper_setup(seed=map_seed)
    dist = core.exact_distance(free, goal, metric="chebyshev")
    free.setflags(write=False)
    dist.setflags(write=False)
    return free, tuple(int(v) for v in start), tuple(int(v) for v in goal), dist


def moves_of(path: np.ndarray) -> int:
    """Number of cell changes along a path (waiting in place is not a move)."""
    path = np.asarray(path)
    if len(path) < 2:
        return 0
    return int(np.any(path[1:] != path[:-1], axis=1).sum())


def selection_noise_runs(params: dict) -> list[dict]:
    """Fig 3: walk the noise-free LTA with selection noise of ``bits`` bits."""
    free, start, goal, dist = paper_map(params["map_seed"])
    optimal = float(dist[start])
    clean = np.asarray(core.plan(free, start, goal).path)
    out = []
    for seed in params["run_seeds"]:
        r = core.plan(
            free,
            start,
            goal,
            selection_noise_bits=params["bits"],
            seed=seed,
            max_steps=int(params["max_steps_factor"] * optimal),
        )
        path = np.asarray(r.path)  # waits are not in the path
        row = {
            "reached": bool(r.reached),
            "cost": float(r.cost),
            "optimal": optimal,
            "path_changed": path.shape != clean.shape or bool(np.any(path != clean)),
        }
        if params.get("keep_path") and not out:
            row["path"] = path.tolist()
        out.append(row)
    return out


def lta_noise_runs(params: dict) -> list[dict]:
    """Fig 4: spurious maxima, early stops and replanning under LTA noise.

    A run that stops early is followed by a second trial from the stop (seed
    ``replan_seed``) and, for a paired comparison, by a fresh first trial from the start
    with the same seed: the two differ only in where the robot starts.
    """
    free, start, goal, dist = paper_map(params["map_seed"])
    to_go_start = float(dist[start])
    noise = {"lta_noise_bits": params["bits"], "lta_noise_model": params["model"]}
    out = []
    for seed, replan_seed in params["run_seeds"]:
        r = core.plan(free, start, goal, seed=seed, **noise)
        # The wave is noise-free (LTA noise does not touch the STA), so it reached exactly
        # the cells closer than the ticks it ran; noise makes every free w nonzero.
        reached = np.isfinite(dist) & (dist < r.ticks)
        spurious = core.count_spurious_maxima(r.lta, free, goal, reached=reached)
        row = {
            "map": params["map"],
            "ticks": int(r.ticks),
            "spurious": int(spurious),
            "reached": bool(r.reached),
            "early_stop": not r.reached,
            "to_go": 0.0,
            "second_trial_success": None,
            "fresh_trial_success": None,
            "replan_success": bool(r.reached),
            "replans": 0,
        }
        if not r.reached:
            stop = tuple(int(v) for v in r.stop)
            row["to_go"] = float(dist[stop]) / to_go_start
            again = core.plan(
                free,
                stop,
                goal,
                seed=replan_seed,
                replan=True,
                max_replans=params["max_replans"] - 1,
                **noise,
            )
            fresh = core.plan(free, start, goal, seed=replan_seed, **noise)
            row["second_trial_success"] = bool(again.reached and not again.early_stops)
            row["fresh_trial_success"] = bool(fresh.reached)
            row["replan_success"] = bool(again.reached)
            row["replans"] = 1 + int(again.replans)
        out.append(row)
    return out


def inhibition_run(params: dict) -> dict:
    """Beyond the paper: does the LTA still equal ``max(0, n - rho)`` with inhibition A?"""
    free, _, goal, dist = paper_map(params["map_seed"])
    reach = np.isfinite(dist) & free
    n = int(dist[reach].max()) + 3  # every reachable cell has fired by then
    field = core.NeuralField(free, goal, inhibition=params["inhibition"])
    sta_wrong_ticks = 0
    for _ in range(n):
        field.step()
        t = field.tick
        expected = reach & (dist < t) & ((t - 1 - np.where(reach, dist, 0)) % 2 == 0)
        if np.any(field.active[free] != expected[free]):
            sta_wrong_ticks += 1
    expected_lta = np.where(reach, np.maximum(0.0, n - np.where(reach, dist, 0)), 0.0)
    err = np.abs(np.asarray(field.lta, dtype=float) - expected_lta)[free]
    return {
        "wrong_cells": int((err > 0).sum()),
        "cells": int(free.sum()),
        "mean_abs_error": float(err.mean()),
        "max_abs_error": float(err.max()),
        "sta_wrong_ticks": sta_wrong_ticks,
        "ticks": n,
    }


def sta_noise_runs(params: dict) -> list[dict]:
    """Beyond the paper: the wave and the plan under STA circuit noise of ``bits`` bits."""
    free, start, goal, dist = paper_map(params["map_seed"])
    optimal = float(dist[start])
    reach = np.isfinite(dist) & free
    out = []
    for seed in params["run_seeds"]:
        field = core.NeuralField(free, goal, sta_noise_bits=params["bits"], seed=seed)
        limit = int(3 * optimal) + 10
        fired = field.run_until_active(start, max_ticks=limit)
        n = field.tick
        expected = np.where(reach, np.maximum(0.0, n - np.where(reach, dist, 0)), 0.0)
        wrong = np.abs(np.asarray(field.lta, dtype=float) - expected)[free] > 0
        r = core.plan(free, start, goal, engine="field", sta_noise_bits=params["bits"], seed=seed)
        out.append(
            {
                "fired": bool(fired),
                "ticks_ratio": float(n) / (optimal + 1.0),
                "lta_wrong_fraction": float(wrong.mean()),
                "reached": bool(r.reached),
                "moves_ratio": moves_of(np.asarray(r.path)) / optimal if r.reached else None,
            }
        )
    return out
