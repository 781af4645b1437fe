"""Cooperative cancellation of a plan: ``with cancel_when(event): plan(...)``.

Inside the block, the plan checks ``event`` before each run of its engine (the first and
every replan), before each robot of :func:`plan_many` and every 4096 steps of the Python
controller, and raises :class:`PlanCancelled` once it is set.  One engine run is never cut
short.  The event is the calling thread's: plans in other threads are not affected.
"""

from __future__ import annotations

import threading
from contextlib import contextmanager

_local = threading.local()


class PlanCancelled(RuntimeError):
    """The plan's cancel event was set (see :func:`cancel_when`)."""


@contextmanager
def cancel_when(event):
    """Plans in this thread raise :class:`PlanCancelled` at their next check once
    ``event`` (anything with ``is_set()``, e.g. a ``threading.Event``) is set.

    >>> import threading
    >>> import numpy as np
    >>> from neurofield.core import plan
    >>> gone = threading.Event()
    >>> gone.set()
    >>> with cancel_when(gone):
    ...     plan(np.ones((3, 3), dtype=bool), (0, 0), (2, 2))
    Traceback (most recent call last):
    ...
    neurofield.core._cancel.PlanCancelled: plan: cancelled before running the engine
    """
    previous = getattr(_local, "event", None)
    _local.event = event
    try:
        yield event
    finally:
        _local.event = previous


def cancel_event():
    """This thread's cancel event of the innermost :func:`cancel_when` (None outside one),
    for work that checks its own event between chunks (a session's field run).

    >>> import threading
    >>> cancel_event() is None
    True
    >>> gone = threading.Event()
    >>> with cancel_when(gone):
    ...     cancel_event() is gone
    True
    """
    return getattr(_local, "event", None)


def checkpoint(where: str) -> None:
    """Raise :class:`PlanCancelled` if this thread's cancel event is set."""
    event = getattr(_local, "event", None)
    if event is not None and event.is_set():
        raise PlanCancelled(f"plan: cancelled {where}")
