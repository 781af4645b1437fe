"""Cooperative cancellation (``core.cancel_when``): where a plan checks, what it raises,
and that an event never set changes nothing."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from neurofield import core

NOISY = {"selection_noise_bits": -3.0, "lta_noise_bits": 0.0, "seed": 1}


class SetAfter:
    """An event that reads as set from its ``k``-th check on (counts the checks)."""

    def __init__(self, k: int) -> None:
        self.k, self.checks = k, 0

    def is_set(self) -> bool:
        self.checks += 1
        return self.checks >= self.k


def test_a_replanning_plan_checks_before_every_engine_run_and_stops_there():
    free = np.ones((12, 12), dtype=bool)
    whole = core.plan(free, (0, 0), (11, 11), replan=True, max_replans=6, **NOISY)
    assert whole.replans == 6  # this much noise stops it early every time
    event = SetAfter(4)
    with core.cancel_when(event), pytest.raises(core.PlanCancelled) as info:
        core.plan(free, (0, 0), (11, 11), replan=True, max_replans=6, **NOISY)
    assert str(info.value) == "plan: cancelled before running the engine"
    assert event.checks == 4  # the first run and two replans ran, the fourth check stopped it


def test_plan_many_checks_before_each_robot():
    free = np.ones((8, 8), dtype=bool)
    event = SetAfter(3)
    with core.cancel_when(event), pytest.raises(core.PlanCancelled) as info:
        core.plan_many(free, [(0, 0), (0, 7), (7, 0), (7, 7)], (4, 4))
    assert str(info.value) == "plan: cancelled before starts[2]"


def test_an_event_never_set_changes_nothing_and_the_block_restores_the_outer_event():
    free = np.ones((12, 12), dtype=bool)
    free[3:9, 6] = False
    kwargs = {"replan": True, "max_replans": 3, "selection": "maxnet", **NOISY}
    alone = core.plan(free, (0, 0), (11, 11), **kwargs)
    outer, inner = threading.Event(), threading.Event()
    with core.cancel_when(outer):
        with core.cancel_when(inner):
            watched = core.plan(free, (0, 0), (11, 11), **kwargs)
        outer.set()  # the outer event is back in force
        with pytest.raises(core.PlanCancelled):
            core.plan(free, (0, 0), (11, 11))
    np.testing.assert_array_equal(watched.path, alone.path)
    assert (watched.cost, watched.replans) == (alone.cost, alone.replans)
    assert core.plan(free, (0, 0), (11, 11)).reached  # outside every block: no checks


def test_the_event_is_the_threads_own():
    free = np.ones((8, 8), dtype=bool)
    gone = threading.Event()
    gone.set()
    other: list = []
    with core.cancel_when(gone):
        worker = threading.Thread(target=lambda: other.append(core.plan(free, (0, 0), (7, 7))))
        worker.start()
        worker.join(60)
    assert other and other[0].reached
