"""``PlanOptions``: how to plan, in the paper's names, with the defaults defined once.

Everything ``plan``, ``plan_many``, ``PathFinder``, ``CSpace.plan`` and the service take
besides the map and the cells.  The checks that need no grid run once, when the options
are made (:class:`~core._errors.OptionError` naming the field); the ones that need the
grid (a kernel's ndim, a periodic axis' length, the field's whole-tick delays under a cost
layer) run when a plan meets its grid (``core._problem``).  The engine ``"auto"`` picks
is chosen once, here (:func:`choose_engine`), with the reason the result carries.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ._constants import (
    DYNAMICS_ENGINES,
    ENGINES,
    LTA_NOISE_MODELS,
    METRIC_PRESETS,
    ROUTING_ENGINES,
    SELECTIONS,
    STATE_LTA_NOISE_MODELS,
    default_inhibition,
)
from ._errors import OptionError, named
from ._metrics import metric_kernel
from ._validate import (
    check_bits,
    check_bool,
    check_choice,
    check_disturbance,
    check_inhibition,
    check_int,
    check_real,
    check_seed,
)


@dataclass(frozen=True)
class PlanOptions:
    """How to plan: the metric, the engine, the controller and the noise (paper's names).

    Every field is checked when the options are made (``OptionError``, a ``ValueError``
    naming the field); ``dataclasses.replace`` checks again.  ``plan(free, start, goal,
    **kwargs)`` makes one from its keywords; ``plan(free, start, goal, options)`` takes one.

    Attributes
    ----------
    metric : str or (3,) * ndim nested tuples of float
        Move costs: a preset of ``METRIC_PRESETS`` or a kernel, see ``metric_kernel``
        (an array_like is kept as nested tuples of floats, ``inf`` = forbidden).
    corner_cutting : bool
        When false a move changing several axes needs every cell on the way free (in 2-D:
        a diagonal needs both orthogonally adjacent cells).
    periodic : bool or tuple of bool
        Wrap every axis, or the flagged axes (each needs >= 3 cells; checked against the
        grid when planning).
    engine : {"auto", "field", "relaxation", "exact", "astar"}
        ``"field"``: the oscillatory network (move and cell costs as conduction delays of
        whole ticks: chebyshev, ``diagonal``, integer kernels, integer ``cost``);
        ``"relaxation"``: the Eq. 6 network (any metric); ``"exact"``: BFS/Dijkstra;
        ``"astar"``: A* from the start (path only, ``lta=None``; no selection or LTA
        noise); ``"auto"``: see :func:`choose_engine`.
    selection : {"argmax", "maxnet"}
        Winner-take-all of the controller.  Ties between equally scored moves go to the
        cell nearest the goal in a straight line, then to the move that repeats the last
        one (see ``core._controller``).
    selection_noise_bits, lta_noise_bits, sta_noise_bits : float or None
        Noise dynamic ranges in bits (amplitude ``2**-bits``); ``None`` = none. STA noise
        is gated (only on neurons that carry a current; see ``NeuralField``), so from 0
        bits up it cannot change the wave, by construction.
    lta_noise_model : {"state", "state_positive", "readout"}
        Where LTA noise enters: every tick, zero-mean ``U[-a, a]`` (``"state"``) or the
        paper's positive ``U[0, a]`` (``"state_positive"``); or once at readout.
    seed : None, int >= 0 or numpy Generator
        Seeds every noise source (not compared by ``==``).
    replan, max_replans : bool, int >= 0
        Re-run the field from where the robot stopped early, at most ``max_replans`` times.
    max_steps : int >= 0 or None
        Controller step limit over all runs (``None``: ``10 *`` free cells).
    inhibition : float > 0 or None
        ``A`` of Eq. 4 (``None``: ``default_inhibition(ndim)``, ``2 * 3**ndim``).
    disturbance : float in (0, 1]
        ``y`` of Eq. 4.
    goal_tolerance : float >= 0 or None
        The walk ends (reached) once the robot is within this Euclidean distance [cells]
        of a goal (wrapped on periodic axes); ``None`` = on the goal.
    nearest_reachable : bool
        When no goal can be reached (or a goal lies on an obstacle), walk to the reachable
        cell nearest (Euclidean) to a goal instead: ``reached=False`` and a ``reason``
        saying so (``reached=True`` if that cell is within ``goal_tolerance``).
    need_lta : bool
        Whether the result must carry the LTA (default True); False lets ``"auto"`` route
        a noise-free plan with A*, which touches far fewer cells.

    Examples
    --------
    >>> opts = PlanOptions(metric="octile", corner_cutting=False)
    >>> opts.engine, opts.inhibition_for(3)
    ('auto', 54.0)
    >>> PlanOptions(max_replans=-1)
    Traceback (most recent call last):
    ...
    neurofield.core._errors.OptionError: max_replans must be >= 0, got -1
    """

    metric: str | tuple = "chebyshev"
    corner_cutting: bool = True
    periodic: bool | tuple[bool, ...] = False
    engine: str = "auto"
    selection: str = "argmax"
    selection_noise_bits: float | None = None
    lta_noise_bits: float | None = None
    lta_noise_model: str = "state"
    sta_noise_bits: float | None = None
    seed: object = field(default=None, compare=False)
    replan: bool = False
    max_replans: int = 10
    max_steps: int | None = None
    inhibition: float | None = None
    disturbance: float = 1.0
    goal_tolerance: float | None = None
    nearest_reachable: bool = False
    need_lta: bool = True

    def __post_init__(self) -> None:
        put = object.__setattr__  # frozen: the checked values replace the given ones
        put(self, "metric", _check_metric(self.metric))
        put(self, "corner_cutting", check_bool(self.corner_cutting, "corner_cutting"))
        put(self, "periodic", _check_flags(self.periodic))
        put(self, "engine", check_choice(self.engine, "engine", ENGINES))
        put(self, "selection", check_choice(self.selection, "selection", SELECTIONS))
        for name in ("selection_noise_bits", "lta_noise_bits", "sta_noise_bits"):
            put(self, name, check_bits(getattr(self, name), name))
        model = check_choice(self.lta_noise_model, "lta_noise_model", LTA_NOISE_MODELS)
        put(self, "lta_noise_model", model)
        put(self, "seed", check_seed(self.seed))
        put(self, "replan", check_bool(self.replan, "replan"))
        put(self, "max_replans", check_int(self.max_replans, "max_replans", minimum=0))
        if self.max_steps is not None:
            put(self, "max_steps", check_int(self.max_steps, "max_steps", minimum=0))
        if self.inhibition is not None:
            put(self, "inhibition", check_inhibition(self.inhibition, 2))
        put(self, "disturbance", check_disturbance(self.disturbance))
        if self.goal_tolerance is not None:
            tolerance = check_real(self.goal_tolerance, "goal_tolerance")
            if tolerance < 0:
                raise OptionError(
                    "goal_tolerance", f"goal_tolerance must be >= 0 cells, got {tolerance!r}"
                )
            put(self, "goal_tolerance", tolerance)
        put(self, "nearest_reachable", check_bool(self.nearest_reachable, "nearest_reachable"))
        put(self, "need_lta", check_bool(self.need_lta, "need_lta"))
        _check_engine_fits(self)

    # -- what the options imply ------------------------------------------------------------
    @property
    def state_noise(self) -> bool:
        """LTA noise that enters Eq. 5 at every tick (it lives in the field)."""
        return self.lta_noise_bits is not None and self.lta_noise_model in STATE_LTA_NOISE_MODELS

    @property
    def dynamics_noise(self) -> bool:
        """Noise inside the field's dynamics (STA noise or state LTA noise)."""
        return self.sta_noise_bits is not None or self.state_noise

    @property
    def climbs(self) -> bool:
        """The request needs a controller climbing an LTA (selection or LTA noise, MAXNET)."""
        return (
            self.selection_noise_bits is not None
            or self.lta_noise_bits is not None
            or self.selection != "argmax"
        )

    def inhibition_for(self, ndim: int) -> float:
        """``A`` on a grid of ``ndim`` axes: the given one, or ``default_inhibition(ndim)``."""
        return default_inhibition(ndim) if self.inhibition is None else float(self.inhibition)

    def field_kwargs(self) -> dict:
        """The keywords of ``NeuralField`` these options set (the field's dynamics: ``A``,
        ``y``, noise, corner cutting, periodic axes, seed; not the metric)."""
        return {
            "inhibition": self.inhibition,
            "disturbance": self.disturbance,
            "sta_noise_bits": self.sta_noise_bits,
            "lta_noise_bits": self.lta_noise_bits,
            "lta_noise_model": self.lta_noise_model,
            "corner_cutting": self.corner_cutting,
            "periodic": self.periodic,
            "seed": self.seed,
        }


def make_options(options: PlanOptions | None = None, **kwargs) -> PlanOptions:
    """``options`` with ``kwargs`` replaced (checked again), or new options of ``kwargs``;
    an unknown keyword is a ``TypeError`` as for any function."""
    if options is None:
        return PlanOptions(**kwargs)
    if not isinstance(options, PlanOptions):
        raise OptionError("options", f"options must be a PlanOptions, got {type(options).__name__}")
    return dataclasses.replace(options, **kwargs) if kwargs else options


@dataclass(frozen=True)
class EngineChoice:
    """The engine a plan runs, and why (``PlanResult.engine_reason``)."""

    name: str
    reason: str


def choose_engine(options: PlanOptions, *, hops: bool) -> EngineChoice:
    """The engine to run for ``options`` and the reason, the one place ``"auto"`` decides.

    ``"auto"``: the field when noise lives in its dynamics (STA noise, state LTA noise),
    else A* when no LTA is asked for and nothing needs one (no noise, argmax), else the
    exact engine (BFS when every move costs 1, ``hops``; else Dijkstra).
    """
    engine = options.engine
    if engine != "auto":
        return EngineChoice(engine, f"engine {engine!r} was asked for")
    if options.dynamics_noise:
        causes = (("STA noise", options.sta_noise_bits is not None),)
        causes += (("state LTA noise", options.state_noise),)
        why = " and ".join(name for name, on in causes if on)
        return EngineChoice(
            "field",
            f"auto chose the field: {why} acts inside the field's dynamics (Eq. 4-5), so "
            "only the field itself gives its LTA",
        )
    if not options.need_lta and not options.climbs:
        return EngineChoice(
            "astar",
            "auto chose astar: no LTA was asked for (include_lta false) and no noise or "
            "MAXNET needs one, so A* from the start finds an optimal path touching far "
            "fewer cells than a whole distance field",
        )
    if hops:
        return EngineChoice(
            "exact",
            "auto chose exact: without STA noise or state LTA noise the field's LTA is "
            "max(0, n - hops) exactly, so a BFS gives the same LTA, ticks and path, faster "
            "(no wave needs to run)",
        )
    return EngineChoice(
        "exact",
        "auto chose exact: without STA noise or state LTA noise Dijkstra gives the "
        "optimal path under this metric (lta = -cost), faster than iterating a network",
    )


# -- checks ----------------------------------------------------------------------------------
def _check_metric(metric):
    """A preset name, or a kernel as nested tuples of floats (checked for its own ndim)."""
    if isinstance(metric, str):
        if metric in METRIC_PRESETS:
            return metric
        try:
            metric_kernel(metric, 2)
        except ValueError as exc:
            raise named("metric", exc) from None
    if isinstance(metric, bytes):
        raise OptionError("metric", f"metric must be a preset name or a kernel, got {metric!r}")
    try:
        ndim = max(1, np.asarray(metric, dtype=object).ndim)
    except (TypeError, ValueError):
        ndim = 1  # ragged: metric_kernel says what is wrong
    try:
        kernel = metric_kernel(metric, ndim)
    except ValueError as exc:
        raise named("metric", exc) from None
    return _tuples(kernel.tolist())


def _tuples(value):
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else float(value)


def _check_flags(periodic):
    """A bool, or a tuple of one flag per axis; the flags, their count and anything else
    are checked with the grid (``check_periodic``, which knows the axes)."""
    if isinstance(periodic, bool | np.bool_):
        return bool(periodic)
    if isinstance(periodic, str | bytes) or not hasattr(periodic, "__len__"):
        return periodic
    return tuple(periodic)


def _check_engine_fits(options: PlanOptions) -> None:
    """Refuse options the engine asked for cannot honour, naming the option."""
    engine = options.engine
    if engine == "auto":
        return
    if engine not in DYNAMICS_ENGINES and options.sta_noise_bits is not None:
        raise OptionError(
            "sta_noise_bits", f"sta_noise_bits: STA noise needs engine='field', not {engine!r}"
        )
    if engine not in DYNAMICS_ENGINES and options.state_noise:
        raise OptionError(
            "lta_noise_model",
            f"lta_noise_model: {options.lta_noise_model!r} LTA noise needs engine='field', "
            f"not {engine!r} (use lta_noise_model='readout')",
        )
    if engine in ROUTING_ENGINES:
        why = f"engine {engine!r} finds the path without an LTA to climb; use engine='exact'"
        if options.selection_noise_bits is not None:
            raise OptionError("selection_noise_bits", f"selection_noise_bits: {why}")
        if options.lta_noise_bits is not None:
            raise OptionError("lta_noise_bits", f"lta_noise_bits: {why}")
        if options.selection != "argmax":
            raise OptionError(
                "selection", f"selection: {options.selection!r} picks moves on an LTA; {why}"
            )
