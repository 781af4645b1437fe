"""``plan_on_field``: climb a running field's own LTA (what a viewer of that field watches).

``plan(engine="field")`` starts a new wave from rest; a session's field has been running
(edited, played past the stop rule, carrying its own noise), and a plan on it should climb
that field at the tick it has reached.  The problem is the field's (its map, goals, metric,
cost layer, corner rule, wrapped axes, inhibition and noise); only the controller's options
(selection, selection noise, readout LTA noise, seed, replans, step limit, goal tolerance,
nearest reachable) come from the caller.  The first reading is the field's LTA; a replan
(after an early stop) runs a fresh field from where the robot stands, as ``plan`` does.
"""

from __future__ import annotations

from ._constants import STATE_LTA_NOISE_MODELS
from ._engines import Reading
from ._errors import OptionError
from ._options import EngineChoice, PlanOptions, make_options
from ._plan import plan_problem
from ._problem import make_problem
from ._result import PlanResult


def plan_on_field(field, start, options: PlanOptions | None = None, **kwargs) -> PlanResult:
    """Plan from ``start`` by climbing ``field``'s LTA as it stands (engine ``"field"``).

    The field runs on until ``start``'s neuron has fired, if it has not (the paper's stop
    rule), and, after an edit, until it is settled; ``PlanResult.ticks`` is its tick.

    Parameters
    ----------
    field : NeuralField
        The running field; it is advanced in place when it has not reached ``start``.
    start : tuple of ints
        A free cell of the field's map.
    options : PlanOptions, optional
        The controller's options (and ``**kwargs`` as ``plan`` takes them); what the field
        fixes (metric, corner cutting, periodic axes, inhibition, disturbance, STA noise,
        state LTA noise) is the field's.  LTA noise of the ``readout`` model is added as
        the controller reads; state LTA noise must be the field's own.

    Returns
    -------
    PlanResult
        ``engine == "field"``, ``engine_reason`` ``"field, tick N: ..."``.

    Examples
    --------
    >>> import numpy as np
    >>> from neurofield.core import NeuralField
    >>> field = NeuralField(np.ones((1, 4), dtype=bool), goal=(0, 0))
    >>> field.run(7)
    >>> r = plan_on_field(field, (0, 3))
    >>> r.path.tolist(), r.ticks, field.tick
    ([[0, 3], [0, 2], [0, 1], [0, 0]], 7, 7)
    """
    asked = make_options(options, **kwargs)
    state = field.lta_noise_bits is not None and field.lta_noise_model in STATE_LTA_NOISE_MODELS
    readout = asked.lta_noise_bits is not None and asked.lta_noise_model == "readout"
    if state and readout:
        raise OptionError(
            "lta_noise_bits",
            "lta_noise_bits: the field carries state LTA noise; a plan has one LTA noise",
        )
    if asked.state_noise and (
        (asked.lta_noise_bits, asked.lta_noise_model)
        != (field.lta_noise_bits, field.lta_noise_model)
    ):
        raise OptionError(
            "lta_noise_model",
            "lta_noise_model: state LTA noise lives in the field; this field carries "
            + ("none" if not state else f"{field.lta_noise_bits:g} bits {field.lta_noise_model}"),
        )
    if state:
        lta_bits, lta_model = field.lta_noise_bits, field.lta_noise_model
    else:
        lta_bits = asked.lta_noise_bits if readout else None
        lta_model = "readout" if readout else "state"
    opts = make_options(
        asked,
        metric=field.kernel,
        corner_cutting=field.corner_cutting,
        periodic=field.periodic,
        inhibition=field.inhibition,
        disturbance=field.disturbance,
        sta_noise_bits=field.sta_noise_bits,
        lta_noise_bits=lta_bits,
        lta_noise_model=lta_model,
        engine="field",
        need_lta=True,
    )
    problem = make_problem(field._map.obstacles, start, list(field.goals), opts, field.cost)
    cell = problem.start
    if not field.settled or not field.has_fired(cell):
        limit = field.tick_limit()
        for _ in range(limit):  # after an edit: on until it is the new map's field
            if field.settled:
                break
            field.step()
        if field.settled and not field.has_fired(cell):
            field.run_until_active(cell)  # an unreachable start returns at once
    failure = None
    if not (field.settled and field.has_fired(cell)):  # unreachable: plan_problem says so
        failure = f"the robot's neuron {cell} did not activate within {field.tick} ticks"
    first = Reading(problem.lat.pad(field.lta), field.tick, list(field.warnings), failure)
    choice = EngineChoice(
        "field", f"field, tick {field.tick}: the field's own LTA, climbed at the tick it reached"
    )
    return plan_problem(problem, choice, {}, first)
