"""Planning on a session: ``core.plan`` on its world, and the last plan its viewers saw.

The world is an immutable value, so the plan runs without the session's lock; the session
keeps the result (and broadcasts a ``path`` event) only while the world is the one planned
in, and an edit forgets it (:meth:`Planner.on_edit`).
"""

from __future__ import annotations

from neurofield.server import planning, wire

from neurofield import core


class Planner:
    """The session's planner: ``last`` is the plan of the current world (None: none yet).

    It keeps no reference to its session: :meth:`plan_on` and :meth:`keep` get it as
    ``host`` (its ``lock``, ``world``, ``closed``, ``check_open()``, ``emit()``,
    ``touch()``) for the call."""

    def __init__(self) -> None:
        self.last = None

    def on_edit(self, event) -> None:
        self.last = None

    def plan_on(self, host):
        """:meth:`plan` on ``host``'s world, kept (:meth:`keep`)."""
        host.check_open()
        world = host.world  # an immutable value: plan without holding the lock
        result = self.plan(world)
        self.keep(host, world, result, planning.result_json(result))
        return result

    def keep(self, host, world, result, body: dict, kept=None) -> None:
        """Keep ``result`` as ``last`` and send the ``path`` event ``body`` when ``world``
        is still ``host``'s (``kept()`` first: an arm session keeps its angles too)."""
        with host.lock:
            if world.version == host.world.version and not host.closed:
                self.last = result
                if kept is not None:
                    kept()
                host.emit(wire.path_event(body))
            host.touch()

    @staticmethod
    def plan(world):
        """``core.plan`` on ``world`` (ValueError without start or goal, or naming the
        parameter core refuses)."""
        if world.start is None:
            raise ValueError("start: the session has no start; set one first (PATCH start)")
        if world.goal is None:
            raise ValueError("goal: the session has no goal; set one first (PATCH goal)")
        options = planning.plan_options(world.params, periodic=world.periodic)
        with planning.wire_errors():
            return core.plan(world.free, world.start, world.core_goal(), options, cost=world.cost)
