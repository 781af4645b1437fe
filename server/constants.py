"""The bounds and defaults the REST schemas state, defined once (a leaf of the server: it
imports nothing of it, only core and the experiments' list of figures).

``server.schemas`` writes them into the OpenAPI document; the modules that enforce them
(``grids``, ``library``, ``planning``, ``sessions``) import them from here. The choice lists
are core's and the experiments' own; the parameters' defaults are ``core.PlanOptions``'s,
in the wire's names.
"""

from __future__ import annotations

from typing import Any

from neurofield.experiments import FIGURES

from neurofield import core

ENGINES = core.ENGINES
LTA_NOISE_MODELS = core.LTA_NOISE_MODELS
METRIC_PRESETS = core.METRIC_PRESETS
SELECTIONS = core.SELECTIONS

__all__ = [
    "DEFAULT_MAX_STEP_TICKS",
    "DEFAULT_NOISE",
    "DEFAULT_PARAMS",
    "ENGINES",
    "FIGURES",
    "LTA_NOISE_MODELS",
    "MAX_NDIM",
    "METRIC_PRESETS",
    "NAME_PATTERN",
    "NOISE_FIELDS",
    "PARAM_FIELDS",
    "SELECTIONS",
    "WIRE_NAMES",
]

#: Most axes any grid or cell may have (the schema's bound on ``max_ndim`` and cells).
MAX_NDIM = 16

#: A library map's name.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"

#: Most ticks one step or run request may ask for (``NEUROFIELD_MAX_STEP_TICKS`` may lower it).
DEFAULT_MAX_STEP_TICKS = 100_000

# -- the wire's names of ``core.PlanOptions`` and its defaults: a session's and a plan's
# parameters when a request leaves them out
#: The wire's noise object: its key -> the ``core.PlanOptions`` field it sets.
NOISE_FIELDS: dict[str, str] = {
    "selection_bits": "selection_noise_bits",
    "lta_bits": "lta_noise_bits",
    "lta_model": "lta_noise_model",
    "sta_bits": "sta_noise_bits",
    "seed": "seed",
}
#: The wire's parameters besides ``noise``: each sets the ``core.PlanOptions`` field of its name.
PARAM_FIELDS = (
    "metric",
    "corner_cutting",
    "inhibition",
    "disturbance",
    "engine",
    "selection",
    "replan",
    "max_replans",
    "goal_tolerance",
    "nearest_reachable",
)
#: The wire's name of each core field that has another one there (errors name those).
WIRE_NAMES = {field: f"noise.{key}" for key, field in NOISE_FIELDS.items()}

_CORE = core.PlanOptions()  # the defaults, as core defines them
DEFAULT_NOISE: dict[str, Any] = {key: getattr(_CORE, field) for key, field in NOISE_FIELDS.items()}
DEFAULT_PARAMS: dict[str, Any] = {}
for _name in PARAM_FIELDS:  # in the wire's order, noise after selection
    DEFAULT_PARAMS[_name] = getattr(_CORE, _name)
    if _name == "selection":
        DEFAULT_PARAMS["noise"] = DEFAULT_NOISE
DEFAULT_PARAMS["inhibition"] = core.default_inhibition(2)  # core's None, on a 2-D grid
