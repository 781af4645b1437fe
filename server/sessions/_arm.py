"""Arm sessions: the world is an arm among obstacles, the grid its C-space torus.

An :class:`ArmSession` is a :class:`~server.sessions._session.Session` whose ``World``
carries an :class:`ArmState` (``world.arm``): the arm's spec, its ``core.cspace.CSpace``
and the start and goal poses [rad]. ``world.free`` is the C-space (2 links: a 2-D sheet,
periodic on the joints that turn fully), so the field, the ticker, the frames and the
listeners are the base session's. What differs: the grid is never painted or replaced
(move the obstacles: :meth:`ArmSession.change_arm` rebuilds the C-space and restarts the
wave), and a plan answers in joint angles and tip points as well as cells.

One rule says what an arm session accepts: its grid, cost layer, start and goal come from
its arm, so whatever would set them another way (paint, random, demo, a PATCH of ``grid``,
``start``, ``goal``, ``periodic`` or ``cost``, inflate, movers) is a 422 naming the field;
everything else (params, step, run, play, reset, path, lta, the robot, the stream, removing
the movers it cannot have) is the base session's.

A pose whose cell is blocked (an obstacle moved onto the arm) is kept, but has no cell
(``world.start`` / ``world.goal`` is None) until the obstacles move away again; the
session JSON says so (``arm.start_free``).
"""

from __future__ import annotations

import dataclasses

from neurofield.core.cspace import CSpace
from neurofield.server import arms, planning
from neurofield.server.sessions._session import Session
from neurofield.server.sessions._world import UNSET, World

ARM_LINKS = 2  # sessions stream 2-D frames: a 2-link arm's C-space


@dataclasses.dataclass(frozen=True, eq=False)
class ArmState:
    """An arm session's arm (immutable, swapped with its world)."""

    spec: arms.ArmSpec
    cspace: CSpace
    start: tuple[float, ...] | None
    goal: tuple[float, ...] | None

    def cell(self, q) -> tuple[int, ...] | None:
        """The free cell of pose ``q``, or None (no pose, or its cell is blocked)."""
        if q is None:
            return None
        cell = self.cspace.cell(q)
        return cell if self.cspace.free[cell] else None

    def to_json(self) -> dict:
        cs = self.cspace
        return {
            **self.spec.to_json(),
            "start": None if self.start is None else list(self.start),
            "goal": None if self.goal is None else list(self.goal),
            "start_free": self.cell(self.start) is not None,
            "goal_free": self.cell(self.goal) is not None,
            "periodic": list(cs.periodic),
            "origins": list(cs.origins),
        }


def arm_state(spec: arms.ArmSpec, start, goal, settings) -> ArmState:
    """A checked :class:`ArmState`: the poses must be free when they are new."""
    spec = arms.check_spec(spec, settings, links=ARM_LINKS)
    cs = arms.build(spec)
    start = None if start is None else arms.check_pose(cs, "start", start)
    goal = None if goal is None else arms.check_pose(cs, "goal", goal)
    return ArmState(spec, cs, start, goal)


def arm_world(state: ArmState, params: dict, version: int = 0) -> World:
    return World(
        free=state.cspace.free,
        start=state.cell(state.start),
        goal=state.cell(state.goal),
        params=params,
        version=version,
        periodic=state.cspace.periodic,
        arm=state,
    )


def _refuse(field: str, what: str):
    raise ValueError(
        f"{field}: an arm session's grid is its C-space, it cannot be {what}; move the "
        "obstacles instead (PATCH /api/arm/sessions/{id})"
    )


class ArmSession(Session):
    """A session on a 2-link arm's C-space torus (see the module docstring)."""

    last_angles: list | None = None  # the joint path of ``last_plan``

    @property
    def arm(self) -> ArmState:
        return self.world.arm

    def summary(
        self, *, rows: bool = True, grid_form: str | None = None, later: list | None = None
    ) -> dict:
        out = super().summary(rows=rows, grid_form=grid_form, later=later)
        out["arm"] = self.world.arm.to_json()
        return out

    # -- the grid is derived: refuse direct edits ------------------------------------
    def paint(self, cells, obstacle: bool = True, *, cost: float | None = None) -> None:
        _refuse("cells", "painted")

    def randomize(self, density: float, *, seed=None, shape=None) -> None:
        _refuse("density", "randomised")

    def update(
        self,
        *,
        start=UNSET,
        goal=UNSET,
        params=None,
        free=None,
        periodic=UNSET,
        cost=UNSET,
        frame=UNSET,
        unknown=None,
    ) -> None:
        if free is not None or frame is not UNSET or unknown is not None:  # (PATCH map too)
            _refuse("grid", "replaced")
        if cost is not UNSET:
            _refuse("cost", "given a cost layer (every free pose costs the same)")
        if periodic is not UNSET:
            _refuse("periodic", "wrapped another way (its joints wrap as they turn)")
        if start is not UNSET or goal is not UNSET:
            name = "start" if start is not UNSET else "goal"
            raise ValueError(
                f"{name}: an arm session's start and goal are poses [rad]; "
                'PATCH /api/arm/sessions/{id} with {"start": [q0, q1]}'
            )
        super().update(params=params)

    def inflate(self, *, inflation_radius: float, **_) -> None:
        _refuse("inflation_radius", "given a cost layer (every free pose costs the same)")

    def set_movers(self, movers, *, period: int = 4) -> None:
        _refuse("movers", "given moving obstacles")

    # -- the arm -------------------------------------------------------------------------
    def change_arm(self, settings, *, spec_changes: dict, start=None, goal=None) -> None:
        """New arm fields, obstacles, resolution and/or poses: the C-space is rebuilt (outside
        the lock) and the wave restarts; nothing changes when any value is rejected."""
        while True:
            self.check_open()
            world = self.world
            state = self._changed(world.arm, settings, spec_changes, start, goal)
            with self.lock:
                self.check_open()
                if self.world.version != world.version:
                    continue  # changed meanwhile (another PATCH): apply ours to the new arm
                self._change("arm", arm_world(state, world.params, world.version), follow=False)
                return

    @staticmethod
    def _changed(old: ArmState, settings, spec_changes: dict, start, goal) -> ArmState:
        spec = old.spec.replace(**spec_changes) if spec_changes else old.spec
        if spec is old.spec:
            cs = old.cspace
        else:
            spec = arms.check_spec(spec, settings, links=ARM_LINKS)
            cs = arms.build(spec)
        # a new pose must be free; a kept one may become blocked (it waits for the obstacle)
        new_start = old.start if start is None else arms.check_pose(cs, "start", start)
        new_goal = old.goal if goal is None else arms.check_pose(cs, "goal", goal)
        return ArmState(spec, cs, new_start, new_goal)

    # -- planning in joint space ---------------------------------------------------------
    def _arm_plan(self):
        """``CSpace.plan`` on the world as it is now; broadcasts the ``path`` event."""
        self.check_open()
        world = self.world
        state = world.arm
        for name, pose, cell in (
            ("start", state.start, world.start),
            ("goal", state.goal, world.goal),
        ):
            if pose is None:
                raise ValueError(f"{name}: the session has no {name} pose; set one first")
            if cell is None:
                state.cspace.check_pose(pose, name)  # raises, saying why it is blocked
        with planning.wire_errors():
            options = planning.plan_options(world.params)
            path = state.cspace.plan(state.start, state.goal, options)
        body = planning.result_json(path.result)
        body["angles"] = path.angles.tolist()  # the generic body (cells) plus joint angles
        body["tip"] = path.tip.tolist()

        def kept() -> None:
            self.last_angles = body["angles"]  # a new 3-D view shows the walked arm

        self._planner.keep(self, world, path.result, body, kept)
        return path, body, state.cspace

    def _plan(self):
        return self._arm_plan()[0].result

    def plan_json(self, *, include_lta: bool = False, check: bool = False) -> dict:
        """As ``POST /api/sessions/{id}/path`` answers: cells as ``path``, plus ``angles``
        and ``tip``."""
        if check:
            raise ValueError("check: an arm session plans in joint space; check is for grids")
        path, body, _ = self._arm_plan()
        if include_lta:
            lta = planning.result_json(path.result, include_lta=True)["lta"]
            body = {**body, "lta": lta}
        return body

    def plan_parts(self, *, check: bool = False) -> tuple[dict, object]:
        """:meth:`plan_json` without the LTA, and the LTA."""
        if check:
            raise ValueError("check: an arm session plans in joint space; check is for grids")
        path, body, _ = self._arm_plan()
        return body, path.result.lta

    def arm_plan_json(self) -> dict:
        """As ``POST /api/arm/plan`` answers: angles as ``path``, ``tip``, ``cells``."""
        path, _, cs = self._arm_plan()
        return arms.path_json(path, cs)
