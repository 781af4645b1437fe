"""The thin layer between JSON parameters and ``core``: defaults, merging, plan kwargs."""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
from neurofield.server import wire

from neurofield import core

DEFAULT_NOISE: dict[str, Any] = {
    "selection_bits": None,
    "lta_bits": None,
    "lta_model": "state",
    "sta_bits": None,
    "seed": None,
}
DEFAULT_PARAMS: dict[str, Any] = {
    "metric": "chebyshev",
    "corner_cutting": True,
    "inhibition": 18.0,
    "disturbance": 1.0,
    "engine": "auto",
    "selection": "argmax",
    "noise": DEFAULT_NOISE,
    "replan": False,
    "max_replans": 10,
    "goal_tolerance": None,
    "nearest_reachable": False,
}


def merge_params(base: dict | None, patch: dict | None) -> dict:
    """``base`` (defaults when None) with the keys of ``patch`` replaced (noise merged)."""
    out = copy.deepcopy(base if base is not None else DEFAULT_PARAMS)
    for key, value in (patch or {}).items():
        if key not in DEFAULT_PARAMS:
            raise ValueError(f"params.{key}: unknown parameter")
        if key == "noise":
            for nkey, nvalue in (value or {}).items():
                if nkey not in DEFAULT_NOISE:
                    raise ValueError(f"params.noise.{nkey}: unknown parameter")
                out["noise"][nkey] = nvalue
        else:
            out[key] = copy.deepcopy(value)
    return out


def ndim_defaults(params: dict | None, ndim: int, *, old: dict | None = None) -> dict:
    """``params`` with the defaults that depend on the grid's ndim filled in: an
    ``inhibition`` not given is ``core.default_inhibition(ndim)`` (18 in 2-D, 54 in 3-D:
    above the period-2 bound 3^N - 1 + 2y). With ``old`` (the params before a change of
    grid) an inhibition left at the old grid's default follows the new grid."""
    out = dict(params or {})
    if "inhibition" in out:
        return out
    base = DEFAULT_PARAMS["inhibition"] if old is None else old["inhibition"]
    if base in {float(core.default_inhibition(n)) for n in range(1, 17)}:
        out["inhibition"] = float(core.default_inhibition(ndim))
    return out


def core_metric(metric):
    """A metric for ``core``: a preset name, or ``{"kernel": 3x3}`` with None = forbidden."""
    if isinstance(metric, dict):
        if set(metric) != {"kernel"}:
            raise ValueError('metric: expected a preset name or {"kernel": [[...] x3] x3}')
        try:
            kernel = np.array(
                [[math.inf if v is None else float(v) for v in row] for row in metric["kernel"]],
                dtype=float,
            )
        except (TypeError, ValueError):
            raise ValueError(
                "metric.kernel: must be 3 rows of 3 numbers (null = forbidden)"
            ) from None
        return kernel
    return metric


def check_params(params: dict, *, ndim: int = 2) -> None:
    """ValueError naming the parameter when ``core`` would reject it on an ``ndim`` grid."""
    try:
        core.metric_kernel(core_metric(params["metric"]), ndim=ndim)
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if msg.startswith("metric") else f"metric: {msg}") from None


def plan_kwargs(params: dict) -> dict:
    """Keyword arguments of ``core.plan`` from JSON parameters."""
    noise = params["noise"]
    return {
        "metric": core_metric(params["metric"]),
        "corner_cutting": bool(params["corner_cutting"]),
        "engine": params["engine"],
        "selection": params["selection"],
        "selection_noise_bits": noise["selection_bits"],
        "lta_noise_bits": noise["lta_bits"],
        "lta_noise_model": noise["lta_model"],
        "sta_noise_bits": noise["sta_bits"],
        "seed": noise["seed"],
        "replan": bool(params["replan"]),
        "max_replans": int(params["max_replans"]),
        "inhibition": float(params["inhibition"]),
        "disturbance": float(params["disturbance"]),
        "goal_tolerance": (
            None if params["goal_tolerance"] is None else float(params["goal_tolerance"])
        ),
        "nearest_reachable": bool(params["nearest_reachable"]),
    }


def field_kwargs(params: dict) -> dict:
    """Keyword arguments of ``core.NeuralField`` from JSON parameters."""
    noise = params["noise"]
    return {
        "inhibition": float(params["inhibition"]),
        "disturbance": float(params["disturbance"]),
        "sta_noise_bits": noise["sta_bits"],
        "lta_noise_bits": noise["lta_bits"],
        "lta_noise_model": noise["lta_model"],
        "corner_cutting": bool(params["corner_cutting"]),
        "seed": noise["seed"],
    }


def _finite(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, list):
        return [_finite(v) for v in value]
    if isinstance(value, tuple):
        return [_finite(v) for v in value]
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return _finite(value.item())
    return value


def engine_reason(params: dict, used: str) -> str:
    """Why ``used`` produced the LTA: the request asked for it, or what ``auto`` saw."""
    asked = params["engine"]
    if asked != "auto":
        return f"engine {asked!r} was asked for"
    noise = params["noise"]
    # every LTA noise model but "readout" enters the field's state at each tick
    state_lta = noise["lta_bits"] is not None and noise["lta_model"] != "readout"
    if used == "field":
        causes = (("STA noise", noise["sta_bits"] is not None), ("state LTA noise", state_lta))
        why = [name for name, on in causes if on]
        return (
            f"auto chose the field: {' and '.join(why) or 'noise'} acts inside the field's "
            "dynamics (Eq. 4-5), so only the field itself gives its LTA"
        )
    if used == "astar":
        return (
            "auto chose astar: no LTA was asked for (include_lta false) and no noise or "
            "MAXNET needs one, so A* from the start finds an optimal path touching far "
            "fewer cells than a whole distance field"
        )
    if params["metric"] == "chebyshev":
        return (
            "auto chose exact: without STA noise or state LTA noise the field's LTA is "
            "max(0, n - hops) exactly, so a BFS gives the same LTA, ticks and path, faster "
            "(no wave needs to run)"
        )
    return (
        "auto chose exact: without STA noise or state LTA noise Dijkstra gives the "
        "optimal path under this metric (lta = -cost), faster than iterating a network"
    )


def result_json(
    result, params: dict, *, include_lta: bool = False, lta_encoding: str = "json"
) -> dict:
    """The JSON body of a plan result with its ``engine_reason`` (non-finite floats -> null).

    ``lta_encoding="base64"`` sends the LTA as ``GET /lta?encoding=base64`` does: the
    base64 of little-endian float32 in C order (``"lta_encoding": "base64"``,
    ``"lta_dtype": "<f4"``; unreachable cells keep their ``-inf``), for big or N-D grids.
    """
    packed = include_lta and lta_encoding == "base64" and result.lta is not None
    data = result.to_dict(include_lta=include_lta and not packed)
    data["engine_reason"] = engine_reason(params, result.engine)
    if packed:
        data["lta"] = wire.lta_base64(result.lta)
        data["lta_encoding"] = "base64"
        data["lta_dtype"] = "<f4"
    elif not include_lta:
        data.pop("lta", None)
    # to_dict gives plain ints for cells and None for non-finite LTA values; only the
    # top-level floats (cost) can still be inf, which JSON cannot carry
    return {k: _finite(v) if isinstance(v, float | np.generic) else v for k, v in data.items()}
