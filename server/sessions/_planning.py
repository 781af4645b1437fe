"""Planning on a session: ``core.plan`` on its world, the answer broadcast to its viewers.

Mixed into :class:`~server.sessions._session.Session`. The world is an immutable value, so
the plan runs without the lock; a world that changed meanwhile keeps its viewers' path.
"""

from __future__ import annotations

from neurofield.server import planning, wire

from neurofield import core


class Planning:
    """``plan`` and ``plan_json`` of a session."""

    def plan(self):
        """``core.plan`` on the session's grid, start, goal and params; broadcasts a
        ``path`` event and keeps the result in ``last_plan``."""
        return self._plan()

    def plan_json(self, *, include_lta: bool = False) -> dict:
        """:meth:`plan`, answered as ``POST /api/plan`` answers (with ``engine_reason``)."""
        return planning.result_json(self._plan(), include_lta=include_lta)

    def _plan(self):
        self._check_open()
        world = self._world  # an immutable value: plan without holding the lock
        if world.start is None:
            raise ValueError("start: the session has no start; set one first (PATCH start)")
        if world.goal is None:
            raise ValueError("goal: the session has no goal; set one first (PATCH goal)")
        options = planning.plan_options(world.params, periodic=world.periodic)
        with planning.wire_errors():
            result = core.plan(world.free, world.start, world.core_goal(), options, cost=world.cost)
        with self.lock:
            if world.version == self._world.version and not self.closed:
                self.last_plan = result
                self._emit(wire.path_event(planning.result_json(result)))
            self.touch()
        return result
