"""``plan_on_field`` climbs a running field as it stands."""

from __future__ import annotations

import numpy as np
import pytest
from neurofield.core import NeuralField, plan_on_field


def test_plan_on_field_reads_the_tick_it_has_reached_and_runs_on_when_it_must():
    free = np.ones((3, 6), dtype=bool)
    field = NeuralField(free, (1, 0))
    r = plan_on_field(field, (1, 5))
    assert field.tick == r.ticks == 6 and r.path.tolist()[-1] == [1, 0]
    field.run(9)
    r = plan_on_field(field, (1, 5))
    assert field.tick == r.ticks == 15 and r.cost == 5.0
    with pytest.raises(ValueError, match="readout_noise_bits"):
        noisy = NeuralField(free, (1, 0), lta_noise_bits=4)
        plan_on_field(noisy, (1, 5), readout_noise_bits=4)
