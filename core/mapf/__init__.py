"""Multi-agent path finding (MAPF) on the distance fields: PIBT, LaCAM and LaCAM*.

Many agents share a 2-D grid (bool, True = free, ``(row, col)`` with (0, 0) top-left);
each moves to a 4-connected neighbour or waits, one tick a move, as the MovingAI MAPF
benchmark defines it; no two agents occupy one cell at one tick or swap cells along one
edge. Diagonal moves are not part of the benchmark and not offered. Every solver asks one
oracle: each agent's exact distance field to its own goal (`distance_fields`, the
neural field's LTA computes the same numbers).

>>> import numpy as np
>>> from neurofield.core.mapf import solve, validate
>>> free = np.ones((2, 2), dtype=bool)
>>> r = solve(free, [(0, 0), (0, 1), (1, 1), (1, 0)], [(0, 1), (1, 1), (1, 0), (0, 0)])
>>> r.solved, r.sum_of_costs, r.makespan
(True, 4, 1)
>>> validate(free, [(0, 0), (0, 1), (1, 1), (1, 0)], [(0, 1), (1, 1), (1, 0), (0, 0)], r.paths)
PlanCheck(costs=[1, 1, 1, 1], sum_of_costs=4, makespan=1)
"""

from ._fields import FIELD_ENGINES, DistanceFields, distance_fields
from ._scen import Instance, parse_scenario, read_instance, read_scenario
from ._solve import SOLVERS, MapfResult, solve
from ._validate import PlanCheck, validate

__all__ = [
    "FIELD_ENGINES",
    "SOLVERS",
    "DistanceFields",
    "Instance",
    "MapfResult",
    "PlanCheck",
    "distance_fields",
    "parse_scenario",
    "read_instance",
    "read_scenario",
    "solve",
    "validate",
]
