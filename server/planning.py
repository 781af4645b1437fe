"""The thin layer between JSON parameters and ``core``: the wire's names of
``core.PlanOptions``, its defaults, merging, decoding, and the plan result as JSON.

The defaults and every check are core's (``core.PlanOptions``); this module only renames
(``noise.selection_bits`` is ``selection_noise_bits``) and says the field as the wire does
when core refuses one.
"""

from __future__ import annotations

import contextlib
import copy
import math

import numpy as np
from neurofield.server import wire
from neurofield.server.constants import (
    DEFAULT_NOISE,
    DEFAULT_PARAMS,
    NOISE_FIELDS,
    PARAM_FIELDS,
    WIRE_NAMES,
)
from neurofield.server.errors import TooLarge, on_wire

from neurofield import core

INHIBITION_FORMULA = "A >= 3^N - 1 + 2y"
INHIBITION_STEP = 0.5
INHIBITION_MAX_2D = 40.0  # the page's and the scene's slider top in 2-D


def inhibition_range(ndim: int) -> dict:
    """The inhibition slider of an ``ndim`` grid: from 1 up to the 2-D top scaled as the
    default (``core.default_inhibition``: 18 in 2-D, 54 in 3-D), so the default and the
    period-2 bound (10, 28) sit inside it (40 in 2-D, 120 in 3-D)."""
    scale = core.default_inhibition(ndim) / core.default_inhibition(2)
    return {"min": 1.0, "max": INHIBITION_MAX_2D * max(1.0, scale), "step": INHIBITION_STEP}


def inhibition_bound_json(ndim: int, disturbance: float) -> dict:
    """The period-2 bound on A of an ``ndim`` grid for ``disturbance`` (JSON)."""
    return {
        "formula": INHIBITION_FORMULA,
        "ndim": int(ndim),
        "value": float(core.inhibition_bound(ndim, disturbance)),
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


def plan_options(params: dict, **extra) -> core.PlanOptions:
    """The ``core.PlanOptions`` of JSON parameters (the wire's names turned into core's),
    with ``extra`` fields (``periodic``, ``need_lta``); ValueError naming the wire's field."""
    noise = params["noise"]
    kwargs = {name: params[name] for name in PARAM_FIELDS}
    kwargs["metric"] = core_metric(params["metric"])
    kwargs.update({field: noise[key] for key, field in NOISE_FIELDS.items()})
    kwargs.update(extra)
    with wire_errors():
        return core.PlanOptions(**kwargs)


def check_params(params: dict, *, ndim: int = 2) -> None:
    """ValueError naming the parameter when ``core`` would reject it on an ``ndim`` grid."""
    options = plan_options(params)
    with wire_errors():
        core.metric_kernel(options.metric, ndim=ndim)


@contextlib.contextmanager
def wire_errors():
    """Core's ``OptionError`` as the wire names the field: ``"noise.sta_bits: ..."``."""
    try:
        yield
    except core.OptionError as exc:
        raise on_wire(exc, WIRE_NAMES) from None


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


def result_json(result, *, include_lta: bool = False, lta_encoding: str = "json") -> dict:
    """The JSON body of a plan result with its ``engine_reason`` (non-finite floats -> null).

    ``lta_encoding="base64"`` sends the LTA as ``GET /lta?encoding=base64`` does: the
    base64 of little-endian float32 in C order (``"lta_encoding": "base64"``,
    ``"lta_dtype": "<f4"``; unreachable cells keep their ``-inf``), for big or N-D grids.
    """
    packed = include_lta and lta_encoding == "base64" and result.lta is not None
    data = result.to_dict(include_lta=include_lta and not packed)
    data["engine_reason"] = result.engine_reason
    if packed:
        data["lta"] = wire.lta_base64(result.lta)
        data["lta_encoding"] = "base64"
        data["lta_dtype"] = "<f4"
    elif not include_lta:
        data.pop("lta", None)
    # to_dict gives plain ints for cells and None for non-finite LTA values; only the
    # top-level floats (cost) can still be inf, which JSON cannot carry
    return {k: _finite(v) if isinstance(v, float | np.generic) else v for k, v in data.items()}


def check_work(cells: int, starts: int, params: dict, settings, grid: str = "grid") -> int:
    """A plan's work, cells x starts x engine runs (1 + max_replans when replanning),
    within ``settings.max_plan_work`` (``TooLarge`` naming the biggest factor). Every
    planning route counts it so: ``/api/plan``, ``/api/plan/many``, a session's ``/path``
    and ``/api/arm/plan`` (an arm's cells are its C-space's: ``grid="resolution"``)."""
    runs = 1 + params["max_replans"] if params["replan"] else 1
    work = cells * starts * runs
    if work > settings.max_plan_work:
        field = "starts" if starts > 1 else "max_replans" if runs > 1 else grid
        raise TooLarge(
            f"{field}: {cells} cells x {starts} starts x {runs} engine runs (1 + max_replans) "
            f"= {work} is over the plan work limit of {settings.max_plan_work} "
            f"(NEUROFIELD_MAX_PLAN_WORK): fewer starts, fewer max_replans or a smaller {grid}"
        )
    return work
