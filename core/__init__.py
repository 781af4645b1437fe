"""neurofield's science: Lemmon's oscillatory neural field, its exact equivalents, metrics,
noise models and the robot's controller.

Grids are ``bool`` arrays of any ndim >= 1, ``True`` = free space; a cell is a tuple of
one int per axis.  2-D grids are indexed ``(row, col)`` with the lowest element (0, 0) at
the top-left.  Nothing here reads the environment, prints or plots.

Names load on first use (PEP 562): ``from neurofield.core import METRIC_PRESETS`` imports no numba.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

# public name -> private module holding it
_EXPORTS = {
    "ENGINES": "_constants",
    "LTA_NOISE_MODELS": "_constants",
    "METRIC_PRESETS": "_constants",
    "SELECTIONS": "_constants",
    "default_inhibition": "_constants",
    "inhibition_bound": "_constants",
    "MOVES": "_metrics",
    "metric_kernel": "_metrics",
    "moves": "_lattice",
    "check_periodic": "_lattice",
    "check_cell": "_validate",
    "check_free": "_validate",
    "check_goals": "_validate",
    "coupling_masks": "_coupling",
    "exact_distance": "_exact",
    "IncrementalDistance": "_repair",
    "NeuralField": "_field",
    "period_two_holds": "_field",
    "reference_step": "_field",
    "PlanResult": "_result",
    "PlanOptions": "_options",
    "OptionError": "_errors",
    "PathFinder": "_pathfinder",
    "plan": "_plan",
    "plan_on_field": "_field_plan",
    "plan_many": "_many",
    "cancel_when": "_cancel",
    "cancel_event": "_cancel",
    "PlanCancelled": "_cancel",
    "relaxation_fixpoint": "_relax",
    "count_spurious_maxima": "_spurious",
    "maxnet_winner": "_controller",
    "paper_setup": "_maps_gen",
    "random_map": "_maps_gen",
    "random_building": "_maps_gen",
    "far_apart_pair": "_maps_gen",
    "warm_up": "_warm",
    "SearchTrace": "_trace",
    "WaveTrace": "_trace",
    "search_trace": "_trace",
    "wave_trace": "_trace",
}

__all__ = [
    "ENGINES",
    "LTA_NOISE_MODELS",
    "METRIC_PRESETS",
    "MOVES",
    "SELECTIONS",
    "IncrementalDistance",
    "NeuralField",
    "OptionError",
    "PathFinder",
    "PlanCancelled",
    "PlanOptions",
    "PlanResult",
    "SearchTrace",
    "WaveTrace",
    "cancel_event",
    "cancel_when",
    "check_cell",
    "check_free",
    "check_goals",
    "check_periodic",
    "count_spurious_maxima",
    "coupling_masks",
    "default_inhibition",
    "exact_distance",
    "far_apart_pair",
    "inhibition_bound",
    "maxnet_winner",
    "metric_kernel",
    "moves",
    "paper_setup",
    "period_two_holds",
    "plan",
    "plan_many",
    "plan_on_field",
    "random_building",
    "random_map",
    "reference_step",
    "relaxation_fixpoint",
    "search_trace",
    "warm_up",
    "wave_trace",
]


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'core' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs only
    from ._cancel import PlanCancelled, cancel_event, cancel_when
    from ._constants import (
        ENGINES,
        LTA_NOISE_MODELS,
        METRIC_PRESETS,
        SELECTIONS,
        default_inhibition,
        inhibition_bound,
    )
    from ._controller import maxnet_winner
    from ._coupling import coupling_masks
    from ._errors import OptionError
    from ._exact import exact_distance
    from ._field import NeuralField, period_two_holds, reference_step
    from ._field_plan import plan_on_field
    from ._lattice import check_periodic, moves
    from ._many import plan_many
    from ._maps_gen import far_apart_pair, paper_setup, random_building, random_map
    from ._metrics import MOVES, metric_kernel
    from ._options import PlanOptions
    from ._pathfinder import PathFinder
    from ._plan import plan
    from ._relax import relaxation_fixpoint
    from ._repair import IncrementalDistance
    from ._result import PlanResult
    from ._spurious import count_spurious_maxima
    from ._trace import SearchTrace, WaveTrace, search_trace, wave_trace
    from ._validate import check_cell, check_free, check_goals
    from ._warm import warm_up
