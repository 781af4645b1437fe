"""A fleet on a session: many agents walking at once on plans from ``core.mapf``.

A fleet is agents with a start and a goal each on a 2-D session's grid (not a wrapping
one: MAPF's moves do not wrap). Setting it plans them together (``core.mapf.solve``:
4-connected moves or waits, no two agents on one cell at one tick, none swapping along an
edge); while the session plays, every tick moves every agent one step along its plan. When
the map is edited (a paint, a new grid: an edit that changes which cells are free), the
fleet replans together from where its agents stand, to the same goals. Painting a wall
onto an agent's cell or goal is refused (as under the robot); a new grid that blocks one,
or has another shape, drops the fleet. A plan that cannot be found (no plan exists, or none
within the fleet's time limit) leaves the agents standing, ``blocked``, until an edit
lets a replan find one.

The planning runs under the session's lock (a tick waits for it): ``time_limit`` bounds
it. Movers are not obstacles of the fleet's plans (they are the field's and the robot's),
and the neural field does not steer the agents: their oracle is ``core.mapf``'s exact
distance fields on the session's grid.

Viewers get ``{"type": "fleet", "reason", "tick", "fleet"}``: the whole fleet (plans
included) when it is set, replanned, dropped or cleared (``fleet`` null), and the agents'
``cells`` and ``step`` on every tick it walks (reason ``step``).

:class:`Fleet` is the session's part: it reacts to the session's edits
(:meth:`Fleet.on_edit`) and walks on its ticks (:meth:`Fleet.tick`); every method runs
with the session's lock held.
"""

from __future__ import annotations

import dataclasses
import re

import numpy as np
from neurofield.core.mapf import solve
from neurofield.server import wire
from neurofield.server.sessions._walker import Walker

STATES = ("walking", "reached", "blocked")
#: Agents of one fleet.
MAX_FLEET_AGENTS = 1024
#: [s] The default limit of one (re)plan.
DEFAULT_TIME_LIMIT = 1.0
_CORE_NAME = re.compile(r"\b(start|goal)s\[(\d+)\]")


def _replan_name(match: re.Match) -> str:
    """A replan starts from the agents' cells: core's ``starts[i]`` is ``agents[i].cell``."""
    return f"agents[{match[2]}].{'cell' if match[1] == 'start' else 'goal'}"


@dataclasses.dataclass
class FleetState:
    starts: list[tuple[int, int]]  # where the agents were put
    goals: list[tuple[int, int]]
    cells: list[tuple[int, int]]  # where they stand now
    solver: str
    time_limit: float
    seed: int
    paths: list[list[tuple[int, int]]] = dataclasses.field(default_factory=list)
    step: int = 0  # ticks walked along the current plan
    steps: int = 0  # ticks walked in all
    replans: int = 0
    solved: bool = False
    sum_of_costs: int | None = None
    makespan: int | None = None
    lower_bound: int = 0
    plan_time: float = 0.0
    reason: str | None = None
    paths_json: list = dataclasses.field(default_factory=list)  # ``paths`` as JSON lists

    @property
    def state(self) -> str:
        if not self.solved:
            return "blocked"
        return "reached" if self.step >= (self.makespan or 0) else "walking"

    def json(self) -> dict:
        return {
            "state": self.state,
            "agents": [
                {"start": list(s), "goal": list(g), "cell": list(c)}
                for s, g, c in zip(self.starts, self.goals, self.cells, strict=True)
            ],
            "cells": [list(c) for c in self.cells],
            "step": self.step,
            "steps": self.steps,
            "replans": self.replans,
            "solver": self.solver,
            "time_limit": self.time_limit,
            "solved": self.solved,
            "sum_of_costs": self.sum_of_costs,
            "makespan": self.makespan,
            "lower_bound": self.lower_bound,
            "plan_time": self.plan_time,
            "reason": self.reason,
            "paths": self.paths_json,
        }


class Fleet(Walker):
    """The session's fleet (None until set). Every method runs with the session's lock."""

    event = staticmethod(wire.fleet_event)
    _state: FleetState | None

    @property
    def walking(self) -> bool:
        return self.state is not None and self.state.state == "walking"

    def cells(self) -> list[tuple[str, tuple]]:
        """``(name, cell)`` of every agent's cell and goal (what a wall may not cover)."""
        if self.state is None:
            return []
        out = [(f"fleet agent {i}'s cell", c) for i, c in enumerate(self.state.cells)]
        return out + [(f"fleet agent {i}'s goal", g) for i, g in enumerate(self.state.goals)]

    def set(self, agents, *, world, solver: str, time_limit: float, seed: int, tick: int) -> None:
        """Put the fleet ``agents`` (``[(start, goal), ...]``) on ``world`` and plan them;
        ``ValueError`` naming ``agents[i]`` for a cell off the map or on an obstacle, two
        agents on one cell, or a goal its agent cannot reach."""
        free = world.free
        if free.ndim != 2:
            raise ValueError("fleet: fleets walk 2-D sessions only")
        if any(world.flags):
            raise ValueError("fleet: fleets do not walk wrapping (periodic) sessions")
        if not 1 <= len(agents) <= MAX_FLEET_AGENTS:
            raise ValueError(f"agents: 1 to {MAX_FLEET_AGENTS} agents, got {len(agents)}")
        starts = [tuple(int(v) for v in s) for s, _ in agents]
        goals = [tuple(int(v) for v in g) for _, g in agents]
        state = FleetState(starts, goals, list(starts), solver, float(time_limit), int(seed))
        self._plan(state, free, names=r"agents[\2].\1")
        self.state = state
        self._tick = tick
        self._event("set")

    def _plan(self, state: FleetState, free: np.ndarray, *, names) -> None:
        """Plan ``state``'s agents from their cells on ``free`` (``ValueError`` as core
        raises it, ``starts[i]`` / ``goals[i]`` renamed by ``names``)."""
        try:
            r = solve(
                free,
                state.cells,
                state.goals,
                time_limit=state.time_limit,
                solver=state.solver,
                seed=state.seed,
            )
        except ValueError as exc:
            raise ValueError(_CORE_NAME.sub(names, str(exc))) from None
        state.solved, state.reason = r.solved, r.reason
        state.paths = [list(p) for p in r.paths] if r.solved else []
        state.sum_of_costs, state.makespan = r.sum_of_costs, r.makespan
        state.lower_bound, state.plan_time = r.lower_bound, r.time
        state.paths_json = [[list(c) for c in p] for p in state.paths]
        state.step = 0

    def on_edit(self, event) -> None:
        """The world changed: replan from where the agents stand when the free cells
        changed; drop the fleet when the grid has another shape or blocks an agent's cell
        or goal."""
        state = self.state
        old, new = event.old.free, event.new.free
        if state is None or old is new or (old.shape == new.shape and np.array_equal(old, new)):
            return
        why = None
        if old.shape != new.shape:
            why = f"the grid is {new.shape[0]} x {new.shape[1]} now"
        else:
            for name, cell in self.cells():
                if not new[cell]:
                    why = f"{name} {list(cell)} is an obstacle now"
                    break
        if why is not None:
            self.state = None
            self._emit(wire.fleet_event(f"dropped: {why}", None, self._tick))
            return
        try:
            self._plan(state, new, names=_replan_name)
        except ValueError as exc:  # e.g. a goal walled off: the agents stand, blocked
            state.solved, state.paths, state.paths_json = False, [], []
            state.reason = str(exc)
            state.sum_of_costs = state.makespan = None
            state.step = 0
        state.replans += 1
        self._changed()
        self._event("replan")

    def tick(self, tick: int) -> None:
        """The fleet's part of one tick: every agent one step along its plan."""
        self._tick = tick
        state = self.state
        if state is None or state.state != "walking":
            return
        state.step += 1
        state.steps += 1
        state.cells = [p[min(state.step, len(p) - 1)] for p in state.paths]
        self._changed()
        self._emit(
            wire.fleet_step_event(
                [list(c) for c in state.cells], state.step, state.state, state.steps, tick
            )
        )
