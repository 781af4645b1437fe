"""The compiled engine of ``NeuralField(implementation="binary")``: the wavefront kernels,
exact when every reached neuron keeps period 2 and there is no STA noise.

The kernel's state is ``rho`` on the padded lattice (``core._field_binary`` for unit
delays, ``core._field_cost``'s bucket queue for conduction delays; a first edit that
needs a delay longer than one tick hands the unit state over to the delayed one).  Both
follow an edited map in place (``core._field_living``).  State LTA noise is kept beside
the clean closed form: as the float LTA itself until the first edit (the reference's
float operations, in its order), then as the noise part of it (``lta = clean + noise``),
a re-initialised neuron's noise starting again from 0.
"""

from __future__ import annotations

import numpy as np

from ._field_binary import BinaryState
from ._field_cost import CostState
from ._field_engine import FieldEngine, TickNoise
from ._field_map import FieldMap

__all__ = ["WaveEngine"]


def kernel_state(fmap: FieldMap, disturbance: float) -> BinaryState:
    """The wavefront kernel's state at rest on ``fmap``: unit delays, or the bucket queue."""
    goals = list(fmap.goals)
    if not fmap.delayed:
        return BinaryState(fmap.lat, goals, disturbance)
    pcost = fmap.pcost()
    return CostState(fmap.lat, goals, disturbance, fmap.base, fmap.allowed, pcost, fmap.max_delay)


class WaveEngine(FieldEngine):
    """The wavefront kernels behind the :class:`~core._field_engine.FieldEngine` interface
    (module docstring)."""

    name = "binary"

    def __init__(self, fmap: FieldMap, disturbance: float, inhibition: float):
        self.disturbance = disturbance
        self._rest(fmap)

    def _rest(self, fmap: FieldMap) -> None:
        """The field at rest on ``fmap`` (tick 0)."""
        self.map = fmap
        self.state = kernel_state(fmap, self.disturbance)
        self._lta_noisy = None  # state LTA noise before any edit: the float LTA, per tick
        self._noise_part = None  # after an edit of a noisy field: lta = clean + this

    @property
    def tick(self) -> int:
        return self.state.tick

    @property
    def _noisy(self) -> bool:
        """The LTA carries state noise (it is not the closed form)."""
        return self._lta_noisy is not None or self._noise_part is not None

    # -- reading the state -----------------------------------------------------------------
    def sta(self) -> np.ndarray:
        return self.state.sta()

    def active(self) -> np.ndarray:
        return self.state.active()

    def lta(self) -> np.ndarray:
        if self._lta_noisy is not None:
            return self._lta_noisy.copy()
        if self._noise_part is not None:
            return self.state.lta() + self._noise_part
        return self.state.lta()

    def reached(self) -> np.ndarray:
        return self.state.reached()

    def is_active(self, cell) -> bool:
        return self.state.is_active(self.map.lat.index(cell))

    def has_fired(self, cell) -> bool:
        return bool(self.state.rho[self.map.lat.index(cell)] >= 0)

    def lta_at(self, cell) -> float:
        if self._lta_noisy is not None:
            return float(self._lta_noisy[cell])
        r = int(self.state.rho[self.map.lat.index(cell)])
        tick = self.state.tick
        clean = float(tick - r) if 0 <= r < tick else 0.0
        return clean if self._noise_part is None else clean + float(self._noise_part[cell])

    def active_packed(self) -> tuple[np.ndarray, int]:
        return self.state.active_packed()

    def lta_block_max(self, factor: int) -> np.ndarray:
        if self._noisy:
            return super().lta_block_max(factor)
        return self.state.lta_block_max(factor)

    def lta_padded(self, fmap: FieldMap) -> np.ndarray:
        if self._noisy:
            return super().lta_padded(fmap)
        return self.state.lta_padded()

    @property
    def settled(self) -> bool:
        return self.state.settled

    @property
    def quiet(self) -> bool:
        return self.state.tick != 0 and self.state.quiet

    @property
    def purged(self) -> int:
        return self.state.purged

    # -- running -----------------------------------------------------------------------------
    def step(self, sta_noise, lta_noise) -> None:
        # (no STA noise here: NeuralField picks the reference for it)
        if lta_noise is None:
            self.state.step()
        elif self._noise_part is not None:  # edited: the clean field plus its noise
            self.state.step()
            self._noise_part += self.map.lam * lta_noise
        else:  # same float operations, in the same order, as reference_step
            if self._lta_noisy is None:
                self._lta_noisy = np.zeros(self.map.shape)
            self.state.step_with_lta_noise(self._lta_noisy, self.map.lam, lta_noise)

    def run_until_active(self, cell, max_ticks: int, noise: TickNoise) -> bool:
        if noise.lta_bits is not None:  # a draw every tick
            return super().run_until_active(cell, max_ticks, noise)
        self.state.run_until(self.map.lat.index(cell), max_ticks)  # jumps the quiet stretches
        return self.is_active(cell)

    def edit(self, fmap: FieldMap) -> bool:
        if self.state.tick == 0:  # at tick 0 the new map's field is at rest
            self._rest(fmap)
            return True
        self.map = fmap
        if self._lta_noisy is not None:  # from now on: the clean field plus its noise
            self._noise_part = self._lta_noisy - self.state.lta()
            self._lta_noisy = None
        lat, goals, state = fmap.lat, list(fmap.goals), self.state
        if not (fmap.delayed or state.delays):
            state.edit(lat, goals)
        else:
            pending = None
            if not state.delays:  # the first delay longer than one tick: hand the state over
                state, pending = CostState.from_unit(state, fmap.base, fmap.allowed, fmap.max_delay)
            state.edit(lat, goals, fmap.pcost(), fmap.max_delay, pending)
            self.state = state
        if self._noise_part is not None:  # re-initialised neurons: w = 0, noise and all
            inverse = np.full(lat.size, -1, dtype=np.int64)
            inverse[lat.view(np.arange(lat.size)).ravel()] = np.arange(fmap.free.size)
            flat = self._noise_part.reshape(-1)
            flat[inverse[state.last_purged]] = 0.0
            self._noise_part[~fmap.free] = 0.0
        return True
