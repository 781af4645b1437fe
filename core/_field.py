"""The oscillatory neural field: Eq. 4 (STA) and Eq. 5 (LTA), synchronous (docs/design.md §1).

``reference_step`` is the literal numpy transcription of the two equations and the
reference every fast path is tested against.  Grids of any ndim >= 1; the neighbourhood
is the ``3**ndim - 1`` Moore cells, wrapped on periodic axes.
"""

from __future__ import annotations

import numpy as np

from ._constants import LTA_NOISE_MODELS, STATE_LTA_NOISE_MODELS, inhibition_bound, neighbour_count
from ._coupling import coupling_masks, shifted
from ._delays import OutputHistory, delay_arrays, delayed_lateral, max_delay
from ._exact import hops_field
from ._lattice import Lattice, check_periodic, moves
from ._metrics import is_chebyshev, metric_kernel, move_costs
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
    check_not_blocked,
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


def reference_step(
    sta,
    lta,
    lam,
    y,
    inhibition,
    masks,
    sta_noise=None,
    lta_noise=None,
    *,
    periodic=False,
    lateral=None,
):
    """One synchronous tick of Eq. 4 and Eq. 5 (numpy, float STA); returns ``(sta, lta)``.

    ``lam`` is the rate constant (1 free, 0 obstacle), ``y`` the disturbance array,
    ``masks`` the coupling from :func:`coupling_masks` (built with the same ``periodic``).
    ``sta_noise`` is added inside Eq. 4 on free neurons that are active, hear an active
    neighbour or get the disturbance; ``lta_noise`` is added to Eq. 5 on free neurons.
    ``lateral``, if given, is the neighbourhood sum ``sum_k D_k f_k`` over the neighbours
    (the delayed outputs of the cost field, ``core._delays``); by default it is the coupled
    neighbours' outputs now (``masks``), every delay one tick.
    """
    periodic = check_periodic(periodic, sta.shape)
    f = (sta > 0).astype(np.float64)
    if lateral is None:
        lateral = np.zeros_like(sta)
        for j, d in enumerate(moves(sta.ndim)):
            lateral += np.where(masks[j], shifted(f, d, periodic), 0.0)
    drive = lateral - inhibition * f  # sum over N_i of D_k f(x_k)
    z = sta + lam * y + lam * drive
    if sta_noise is not None:
        # circuit noise rides on the neuron's input currents: a silent neighbourhood carries
        # none (else any noise > 0 would fire every idle neuron, f being a step at 0)
        driven = (y > 0) | (f > 0) | (lateral > 0)
        z = z + lam * np.where(driven, sta_noise, 0.0)
    new_sta = np.maximum(z, 0.0)  # G
    new_lta = lta + np.abs((new_sta > 0).astype(np.float64) - f)
    if lta_noise is not None:
        new_lta = new_lta + lam * lta_noise
    return new_sta, new_lta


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
        self._obstacles = obstacles.copy()
        self.cost = check_cost(cost, obstacles)
        self.free = obstacles.copy() if self.cost is None else obstacles & np.isfinite(self.cost)
        self.free.flags.writeable = False
        self.goals = check_goals(goal, obstacles)
        for i, g in enumerate(self.goals):
            check_not_blocked(g, self.free, "goal" if len(self.goals) == 1 else f"goal[{i}]")
        self.goal = self.goals[0]
        self.shape = self.free.shape
        self.ndim = self.free.ndim
        self.kernel = metric_kernel(metric, self.ndim)
        self.max_delay = max_delay(self.kernel, self.cost, self.free)
        self._allowed = np.isfinite(move_costs(self.kernel))
        # the paper's field: every move couples with a delay of one tick
        self._delayed = not (is_chebyshev(self.kernel) and self.max_delay == 1)
        self.inhibition = check_inhibition(inhibition, self.ndim)
        self.disturbance = check_disturbance(disturbance)
        self.sta_noise_bits = check_bits(sta_noise_bits, "sta_noise_bits")
        self.lta_noise_bits = check_bits(lta_noise_bits, "lta_noise_bits")
        self.lta_noise_model = check_choice(lta_noise_model, "lta_noise_model", LTA_NOISE_MODELS)
        self.corner_cutting = check_bool(corner_cutting, "corner_cutting")
        self.periodic = check_periodic(periodic, self.shape)
        self._rng = make_rng(seed)
        self.implementation = self._choose(implementation)
        self._lat = Lattice(self.free, self.periodic, self.corner_cutting)
        self._masks_cache = None
        self._lam_cache = None
        self._start()

    def _start(self) -> None:
        """The field at rest on its map (tick 0)."""
        self.tick = 0
        self._bin = self._compiled_state() if self.implementation == "binary" else None
        if self._bin is None:
            self._y = np.zeros(self.shape)
            for g in self.goals:
                self._y[g] = self.disturbance
            self._sta = np.zeros(self.shape)
            self._lta = np.zeros(self.shape)
            self._reached = np.zeros(self.shape, dtype=bool)
            self._history = OutputHistory(self.shape, self.max_delay) if self._delayed else None
            self._delays_cache = None
        self._lta_noisy = None  # binary path with state LTA noise: float LTA kept per tick
        # after an edit of a noisy field: the noise part of the LTA (lta = clean + this)
        self._noise_part = None

    def _choose(self, implementation) -> str:
        """The implementation to run, and ``warnings`` when the theorem's ``A`` is missing."""
        implementation = check_choice(implementation, "implementation", IMPLEMENTATIONS)
        holds = period_two_holds(self.inhibition, self.disturbance, self.ndim)
        bound = inhibition_bound(self.ndim, self.disturbance)
        binary_ok = holds and self.sta_noise_bits is None
        if implementation == "binary" and not binary_ok:
            raise ValueError(
                f"implementation 'binary' needs inhibition >= {bound:g} (the period-2 bound "
                "3^N - 1 + 2y) and no STA noise"
            )
        self.warnings: list[str] = []
        if not holds:
            where = "below" if self.inhibition < bound else "at (float rounding keeps it on)"
            self.warnings.append(
                f"inhibition: A = {self.inhibition:g} is {where} the period-2 bound "
                f"3^{self.ndim} - 1 + 2y = {bound:g}; neurons can stay on and the LTA "
                "can be wrong"
            )
        if implementation == "auto":
            implementation = "binary" if binary_ok else "reference"
        return implementation

    def _compiled_state(self):
        """The wavefront kernel's state: unit delays, or the bucket queue of delays."""
        if not self._delayed:
            from ._field_binary import BinaryState

            return BinaryState(self._lat, list(self.goals), self.disturbance)
        from ._field_cost import CostState

        pcost = None
        if self.cost is not None:
            pcost = self._lat.pad(np.where(self.free, self.cost, 1.0), fill=1.0)
        else:
            pcost = np.ones(self._lat.size)
        base = move_costs(self.kernel)[self._allowed]
        return CostState(
            self._lat,
            list(self.goals),
            self.disturbance,
            base,
            self._allowed,
            pcost,
            self.max_delay,
        )

    def _lam(self) -> np.ndarray:
        """Rate constants lambda (1.0 free, 0.0 obstacle), built on first use."""
        if self._lam_cache is None:
            self._lam_cache = self.free.astype(np.float64)
        return self._lam_cache

    def _masks(self) -> np.ndarray:
        """Who hears whom: the coupling, minus the moves the metric forbids."""
        if self._masks_cache is None:
            masks = coupling_masks(self.free, self.corner_cutting, periodic=self.periodic)
            masks[~self._allowed] = False
            self._masks_cache = masks
        return self._masks_cache

    def _delays(self) -> np.ndarray:
        if self._delays_cache is None:
            self._delays_cache = delay_arrays(self.kernel, self.cost, self._masks(), self.periodic)
        return self._delays_cache

    # -- state ---------------------------------------------------------------------------
    @property
    def _noisy(self) -> bool:
        """The compiled field carries state LTA noise (its LTA is not the closed form)."""
        return self._lta_noisy is not None or self._noise_part is not None

    @property
    def sta(self) -> np.ndarray:
        """Short-term activity x (float64 of the grid's shape, a copy)."""
        return self._bin.sta() if self._bin is not None else self._sta.copy()

    @property
    def active(self) -> np.ndarray:
        """Outputs f(x) = x > 0 (bool of the grid's shape)."""
        return self._bin.active() if self._bin is not None else self._sta > 0

    @property
    def lta(self) -> np.ndarray:
        """Long-term activity w (float64 of the grid's shape): output toggles, plus state
        noise if any."""
        if self._bin is None:
            return self._lta.copy()
        if self._lta_noisy is not None:
            return self._lta_noisy.copy()
        if self._noise_part is not None:
            return self._bin.lta() + self._noise_part
        return self._bin.lta()

    def active_packed(self) -> tuple[np.ndarray, int]:
        """``(np.packbits(self.active.ravel(), bitorder="little"), active count)``: the
        active map as the stream's frames carry it.  On the wavefront fast path it never
        reads the grid (each cell is packed once, when the wave reaches it), so a big
        field's frame costs a copy of its bits instead of a pass over every cell."""
        if self._bin is not None:
            from ._field_binary import BinaryState

            if type(self._bin) is BinaryState:  # unit delays (not the delays' subclass)
                return self._bin.active_packed()
        active = self.active
        return np.packbits(active.ravel(), bitorder="little"), int(np.count_nonzero(active))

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
        if self._bin is not None and not self._noisy:
            return self._bin.lta_block_max(factor)
        lta = np.maximum(self.lta, 0.0)
        h, w = lta.shape
        hd, wd = -(-h // factor), -(-w // factor)
        padded = np.zeros((hd * factor, wd * factor))
        padded[:h, :w] = lta
        return padded.reshape(hd, factor, wd, factor).max(axis=(1, 3))

    @property
    def reached(self) -> np.ndarray:
        """Neurons that have been active at least once (bool of the grid's shape)."""
        return self._bin.reached() if self._bin is not None else self._reached.copy()

    def has_fired(self, cell) -> bool:
        """Whether the neuron at ``cell`` has been active at least once (cheap)."""
        cell = tuple(cell)
        if self._bin is not None:
            return bool(self._bin.rho[self._lat.index(cell)] >= 0)
        return bool(self._reached[cell])

    # -- dynamics ------------------------------------------------------------------------
    def _noise(self, bits, *, positive=False):
        if bits is None:
            return None
        amp = 2.0 ** (-bits)
        return self._rng.uniform(0.0 if positive else -amp, amp, size=self.shape)

    def step(self) -> None:
        """Advance one synchronous tick of Eq. 4 and Eq. 5."""
        sta_noise = self._noise(self.sta_noise_bits)
        lta_noise = None
        if self.lta_noise_model in STATE_LTA_NOISE_MODELS:
            positive = self.lta_noise_model == "state_positive"
            lta_noise = self._noise(self.lta_noise_bits, positive=positive)
        if self._bin is not None:
            if lta_noise is None:
                self._bin.step()
            elif self._noise_part is not None:  # edited: the clean field plus its noise
                self._bin.step()
                self._noise_part += self._lam() * lta_noise
            else:  # same float operations, in the same order, as reference_step
                if self._lta_noisy is None:
                    self._lta_noisy = np.zeros(self.shape)
                self._bin.step_with_lta_noise(self._lta_noisy, self._lam(), lta_noise)
        else:
            lateral = None
            if self._history is not None:  # conduction delays: what arrives now
                self._history.push(self.tick, self._sta > 0)
                lateral = delayed_lateral(
                    self._history, self.tick, self._masks(), self._delays(), self.periodic
                )
            self._sta, self._lta = reference_step(
                self._sta,
                self._lta,
                self._lam(),
                self._y,
                self.inhibition,
                self._masks(),
                sta_noise,
                lta_noise,
                periodic=self.periodic,
                lateral=lateral,
            )
            self._reached |= self._sta > 0
        self.tick += 1

    def run(self, ticks: int) -> None:
        """Advance ``ticks`` ticks."""
        for _ in range(int(ticks)):
            self.step()

    def is_active(self, cell) -> bool:
        """Whether the neuron at ``cell`` is active now."""
        cell = tuple(cell)
        if self._bin is not None:
            return self._bin.is_active(self._lat.index(cell))
        return bool(self._sta[cell] > 0)

    def tick_limit(self) -> int:
        """The default tick budget of :meth:`run_until_active`."""
        return tick_limit(self._lat.n_free, self.max_delay)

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
                sources = self._lat.indices(self.goals)
                allowed = None if self._allowed.all() else self._allowed
                hops = hops_field(self._lat, sources, allowed)
                if hops[cell] < 0:
                    return False
            max_ticks = self.tick_limit()
        else:
            max_ticks = check_int(max_ticks, "max_ticks", minimum=0)
        if self._bin is not None and self.lta_noise_bits is None:
            self._bin.run_until(self._lat.index(cell), max_ticks)
            self.tick = self._bin.tick
            return self.is_active(cell)
        for _ in range(max_ticks):
            self.step()
            if self.is_active(cell):
                return True
        return False

    # -- a changing map (core._field_living) ------------------------------------------
    @property
    def settled(self) -> bool:
        """Whether the field is the exact field of its map again after :meth:`edit`
        (``lta = max(0, tick - D)``); always True for a field never edited."""
        return True if self._bin is None else self._bin.settled

    @property
    def quiet(self) -> bool:
        """Whether the wave can bring nothing new: settled, no wavefront left (so a neuron
        that has not fired never will).  Only the compiled field knows; the reference
        implementation answers False."""
        if self._bin is None or self.tick == 0:
            return False
        b = self._bin
        if self._delayed:
            return not b.living and int(b.queued[0]) == 0
        return not b.living and b.span[0] == b.span[1]

    def lta_at(self, cell) -> float:
        """The LTA of one neuron (cheap: no copy of the field)."""
        cell = tuple(cell)
        if self._bin is not None and self._lta_noisy is None:
            r = int(self._bin.rho[self._lat.index(cell)])
            clean = float(self.tick - r) if 0 <= r < self.tick else 0.0
            return clean if self._noise_part is None else clean + float(self._noise_part[cell])
        if self._bin is not None:
            return float(self._lta_noisy[cell])
        return float(self._lta[cell])

    def climb(self, cell, *, avoid=None, aside=False):
        """The controller's step (generalised Eq. 7, ``core._controller``, without selection
        noise): the coupled neighbour ``m`` with the highest ``w_m - c(cell, m)`` (``c`` =
        the move's cost times ``cost[m]``), if that beats waiting (``w - `` the cheapest
        move), ties to the first in move order; None when there is none (not reached yet,
        or a goal).  With unit costs: the neighbour with the highest LTA, if higher than
        ``cell``'s own.  Each step climbs the LTA strictly, and on a settled field it is a
        step of a cheapest way (``w_m - c = w`` exactly there).

        ``avoid`` (a set of cells, tuples) names cells not to step on (where a moving
        obstacle will be); ``aside=True`` takes the best coupled neighbour not avoided even
        if its LTA is not higher (stepping out of a mover's way)."""
        cell = tuple(int(v) for v in cell)
        lat = self._lat
        p = lat.index(cell)
        best, here = None, self.lta_at(cell)
        if here <= 0.0 and not aside:
            return None
        base = move_costs(self.kernel)
        top = -np.inf if aside else here - float(base[self._allowed].min())
        for j, d in enumerate(moves(self.ndim)):
            if not self._allowed[j]:
                continue
            q = p + int(lat.offsets[j])
            if not lat.pfree[q]:
                continue
            sides = lat.side_offsets[lat.side_start[j] : lat.side_start[j + 1]]
            if not all(lat.pfree[p + int(s)] for s in sides):
                continue
            m = tuple(
                (v + dv) % n if wrap else v + dv
                for v, dv, n, wrap in zip(cell, d, self.shape, self.periodic, strict=True)
            )
            if avoid is not None and m in avoid:
                continue
            step = float(base[j]) * (1.0 if self.cost is None else float(self.cost[m]))
            value = self.lta_at(m) - step
            if value > top:
                best, top = m, value
        return best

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
        obstacles = self._obstacles if free is None else check_free(free)
        if obstacles.shape != self.shape:
            raise ValueError(f"free must have shape {self.shape}, got {obstacles.shape}")
        cost = self.cost if cost is None else check_cost(cost, obstacles)
        new_free = obstacles if cost is None else obstacles & np.isfinite(cost)
        goals = self.goals if goal is None else check_goals(goal, obstacles)
        for i, g in enumerate(goals):
            check_not_blocked(g, new_free, "goal" if len(goals) == 1 else f"goal[{i}]")
        longest = max_delay(self.kernel, cost, new_free)  # refuses what it cannot realise
        new_free = new_free.copy()
        new_free.flags.writeable = False
        self._obstacles = obstacles.copy()
        self.cost = cost
        self.free = new_free
        self.goals = goals
        self.goal = goals[0]
        self.max_delay = longest
        self._lat = Lattice(self.free, self.periodic, self.corner_cutting)
        self._masks_cache = None
        self._lam_cache = None
        delayed = not (is_chebyshev(self.kernel) and longest == 1)
        if self._bin is None or self.tick == 0:  # at tick 0 the new map's field is at rest
            self._delayed = delayed
            self._start()
            return self.tick == 0 and self._bin is not None
        if self._lta_noisy is not None:  # from now on: the clean field plus its noise
            self._noise_part = self._lta_noisy - self._bin.lta()
            self._lta_noisy = None
        from ._field_cost import CostState

        if type(self._bin) is not CostState and not delayed:
            self._bin.edit(self._lat, list(goals))
        else:
            pcost = self._lat.pad(
                np.ones(self.shape) if cost is None else np.where(self.free, cost, 1.0), fill=1.0
            )
            pending = None
            if type(self._bin) is not CostState:  # the first delay longer than one tick
                base = move_costs(self.kernel)[self._allowed]
                self._bin, pending = CostState.from_unit(self._bin, base, self._allowed, longest)
            self._bin.edit(self._lat, list(goals), pcost, longest, pending)
            self._delayed = True
        if self._noise_part is not None:  # re-initialised neurons: w = 0, noise and all
            lat = self._lat
            inverse = np.full(lat.size, -1, dtype=np.int64)
            inverse[lat.view(np.arange(lat.size)).ravel()] = np.arange(self.free.size)
            flat = self._noise_part.reshape(-1)
            flat[inverse[self._bin.last_purged]] = 0.0
            self._noise_part[~self.free] = 0.0
        return True

    def lta_padded(self):
        """``(lattice, flat padded LTA)`` for the engines (the binary path avoids a copy)."""
        if self._bin is not None and not self._noisy:
            return self._lat, self._bin.lta_padded()
        flat = np.zeros(self._lat.size)
        flat.reshape(self._lat.pshape)[self._lat.interior] = self.lta
        return self._lat, flat
