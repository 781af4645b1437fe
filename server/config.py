"""What ``GET /api/config`` serves: limits, core's lists, the defaults and the UI's ranges.

The page and the 3-D scene read every list, default and slider range from here (the scene
imports :func:`public_config` in-process), so each fact is defined once: the lists in
``core``, the defaults in ``server.planning``, the limits in ``server.settings``.
"""

from __future__ import annotations

import copy
import math

from neurofield.server import __version__, wire
from neurofield.server.constants import DEFAULT_PARAMS, NAME_PATTERN
from neurofield.server.library import BUILTIN_MAPS
from neurofield.server.planning import inhibition_bound_json, inhibition_range
from neurofield.server.sessions import ARM_LINKS as ARM_SESSION_LINKS
from neurofield.server.settings import Settings

from neurofield import core

#: Slider ranges of the page and the scene. ``initial`` is where a noise slider starts
#: when the user switches that noise on (noise itself is off, null, by default).
RANGES: dict[str, dict[str, float]] = {
    "selection_bits": {"min": -4, "max": 8, "step": 0.5, "initial": 2},
    "lta_bits": {"min": 0, "max": 8, "step": 0.5, "initial": 4},
    "sta_bits": {"min": -4, "max": 8, "step": 0.5, "initial": 4},
    "inhibition": {"min": 1, "max": 40, "step": 0.5},
    "disturbance": {"min": 0.05, "max": 1, "step": 0.05},
    "fps": {"min": wire.MIN_FPS, "max": wire.MAX_FPS},
}
SESSION_NDIM = 2  # the page paints 2-D sheets; 3-D sessions: ``inhibition_by_ndim``


def preset_kernels() -> dict[str, list[list[float | None]]]:
    """Each metric preset's 3 x 3 move costs (``core.metric_kernel``) as the page's kernel
    editor shows them: ``None`` for a forbidden move and for the unused centre."""
    out = {}
    for name in core.METRIC_PRESETS:
        kernel = core.metric_kernel(name)
        out[name] = [
            [
                None if (r, c) == (1, 1) or not math.isfinite(kernel[r, c]) else float(kernel[r, c])
                for c in range(3)
            ]
            for r in range(3)
        ]
    return out


def public_config(settings: Settings, *, viser_port: int | None) -> dict:
    """The body of ``GET /api/config`` (contract C1)."""
    disturbance = DEFAULT_PARAMS["disturbance"]
    return {
        "version": __version__,
        "viser_port": viser_port,
        "limits": {
            "max_cells": settings.max_cells,
            "max_sessions": settings.max_sessions,
            "max_body_bytes": settings.max_body_bytes,
            "max_step_ticks": settings.max_step_ticks,
            "max_side": wire.MAX_SIDE,
            "max_ndim": settings.max_ndim,
            "arm_max_links": settings.arm_max_links,
            "arm_session_links": ARM_SESSION_LINKS,
            "arm_max_resolution": settings.arm_max_resolution,
            "arm_max_cells": settings.arm_max_cells,
            "arm_max_obstacles": settings.arm_max_obstacles,
        },
        "metrics": list(core.METRIC_PRESETS),
        "kernels": preset_kernels(),
        "engines": list(core.ENGINES),
        "selections": list(core.SELECTIONS),
        "lta_noise_models": list(core.LTA_NOISE_MODELS),
        "defaults": copy.deepcopy(DEFAULT_PARAMS),
        "ranges": copy.deepcopy(RANGES),
        "inhibition_bound": inhibition_bound_json(SESSION_NDIM, disturbance),
        # per grid dimension (sessions: wire.FRAME_NDIMS): the bound, default and slider
        "inhibition_by_ndim": {
            str(n): {
                "bound": inhibition_bound_json(n, disturbance)["value"],
                "default": float(core.default_inhibition(n)),
                "range": inhibition_range(n),
            }
            for n in wire.FRAME_NDIMS
        },
        "map_name_pattern": NAME_PATTERN,
        "builtin_maps": sorted(BUILTIN_MAPS),
    }
