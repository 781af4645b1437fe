"""The oscillatory neural field: Eq. 4 (STA) and Eq. 5 (LTA), synchronous (docs/design.md §1).

:class:`NeuralField` checks its arguments, keeps its map (``core._field_map``) and runs on
one engine chosen when it is made (``core._field_engine``): the numpy reference
(``core._field_reference``, whose ``reference_step`` every fast path is tested against)
or the compiled wavefront (``core._field_wave``).  Grids of any ndim >= 1; the
neighbourhood is the ``3**ndim - 1`` Moore cells, wrapped on periodic axes.
"""

from __future__ import annotations

import numpy as np

from ._constants import LTA_NOISE_MODELS, inhibition_bound, neighbour_count
from ._delays import max_delay
from ._exact import hops_field
from ._field_engine import FieldEngine, TickNoise
from ._field_map import FieldMap, goals_on_free
from ._field_reference import ReferenceEngine, reference_step
from ._field_wave import WaveEngine
from ._lattice import check_periodic
from ._metrics import metric_kernel
from ._validate import (
    check_bits,
    check_bool,
    check_cell,
    check_choice,
    check_cost,
    check_disturbance,
    check_free,
    check_goals,
    check_inhibition,
    check_int,
    make_rng,
)

__all__ = [
    "LTA_NOISE_MODELS",
    "NeuralField",
    "inhibition_bound",
    "period_two_holds",
    "reference_step",
    "tick_limit",
]

IMPLEMENTATIONS = ("auto", "reference", "binary")
#: the engine of each implementation (``core._field_engine``)
ENGINES: dict[str, type[FieldEngine]] = {"reference": ReferenceEngine, "binary": WaveEngine}


def tick_limit(n_free: int, max_delay: int = 1) -> int:
    """Ticks a run may take by default: the wave reaches any cell within ``n_free`` ticks
    (times the longest conduction delay); the slack covers waves slowed by STA noise."""
    return 4 * int(n_free) * int(max_delay) + 16


def period_two_holds(inhibition: float, disturbance: float, ndim: int) -> bool:
    """Whether ``A`` turns every active neuron off on any map, in the reference's own float64
    arithmetic (so the binary fast path is exact and the LTA theorem holds).

    In exact arithmetic this is ``A >= inhibition_bound(ndim, y)``.  The reference computes
    a firing goal's next input as ``((y + a) + y) + (b - A)`` with ``a + b <= K`` active
    neighbours (``docs/inhibition_nd.md``); float addition is monotone, so checking the
    ``K + 1`` pairs with ``a + b = K`` covers every case, and it decides the equality case
    ``A = K + 2y`` exactly as ``reference_step`` would round it.

    >>> period_two_holds(10.0, 1.0, 2), period_two_holds(9.75, 1.0, 2)
    (True, False)
    """
    k = neighbour_count(ndim)
    a = np.arange(k + 1, dtype=np.float64)
    b = k - a
    y = np.float64(disturbance)
    goal = ((y + a) + y) + (b - np.float64(inhibition))
    other = (a + 0.0) + (b - np.float64(inhibition))
    return bool(np.all(goal <= 0.0) and np.all(other <= 0.0))


def choose_implementation(implementation, inhibition, disturbance, sta_noise_bits, ndim):
    """``(implementation, warnings)``: the implementation to run (``"auto"`` resolved), and
    why the field may not compute hop distances (``A`` below the period-2 bound)."""
    implementation = check_choice(implementation, "implementation", IMPLEMENTATIONS)
    holds = period_two_holds(inhibition, disturbance, ndim)
    bound = inhibition_bound(ndim, disturbance)
    binary_ok = holds and sta_noise_bits is None
    if implementation == "binary" and not binary_ok:
        raise ValueError(
            f"implementation 'binary' needs inhibition >= {bound:g} (the period-2 bound "
            "3^N - 1 + 2y) and no STA noise"
        )
    warnings: list[str] = []
    if not holds:
        where = "below" if inhibition < bound else "at (float rounding keeps it on)"
        warnings.append(
            f"inhibition: A = {inhibition:g} is {where} the period-2 bound "
            f"3^{ndim} - 1 + 2y = {bound:g}; neurons can stay on and the LTA can be wrong"
        )
    if implementation == "auto":
        implementation = "binary" if binary_ok else "reference"
    return implementation, warnings


class NeuralField:
    """A cooperative neural field driven at the goal (the paper's section 2-3 network).

    Parameters
    ----------
    free : bool ndarray, any ndim >= 1
        ``True`` = free space (lambda = 1), ``False`` = obstacle (lambda = 0); 2-D grids
        are indexed ``(row, col)``.
    goal : tuple of ints, or a list of them
        The neurons receiving the disturbance ``y`` every tick (one each).
    inhibition : float or None
        ``A > 0``, the self-inhibition ``D = -A``.  ``None`` (default) = ``2 * 3**ndim``
        (18 in 2-D), above :func:`inhibition_bound` for every ``y``: period-2 oscillation
        on any map.  Below the bound the field runs but ``warnings`` says so.
    disturbance : float
        ``y`` in (0, 1].
    sta_noise_bits, lta_noise_bits : float or None
        Dynamic range of zero-mean uniform noise ``U[-2**-bits, 2**-bits]`` (``None`` =
        none). STA noise is *gated*: it is added inside Eq. 4 only where a current flows
        (the neuron or a coupled neighbour is active, or it is the goal), so a silent
        neuron stays silent. The inputs are whole numbers, so noise below 1 (from 0 bits
        up) flips no neuron: the wave is intact from 0 bits by construction, not by
        robustness (``core.analog.AnalogField`` has ungated noise). LTA noise goes to every
        free neuron's w at every tick (``"state"`` model; ``"state_positive"``:
        ``U[0, 2**-bits]``).
    lta_noise_model : {"state", "state_positive", "readout"}
        ``"readout"`` leaves the field's LTA clean (the controller adds the noise once).
    corner_cutting : bool
        When false a move changing several axes couples only if every cell on the way
        (each non-empty proper subset of its axes) is free.
    periodic : bool or sequence of bool
        Wrap every axis, or the axes flagged (joint angles); each needs >= 3 cells.
    seed : None, int or numpy Generator
        Source of the noise.
    implementation : {"auto", "reference", "binary"}
        ``"auto"`` uses the compiled wavefront kernel when every reached neuron provably
        keeps period 2 (:func:`period_two_holds`) and there is no STA noise (identical
        results), else the numpy reference.
    metric : str or (3,) * ndim array_like
        Move costs, realised as conduction delays (``docs/cost_field.md``): neuron ``m``'s
        output reaches a neighbour ``k`` ``base(m - k)`` ticks later (times ``cost[m]``).
        Every delay must be a whole number of ticks (``ValueError`` naming ``metric``
        otherwise); ``"chebyshev"`` (default) is the paper's field, ``"diagonal"`` its
        fig. 6 (straight 3, diagonal 1), a forbidden move couples nothing.
    cost : array_like of ``free``'s shape, or None
        Per-cell costs, whole numbers ``>= 1`` or ``inf`` (blocked, lambda = 0): a move
        into ``m`` costs ``base * cost[m]``, so ``m``'s output reaches its neighbours that
        much later.  Then ``lta = max(0, n - D)``, ``D`` the cost to the nearest goal.

    Attributes
    ----------
    warnings : list of str
        Why the field may not compute hop distances (e.g. ``inhibition`` below
        :func:`inhibition_bound`); empty when the theorem holds.

    Examples
    --------
    >>> field = NeuralField(np.ones((1, 3), dtype=bool), goal=(0, 0))
    >>> field.run_until_active((0, 2))
    True
    >>> field.tick, field.lta.tolist()
    (3, [[3.0, 2.0, 1.0]])
    >>> ring = NeuralField(np.ones(6, dtype=bool), goal=(0,), periodic=True)
    >>> ring.run(3)
    >>> ring.lta.tolist(), ring.inhibition
    ([3.0, 2.0, 1.0, 0.0, 1.0, 2.0], 6.0)
    >>> slow = NeuralField(np.ones(4, dtype=bool), goal=(0,), cost=[1, 3, 1, 1])
    >>> slow.run(6)
    >>> slow.lta.tolist()
    [6.0, 5.0, 2.0, 1.0]
    """

    def __init__(
        self,
        free,
        goal,
        *,
        inhibition=None,
        disturbance=1.0,
        sta_noise_bits=None,
        lta_noise_bits=None,
        lta_noise_model="state",
        corner_cutting=True,
        periodic=False,
        seed=None,
        implementation="auto",
        metric="chebyshev",
        cost=None,
    ):
        obstacles = check_free(free)
        cost = check_cost(cost, obstacles)
        cells = obstacles if cost is None else obstacles & np.isfinite(cost)
        goals = goals_on_free(check_goals(goal, obstacles), cells)
        kernel = metric_kernel(metric, obstacles.ndim)
        longest = max_delay(kernel, cost, cells, field=True)
        self.inhibition = check_inhibition(inhibition, obstacles.ndim)
        self.disturbance = check_disturbance(disturbance)
        self.sta_noise_bits = check_bits(sta_noise_bits, "sta_noise_bits")
        self.lta_noise_bits = check_bits(lta_noise_bits, "lta_noise_bits")
        self.lta_noise_model = check_choice(lta_noise_model, "lta_noise_model", LTA_NOISE_MODELS)
        self.corner_cutting = check_bool(corner_cutting, "corner_cutting")
        self.periodic = check_periodic(periodic, obstacles.shape)
        self._noise = TickNoise(
            make_rng(seed),
            obstacles.shape,
            self.sta_noise_bits,
            self.lta_noise_bits,
            self.lta_noise_model,
        )
        self.ndim = obstacles.ndim
        self.implementation, self.warnings = choose_implementation(
            implementation, self.inhibition, self.disturbance, self.sta_noise_bits, self.ndim
        )
        self._engine_type = ENGINES[self.implementation]
        fmap = FieldMap(
            obstacles, cost, cells, goals, kernel, longest, self.periodic, self.corner_cutting
        )
        self._take(fmap)
        self._engine = self._engine_type(fmap, self.disturbance, self.inhibition)

    def _take(self, fmap: FieldMap) -> None:
        """``fmap`` is the field's map from now on: its public attributes follow."""
        self._map = fmap
        self.free, self.cost, self.goals = fmap.free, fmap.cost, fmap.goals
        self.goal = fmap.goals[0]
        self.shape, self.kernel, self.max_delay = fmap.shape, fmap.kernel, fmap.max_delay

    # -- state ---------------------------------------------------------------------------
    @property
    def tick(self) -> int:
        """Ticks run since the field was at rest (a restart after :meth:`edit` sets it to 0)."""
        return self._engine.tick

    @property
    def sta(self) -> np.ndarray:
        """Short-term activity x (float64 of the grid's shape, a copy)."""
        return self._engine.sta()

    @property
    def active(self) -> np.ndarray:
        """Outputs f(x) = x > 0 (bool of the grid's shape)."""
        return self._engine.active()

    @property
    def lta(self) -> np.ndarray:
        """Long-term activity w (float64 of the grid's shape): output toggles, plus state
        noise if any."""
        return self._engine.lta()

    def active_packed(self) -> tuple[np.ndarray, int]:
        """``(np.packbits(self.active.ravel(), bitorder="little"), active count)``: the
        active map as the stream's frames carry it.  On the wavefront fast path it never
        reads the grid (each cell is packed once, when the wave reaches it), so a big
        field's frame costs a copy of its bits instead of a pass over every cell."""
        return self._engine.active_packed()

    def lta_block_max(self, factor: int) -> np.ndarray:
        """float64 (ceil(H / factor), ceil(W / factor)) of a 2-D field: the largest LTA in
        each ``factor`` x ``factor`` block (0 where none is above 0), what a downsampled
        view shows.  On the fast path without LTA noise one pass over ``rho`` (no LTA
        array: a 4096 x 4096 LTA is 128 MiB); else a reduction of :attr:`lta`."""
        if self.ndim != 2:
            raise ValueError(f"lta_block_max: the field must be 2-D, got {self.ndim} axes")
        factor = int(factor)
        if factor < 1:
            raise ValueError(f"factor: must be >= 1, got {factor}")
        return self._engine.lta_block_max(factor)

    @property
    def reached(self) -> np.ndarray:
        """Neurons that have been active at least once (bool of the grid's shape)."""
        return self._engine.reached()

    def has_fired(self, cell) -> bool:
        """Whether the neuron at ``cell`` has been active at least once (cheap)."""
        return self._engine.has_fired(tuple(cell))

    def lta_at(self, cell) -> float:
        """The LTA of one neuron (cheap: no copy of the field)."""
        return self._engine.lta_at(tuple(cell))

    def lta_padded(self):
        """``(lattice, flat padded LTA)`` for the engines (the binary path avoids a copy)."""
        return self._map.lat, self._engine.lta_padded(self._map)

    # -- dynamics ------------------------------------------------------------------------
    def step(self) -> None:
        """Advance one synchronous tick of Eq. 4 and Eq. 5."""
        self._engine.step(*self._noise.draw())

    def run(self, ticks: int) -> None:
        """Advance ``ticks`` ticks."""
        for _ in range(int(ticks)):
            self.step()

    def is_active(self, cell) -> bool:
        """Whether the neuron at ``cell`` is active now."""
        return self._engine.is_active(tuple(cell))

    def tick_limit(self) -> int:
        """The default tick budget of :meth:`run_until_active`."""
        return tick_limit(self._map.lat.n_free, self.max_delay)

    def run_until_active(self, cell, max_ticks=None) -> bool:
        """Tick until the neuron at ``cell`` is active (the paper's stop rule).

        Returns ``True`` at once if it is already active; ``False`` if ``max_ticks`` ticks
        pass without it (default: enough for any reachable cell; without STA noise an
        unreachable cell returns ``False`` without ticking).
        """
        cell = check_cell(cell, self.free, "cell")
        if self.is_active(cell):
            return True
        if max_ticks is None:
            if self.sta_noise_bits is None:
                lat, allowed = self._map.lat, self._map.allowed
                hops = hops_field(lat, lat.indices(self.goals), None if allowed.all() else allowed)
                if hops[cell] < 0:
                    return False
            max_ticks = self.tick_limit()
        else:
            max_ticks = check_int(max_ticks, "max_ticks", minimum=0)
        return self._engine.run_until_active(cell, max_ticks, self._noise)

    def climb(self, cell, *, avoid=None, aside=False, came_from=None):
        """The controller's step (generalised Eq. 7, ``core._controller``, without selection
        noise): the coupled neighbour ``m`` with the highest ``w_m - c(cell, m)`` (``c`` =
        the move's cost times ``cost[m]``), if that is no worse than waiting (``w - `` the
        cheapest move) and some neighbour's LTA is higher than ``cell``'s; None otherwise
        (not reached yet, a goal, or waiting wins).  Ties go as the controller's do
        (``core._controller.break_tie``): to the cell nearest a goal in a straight line,
        then to the move repeating the last one (from ``came_from``, the cell the walker
        stood on before ``cell``), then to the first in move order; so a walk of climbs on
        a settled field is the path ``plan`` climbs on it.  With unit costs: the neighbour
        with the highest LTA, if higher than ``cell``'s own.  On a settled field each step
        is a step of a cheapest way (``w_m - c = w`` exactly there).

        ``avoid`` (a set of cells, tuples) names cells not to step on (where a moving
        obstacle will be); ``aside=True`` takes the best coupled neighbour not avoided even
        if its LTA is not higher (stepping out of a mover's way)."""
        return self._map.best_move(
            cell, self._engine.lta_at, avoid=avoid, aside=aside, came_from=came_from
        )

    # -- a changing map (core._field_living) ------------------------------------------
    @property
    def settled(self) -> bool:
        """Whether the field is the exact field of its map again after :meth:`edit`
        (``lta = max(0, tick - D)``); always True for a field never edited."""
        return self._engine.settled

    @property
    def quiet(self) -> bool:
        """Whether the wave can bring nothing new: settled, no wavefront left (so a neuron
        that has not fired never will).  Only the compiled field knows; the reference
        implementation answers False."""
        return self._engine.quiet

    @property
    def purged(self) -> int:
        """The neurons the last :meth:`edit` re-initialised where it followed the change
        in place (0 before any edit, and for the reference implementation)."""
        return self._engine.purged

    def edit(self, *, free=None, goal=None, cost=None) -> bool:
        """Change the map (``free``, the whole grid, same shape), the goal(s) and/or the cost
        layer (``cost``, the whole layer; ``None`` keeps the current one, an array of ones
        is plain ground) while the field runs, without restarting it; returns whether it
        follows the change in place.

        The compiled field (``implementation="binary"``: any integer metric, conduction
        delays, cost layers, state LTA noise) follows it with the two local rules of
        ``core._field_living``: neurons whose wave lost its way are re-initialised, and
        the relaxation of Eq. 6 (weighted by the delays, one coupling a tick) refills
        them in phase with the goal; ticks go on and :attr:`settled` turns True once the
        field is the new map's field at the current tick.  With state LTA noise the noise
        keeps being added at every tick and a re-initialised neuron's noise starts again
        from 0 (its ``w = 0``), so settled means the clean part is the new map's.  The
        reference implementation (STA noise, or ``A`` below the period-2 bound, where the
        wave has no closed form) restarts from tick 0 on the new map and returns False.
        Nothing changes when an argument is rejected.

        >>> free = np.ones((1, 5), dtype=bool)
        >>> field = NeuralField(free, goal=(0, 0))
        >>> field.run(6)
        >>> free[0, 2] = False
        >>> field.edit(free=free), field.settled
        (True, False)
        >>> field.run(3)
        >>> field.settled, field.tick, field.lta.tolist()
        (True, 9, [[9.0, 8.0, 0.0, 0.0, 0.0]])
        >>> field.edit(free=np.ones((1, 5), dtype=bool), cost=[[1, 3, 1, 1, 1]])
        True
        >>> field.run(6)
        >>> field.settled, field.lta.tolist()
        (True, [[15.0, 14.0, 11.0, 10.0, 9.0]])
        """
        fmap = self._map.edited(free=free, goal=goal, cost=cost)
        self._take(fmap)
        if self._engine.edit(fmap):
            return True
        self._engine = self._engine_type(fmap, self.disturbance, self.inhibition)
        return False
