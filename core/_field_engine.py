"""What a :class:`~core.NeuralField` asks of the engine that runs it: one small interface,
two implementations, chosen once when the field is made.

* :class:`~core._field_reference.ReferenceEngine` (``implementation="reference"``): the
  numpy transcription of Eq. 4-5, every neuron every tick, with any noise and any ``A``;
* :class:`~core._field_wave.WaveEngine` (``implementation="binary"``): the compiled
  wavefront kernels, exact when every reached neuron keeps period 2 and there is no STA
  noise; it follows an edited map in place (``core._field_living``).

An engine holds the field's state on one :class:`~core._field_map.FieldMap` (never the
field itself, so a dropped field is freed at once) and reads its per-tick noise from a
:class:`TickNoise`.  The methods below that have a body are the defaults, written from
the grids; an engine overrides them when it knows a cheaper way.
"""

from __future__ import annotations

import abc

import numpy as np

from ._constants import STATE_LTA_NOISE_MODELS
from ._field_map import FieldMap


class TickNoise:
    """The noise a field draws each tick: zero-mean uniform ``U[-2**-bits, 2**-bits]`` on
    the STA, and on the LTA in the ``"state"`` models (``U[0, 2**-bits]`` for
    ``"state_positive"``), in that order, from one generator; ``None`` where there is none."""

    def __init__(self, rng, shape, sta_bits, lta_bits, lta_model):
        self.rng = rng
        self.shape = shape
        self.sta_bits = sta_bits
        self.lta_bits = lta_bits
        self.lta_model = lta_model

    def _draw(self, bits, *, positive=False):
        if bits is None:
            return None
        amp = 2.0 ** (-bits)
        return self.rng.uniform(0.0 if positive else -amp, amp, size=self.shape)

    def draw(self) -> tuple[np.ndarray | None, np.ndarray | None]:
        """``(sta_noise, lta_noise)`` for one tick."""
        sta = self._draw(self.sta_bits)
        lta = None
        if self.lta_model in STATE_LTA_NOISE_MODELS:
            lta = self._draw(self.lta_bits, positive=self.lta_model == "state_positive")
        return sta, lta


class FieldEngine(abc.ABC):
    """The interface (see the module docstring).  ``tick`` is the ticks run on the map;
    an engine is made as ``Engine(fmap, disturbance, inhibition)``."""

    #: the ``NeuralField.implementation`` this engine is
    name = ""
    tick: int

    # -- reading the state -----------------------------------------------------------------
    @abc.abstractmethod
    def sta(self) -> np.ndarray: ...

    @abc.abstractmethod
    def active(self) -> np.ndarray: ...

    @abc.abstractmethod
    def lta(self) -> np.ndarray: ...

    @abc.abstractmethod
    def reached(self) -> np.ndarray: ...

    @abc.abstractmethod
    def is_active(self, cell: tuple[int, ...]) -> bool: ...

    @abc.abstractmethod
    def has_fired(self, cell: tuple[int, ...]) -> bool: ...

    @abc.abstractmethod
    def lta_at(self, cell: tuple[int, ...]) -> float: ...

    def active_packed(self) -> tuple[np.ndarray, int]:
        active = self.active()
        return np.packbits(active.ravel(), bitorder="little"), int(np.count_nonzero(active))

    def lta_block_max(self, factor: int) -> np.ndarray:
        lta = np.maximum(self.lta(), 0.0)
        h, w = lta.shape
        hd, wd = -(-h // factor), -(-w // factor)
        padded = np.zeros((hd * factor, wd * factor))
        padded[:h, :w] = lta
        return padded.reshape(hd, factor, wd, factor).max(axis=(1, 3))

    def lta_padded(self, fmap: FieldMap) -> np.ndarray:
        """The LTA on ``fmap``'s flat padded layout (ghost values meaningless)."""
        lat = fmap.lat
        flat = np.zeros(lat.size)
        flat.reshape(lat.pshape)[lat.interior] = self.lta()
        return flat

    @property
    def settled(self) -> bool:
        """Whether the state is its map's exact field (after an edit it may not be yet)."""
        return True

    @property
    def quiet(self) -> bool:
        """Whether the wave can bring nothing new (only the compiled engine knows)."""
        return False

    @property
    def purged(self) -> int:
        """The neurons the last edit followed in place re-initialised (0 if none)."""
        return 0

    # -- running -----------------------------------------------------------------------------
    @abc.abstractmethod
    def step(self, sta_noise: np.ndarray | None, lta_noise: np.ndarray | None) -> None:
        """One synchronous tick of Eq. 4 and Eq. 5 with this tick's noise."""

    def run_until_active(self, cell, max_ticks: int, noise: TickNoise) -> bool:
        """Tick until ``cell`` is active, at most ``max_ticks`` times; whether it is."""
        for _ in range(max_ticks):
            self.step(*noise.draw())
            if self.is_active(cell):
                return True
        return False

    def edit(self, fmap: FieldMap) -> bool:
        """Go on on the map ``fmap`` in place if the engine can; returns whether it did (if
        not, the field starts a new engine on ``fmap``)."""
        return False
