"""The field as an analog circuit would run it: threshold, ungated noise, mismatch, registers.

Eq. 4-5 (``NeuralField``) are an ideal circuit. A physical one adds four things, each a
keyword here (2-D grids, ``(row, col)`` with (0, 0) at the top-left):

- **threshold** ``theta > 0``: a neuron is active when ``x > theta`` (the ideal ``f``
  switches at 0, which leaves no margin against any noise);
- **ungated noise**: ``eta ~ U[-a, a]``, ``a = 2**-noise_bits`` in units of one coupling
  current, enters every free neuron's input at every tick whether a current flows or
  not, so a silent neuron integrates it and can fire spontaneously (``NeuralField``'s
  ``sta_noise_bits`` only rides on currents that flow);
- **device mismatch**: every neuron's ``A``, every synapse ``D_kl``, the goal's ``y`` and
  every free neuron's rate ``lambda`` is drawn once as ``nominal * (1 + spread * e)``,
  ``e ~ N(0, 1)``, clipped at 0 (obstacles keep ``lambda = 0``);
- **finite registers**: after every tick ``x`` is rounded to the nearest of
  ``2**sta_bits`` levels over ``[0, sta_full_scale]`` and ``w`` to the nearest of
  ``2**lta_bits`` levels over ``[0, lta_full_scale]`` (clipped at full scale). By default
  the LTA register has one level per toggle (full scale ``2**lta_bits - 1``): a saturating
  toggle counter. With another full scale a toggle adds ``round(1 / step)`` steps, so
  the register counts only while its step is below 2.

A tick, with ``f = x > theta`` and ``Q`` the register's rounding::

    x+ = Q(G((1 - leak) x + lam y + lam (sum_kl D_kl f_kl - A f) + lam eta))
    w+ = Q(w + |f(x+) - f(x)|)

With ``spread=0``, no noise, ``leak=0``, unbounded registers (``None`` bits) and
``0 < theta < min(1, y)`` this is Eq. 4-5 exactly, float for float (tested against
``reference_step``).
"""

from __future__ import annotations

import functools
import numbers

import numba
import numpy as np

from ._coupling import coupling_masks
from ._field import tick_limit
from ._metrics import MOVES
from ._validate import check_bits, check_bool, check_cell, check_free_2d, check_real, make_rng

_MOVE_ARRAY = np.array(MOVES, dtype=np.int64)  # d_row, d_col of the 8 couplings


_NO_NOISE = np.zeros((0, 0))


@numba.njit(cache=True, nogil=True)
def _input(x, f, coupling, inhibition, rate, y, noise, leak):
    """Eq. 4 before G: ``(1 - leak) x + lam y + lam (sum D f - A f) [+ lam eta]``.

    The sums run in ``MOVES`` order and every term in ``reference_step``'s order, so the
    ideal circuit rounds exactly as Eq. 4 does.
    """
    h, w = x.shape
    z = np.empty((h, w))
    noisy = noise.shape[0] > 0
    for i in range(h):
        for j in range(w):
            lateral = 0.0
            for k in range(8):
                ni = i + _MOVE_ARRAY[k, 0]
                nj = j + _MOVE_ARRAY[k, 1]
                if 0 <= ni < h and 0 <= nj < w:
                    lateral += coupling[k, i, j] * f[ni, nj]
            drive = lateral - inhibition[i, j] * f[i, j]
            xi = x[i, j] if leak == 0.0 else (1.0 - leak) * x[i, j]
            v = xi + rate[i, j] * y[i, j] + rate[i, j] * drive
            if noisy:
                v = v + rate[i, j] * noise[i, j]
            z[i, j] = v
    return z


@numba.njit(cache=True, nogil=True)
def _tick(sta, lta, first, tick, coupling, inhibition, rate, y, u, noise, leak, threshold, regs):
    """One whole tick in place, the float operations of ``AnalogField.reference_step``.

    ``regs = (sta step, sta full scale, lta step, lta full scale)``, a step ``<= 0`` for an
    exact register; the clips and the rounding are numpy's (``np.clip`` = max then min,
    ``np.round`` = ``rint``), so the two agree float for float.  The noise is
    ``noise[0] + noise[1] * u`` (``u`` the stream's doubles: numpy's ``uniform``).  Only the
    neighbours of active neurons sum their couplings: with outputs 0 or 1 and weights
    >= 0 the skipped terms are ``+0.0``, which leave the sum as it is; a neuron of rate 0
    (an obstacle) is skipped: its ``x`` and ``w`` stay exactly 0.
    """
    h, w = sta.shape
    f = np.zeros((h + 2, w + 2))  # outputs, padded with silent neurons
    near = np.zeros((h + 2, w + 2), dtype=np.bool_)  # some neighbour (or itself) active
    for i in range(h):
        for j in range(w):
            if sta[i, j] > threshold:
                f[i + 1, j + 1] = 1.0
                for a in range(3):
                    for b in range(3):
                        near[i + a, j + b] = True
    noisy = u.shape[0] > 0
    low, span = noise[0], noise[1]
    sta_step, sta_fs, lta_step, lta_fs = regs[0], regs[1], regs[2], regs[3]
    for i in range(h):
        for j in range(w):
            if rate[i, j] == 0.0:  # x = 0 + 0 y + 0 drive (+ 0 noise) = 0 for ever
                continue
            lateral = 0.0
            if near[i + 1, j + 1]:
                for k in range(8):
                    if f[i + 1 + _MOVE_ARRAY[k, 0], j + 1 + _MOVE_ARRAY[k, 1]] > 0.0:
                        lateral += coupling[k, i, j]
            fi = f[i + 1, j + 1]
            drive = lateral - inhibition[i, j] * fi
            xi = sta[i, j] if leak == 0.0 else (1.0 - leak) * sta[i, j]
            v = xi + rate[i, j] * y[i, j] + rate[i, j] * drive
            if noisy:
                v = v + rate[i, j] * (low + span * u[i, j])
            if not (v >= 0.0 or np.isnan(v)):  # np.maximum(v, 0.0)
                v = 0.0
            if sta_step > 0.0:
                v = np.rint(v / sta_step) * sta_step
                v = v if v > 0.0 else 0.0
                v = v if v < sta_fs else sta_fs
            sta[i, j] = v
            on = 1.0 if v > threshold else 0.0
            c = lta[i, j] + abs(on - fi)
            if lta_step > 0.0:
                c = np.rint(c / lta_step) * lta_step
                c = c if c > 0.0 else 0.0
                c = c if c < lta_fs else lta_fs
            lta[i, j] = c
            if on > 0.0 and first[i, j] < 0:
                first[i, j] = tick + 1


@functools.lru_cache(maxsize=8)
def _seeded_normals(seed: int, shape: tuple) -> tuple:
    return tuple(a for a in _draw_normals(np.random.default_rng(seed), shape))


def _draw_normals(device, shape: tuple) -> tuple:
    """The device's standard normals, in draw order: ``A``, ``D_kl``, ``y``, ``lambda``."""
    out = (
        device.standard_normal(shape),
        device.standard_normal((8, *shape)),
        device.standard_normal(()),
        device.standard_normal(shape),
    )
    for a in out:
        a.setflags(write=False)
    return out


def _device_normals(mismatch_seed, shape: tuple) -> tuple:
    """The normals of a device: one draw per integer seed and shape, kept (a sweep builds
    the same device at many spreads), a fresh draw for a Generator or ``None``."""
    if isinstance(mismatch_seed, numbers.Integral) and not isinstance(mismatch_seed, bool):
        return _seeded_normals(int(mismatch_seed), tuple(shape))
    return _draw_normals(make_rng(mismatch_seed, "mismatch_seed"), tuple(shape))


def _check_register_bits(value, name: str) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be None or an integer >= 1, got {value!r}")
    if not 1 <= int(value) <= 52:
        raise ValueError(f"{name} must be in [1, 52] (levels 2**bits), got {value!r}")
    return int(value)


def _positive(value, name: str) -> float:
    v = check_real(value, name)
    if v <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def quantize(values: np.ndarray, bits: int | None, full_scale: float) -> np.ndarray:
    """Round ``values`` to the nearest of ``2**bits`` levels over ``[0, full_scale]``.

    ``bits=None`` is an unbounded, exact register (``values`` unchanged).

    >>> quantize(np.array([0.2, 0.5, 1.4, 9.0]), 2, 3.0).tolist()
    [0.0, 0.0, 1.0, 3.0]
    """
    if bits is None:
        return values
    step = full_scale / (2**bits - 1)
    return np.clip(np.round(values / step) * step, 0.0, full_scale)


class AnalogField:
    """A cooperative neural field with a threshold, ungated noise, mismatch and registers.

    Parameters
    ----------
    free : (H, W) bool ndarray
        ``True`` = free space (nominal ``lambda = 1``), ``False`` = obstacle (``0``).
    goal : (int, int)
        The neuron receiving the disturbance ``y`` every tick.
    inhibition, disturbance : float
        Nominal ``A > 0`` and ``y`` in (0, 1].
    threshold : float
        ``theta > 0``: active means ``x > theta``.
    noise_bits : float or None
        Ungated input noise ``U[-2**-bits, 2**-bits]`` (coupling-current units) on every
        free neuron at every tick; ``None`` = none.
    spread : float
        Relative standard deviation of the mismatch of ``A``, ``D_kl``, ``y``, ``lambda``.
    leak : float
        Fraction of ``x`` lost per tick, in [0, 1) (Eq. 4 has none).
    sta_bits, lta_bits : int or None
        Register resolution (``2**bits`` levels); ``None`` = exact.
    sta_full_scale, lta_full_scale : float or None
        Register ranges; default ``3**2 - 1 + 2y`` (the period-2 bound, above the largest
        ``x = 8 + y`` of the ideal field) and ``2**lta_bits - 1`` toggles (one level each).
    corner_cutting : bool
        When false a diagonal coupling needs both orthogonally adjacent cells free.
    seed, mismatch_seed : None, int or numpy Generator
        Source of the noise, and of the device (the mismatch draw). The draw is
        ``spread * e`` with ``e`` fixed by ``mismatch_seed``, so one device seen at several
        spreads differs only in scale.

    Attributes
    ----------
    tick : int
    rate, inhibition_map : (H, W) float64 ndarray
        Each neuron's drawn ``lambda`` and ``A``.
    coupling : (8, H, W) float64 ndarray
        ``coupling[k, i, j]``: drawn weight of neuron ``(i, j)``'s synapse from its
        neighbour ``(i, j) + MOVES[k]`` (0 where not coupled).
    goal_disturbance : float
        The goal's drawn ``y``.

    Examples
    --------
    >>> field = AnalogField(np.ones((1, 3), dtype=bool), goal=(0, 0))
    >>> field.run_until_active((0, 2))
    True
    >>> field.tick, field.lta.tolist()
    (3, [[3.0, 2.0, 1.0]])
    """

    def __init__(
        self,
        free,
        goal,
        *,
        inhibition=18.0,
        disturbance=1.0,
        threshold=0.5,
        noise_bits=None,
        spread=0.0,
        leak=0.0,
        sta_bits=None,
        lta_bits=None,
        sta_full_scale=None,
        lta_full_scale=None,
        corner_cutting=True,
        seed=None,
        mismatch_seed=None,
    ):
        free = np.asarray(free)
        if free.ndim != 2:
            raise ValueError(f"free must be a 2-D array, got shape {free.shape}")
        self.free = check_free_2d(free).copy()
        self.free.flags.writeable = False
        self.goal = check_cell(goal, self.free, "goal")
        self.shape = self.free.shape
        nominal_a = _positive(inhibition, "inhibition")
        y = check_real(disturbance, "disturbance")
        if not 0 < y <= 1:
            raise ValueError(f"disturbance must be in (0, 1], got {disturbance!r}")
        self.threshold = _positive(threshold, "threshold")
        self.noise_bits = check_bits(noise_bits, "noise_bits")
        self.spread = check_real(spread, "spread")
        if self.spread < 0:
            raise ValueError(f"spread must be >= 0, got {spread!r}")
        self.leak = check_real(leak, "leak")
        if not 0 <= self.leak < 1:
            raise ValueError(f"leak must be in [0, 1), got {leak!r}")
        self.sta_bits = _check_register_bits(sta_bits, "sta_bits")
        self.lta_bits = _check_register_bits(lta_bits, "lta_bits")
        self.sta_full_scale = (
            8.0 + 2.0 * y if sta_full_scale is None else _positive(sta_full_scale, "sta_full_scale")
        )
        if lta_full_scale is not None:
            self.lta_full_scale = _positive(lta_full_scale, "lta_full_scale")
        else:  # one level per toggle (unused by an exact register)
            self.lta_full_scale = float(2 ** (self.lta_bits or 1) - 1)
        corner_cutting = check_bool(corner_cutting, "corner_cutting")
        self._rng = make_rng(seed)
        make_rng(mismatch_seed, "mismatch_seed")  # checks it
        e_a, e_d, e_y, e_rate = _device_normals(mismatch_seed, self.shape)

        def draw(nominal, e):
            # ones exactly when spread = 0, so the ideal circuit is Eq. 4 float for float
            return np.maximum(nominal * (1.0 + self.spread * e), 0.0)

        masks = coupling_masks(self.free, corner_cutting)
        self.inhibition_map = draw(nominal_a, e_a)
        self.coupling = np.where(masks, draw(1.0, e_d), 0.0)
        self.goal_disturbance = float(draw(y, e_y))
        self.rate = np.where(self.free, draw(1.0, e_rate), 0.0)
        self._y = np.zeros(self.shape)
        self._y[self.goal] = self.goal_disturbance
        self._sta = np.zeros(self.shape)
        self._lta = np.zeros(self.shape)
        self._first = np.full(self.shape, -1, dtype=np.int64)
        self.tick = 0
        self._u = None  # the noise draw's buffer

        def step_of(bits, full_scale):
            return -1.0 if bits is None else full_scale / (2**bits - 1)

        self._regs = np.array(
            [
                step_of(self.sta_bits, self.sta_full_scale),
                self.sta_full_scale,
                step_of(self.lta_bits, self.lta_full_scale),
                self.lta_full_scale,
            ]
        )

    @property
    def sta(self) -> np.ndarray:
        """Short-term activity x (float64 (H, W), a copy)."""
        return self._sta.copy()

    @property
    def active(self) -> np.ndarray:
        """Outputs ``x > theta`` (bool (H, W))."""
        return self._sta > self.threshold

    @property
    def lta(self) -> np.ndarray:
        """Long-term activity w as the LTA register holds it (float64 (H, W), a copy)."""
        return self._lta.copy()

    @property
    def first_active(self) -> np.ndarray:
        """Tick at which each neuron first fired (int64 (H, W), -1 = never)."""
        return self._first.copy()

    def _noise(self) -> np.ndarray:
        if self.noise_bits is None:
            return _NO_NOISE
        amp = 2.0 ** (-self.noise_bits)
        return self._rng.uniform(-amp, amp, size=self.shape)

    def step(self) -> None:
        """Advance one synchronous tick (see the module docstring): one compiled pass,
        float for float :meth:`reference_step`."""
        u, noise = _NO_NOISE, np.zeros(2)
        if self.noise_bits is not None:  # uniform(-amp, amp) is -amp + 2 amp * random()
            amp = 2.0 ** (-self.noise_bits)
            if self._u is None:
                self._u = np.empty(self.shape)
            u, noise = self._rng.random(out=self._u), np.array([-amp, amp - -amp])
        _tick(
            self._sta,
            self._lta,
            self._first,
            self.tick,
            self.coupling,
            self.inhibition_map,
            self.rate,
            self._y,
            u,
            noise,
            self.leak,
            self.threshold,
            self._regs,
        )
        self.tick += 1

    def reference_step(self) -> None:
        """:meth:`step` in numpy, one operation at a time (the reference it is tested on)."""
        f = (self._sta > self.threshold).astype(np.float64)
        noise = self._noise()
        z = _input(
            self._sta, f, self.coupling, self.inhibition_map, self.rate, self._y, noise, self.leak
        )
        self._sta = quantize(np.maximum(z, 0.0), self.sta_bits, self.sta_full_scale)
        on = self._sta > self.threshold
        self._lta = quantize(
            self._lta + np.abs(on.astype(np.float64) - f), self.lta_bits, self.lta_full_scale
        )
        self.tick += 1
        self._first[on & (self._first < 0)] = self.tick

    def run_until_active(self, cell, max_ticks=None) -> bool:
        """Tick until the neuron at ``cell`` is active (the paper's stop rule).

        Returns ``True`` at once if it already is; ``False`` after ``max_ticks`` ticks
        without it (default ``core._field.tick_limit``: ``4 * free cells + 16``).
        """
        r, c = check_cell(cell, self.free, "cell")
        limit = tick_limit(int(self.free.sum())) if max_ticks is None else max_ticks
        if isinstance(limit, bool) or not isinstance(limit, numbers.Integral) or limit < 0:
            raise ValueError(f"max_ticks must be an integer >= 0, got {max_ticks!r}")
        for _ in range(int(limit)):
            if self._sta[r, c] > self.threshold:
                return True
            self.step()
        return bool(self._sta[r, c] > self.threshold)


def climb(lta, free, goal, start, *, max_steps=None):
    """The robot's Eq. 7 ascent (argmax over the 3 x 3 block) of a given LTA.

    From each cell the robot moves to the neighbour with the largest LTA (the first in
    ``MOVES`` order on a tie) and stops on the goal or on a cell whose LTA is ``>=``
    every neighbour's - the controller's rule for the chebyshev metric, on any LTA.

    Parameters
    ----------
    lta : (H, W) float ndarray
    free : (H, W) bool ndarray
    goal, start : (int, int)
    max_steps : int or None
        Step limit (default ``10 * free cells``).

    Returns
    -------
    path : (k, 2) int64 ndarray
        Visited cells from ``start`` to where the robot stopped.
    reached : bool
        It stopped on the goal.

    >>> free = np.ones((1, 3), dtype=bool)
    >>> path, reached = climb(np.array([[3.0, 2.0, 1.0]]), free, (0, 0), (0, 2))
    >>> path.tolist(), reached
    ([[0, 2], [0, 1], [0, 0]], True)
    """
    free = np.asarray(free)
    if free.ndim != 2:
        raise ValueError(f"free must be a 2-D array, got shape {free.shape}")
    free = check_free_2d(free)
    goal = check_cell(goal, free, "goal")
    start = check_cell(start, free, "start")
    lta = np.asarray(lta, dtype=np.float64)
    if lta.shape != free.shape:
        raise ValueError(f"lta must have the shape of free {free.shape}, got {lta.shape}")
    steps = 10 * int(free.sum()) if max_steps is None else int(max_steps)
    h, w = free.shape
    cell, path = start, [start]
    for _ in range(steps):
        if cell == goal:
            break
        best, best_w = None, lta[cell]
        for dr, dc in MOVES:
            r, c = cell[0] + dr, cell[1] + dc
            if 0 <= r < h and 0 <= c < w and free[r, c] and lta[r, c] > best_w:
                best, best_w = (r, c), lta[r, c]
        if best is None:  # a spurious maximum: nothing uphill
            break
        cell = best
        path.append(cell)
    return np.array(path, dtype=np.int64), cell == goal
