"""The numpy reference of the field: Eq. 4 (STA) and Eq. 5 (LTA), synchronous
(docs/design.md §1), and the engine of ``NeuralField(implementation="reference")``.

``reference_step`` is the literal numpy transcription of the two equations and the
reference every fast path is tested against.  Grids of any ndim >= 1; the neighbourhood
is the ``3**ndim - 1`` Moore cells, wrapped on periodic axes.
"""

from __future__ import annotations

import numpy as np

from ._coupling import shifted
from ._delays import OutputHistory, delayed_lateral
from ._field_engine import FieldEngine
from ._field_map import FieldMap
from ._lattice import check_periodic, moves

__all__ = ["ReferenceEngine", "reference_step"]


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


class ReferenceEngine(FieldEngine):
    """Every neuron every tick (:func:`reference_step`), with conduction delays through an
    output history (``core._delays``); any noise, any ``A``.  It keeps no phase, so an
    edited map restarts the field (:meth:`edit` answers False)."""

    name = "reference"

    def __init__(self, fmap: FieldMap, disturbance: float, inhibition: float):
        self.map = fmap
        self.inhibition = inhibition
        self.tick = 0
        self._y = np.zeros(fmap.shape)
        for g in fmap.goals:
            self._y[g] = disturbance
        self._sta = np.zeros(fmap.shape)
        self._lta = np.zeros(fmap.shape)
        self._reached = np.zeros(fmap.shape, dtype=bool)
        self._history = OutputHistory(fmap.shape, fmap.max_delay) if fmap.delayed else None

    def sta(self) -> np.ndarray:
        return self._sta.copy()

    def active(self) -> np.ndarray:
        return self._sta > 0

    def lta(self) -> np.ndarray:
        return self._lta.copy()

    def reached(self) -> np.ndarray:
        return self._reached.copy()

    def is_active(self, cell) -> bool:
        return bool(self._sta[cell] > 0)

    def has_fired(self, cell) -> bool:
        return bool(self._reached[cell])

    def lta_at(self, cell) -> float:
        return float(self._lta[cell])

    def step(self, sta_noise, lta_noise) -> None:
        m = self.map
        lateral = None
        if self._history is not None:  # conduction delays: what arrives now
            self._history.push(self.tick, self._sta > 0)
            lateral = delayed_lateral(self._history, self.tick, m.masks, m.delays, m.periodic)
        self._sta, self._lta = reference_step(
            self._sta,
            self._lta,
            m.lam,
            self._y,
            self.inhibition,
            m.masks,
            sta_noise,
            lta_noise,
            periodic=m.periodic,
            lateral=lateral,
        )
        self._reached |= self._sta > 0
        self.tick += 1
