"""What the panel's buttons and inputs do to the session (viser's thread pool).

Each callback acts on the session directly (its methods are thread-safe) or records work
in the view's inbox; a refusal (``ValueError`` naming the field, ``LimitReached``) becomes
the panel's message line.
"""

from __future__ import annotations

import time

from neurofield.server.errors import LimitReached
from neurofield.server.scene import _gui


class PanelActions:
    """The callbacks of one view's panel (``view``: its ``ClientView``)."""

    def __init__(self, view) -> None:
        self.view = view
        self.we_play = False  # this view started the session playing (pause at the start)
        self.param_touch = 0.0  # when this user last moved a parameter control
        self._wire(view.controls)

    def _wire(self, c: _gui.Controls) -> None:
        guarded = self._guarded
        c.session.on_update(
            guarded(
                lambda e: self.view.show_session(
                    None if e.target.value == _gui.NO_SESSION else e.target.value
                )
            )
        )
        c.demo.on_click(guarded(lambda e: self.new_demo_session()))
        if c.building is not None:
            c.building.on_click(guarded(lambda e: self.new_building_session()))
        c.run.on_click(guarded(lambda e: self.run_or_pause()))
        c.step.on_click(guarded(lambda e: self.require().step(1)))
        c.reset.on_click(guarded(lambda e: self.reset()))
        c.plan.on_click(guarded(lambda e: self.plan()))
        if c.robot_walk is not None:
            c.robot_walk.on_click(guarded(lambda e: self.robot_walk()))
        # Any change of mode (the user's or the server's) re-installs the drag callbacks.
        c.mode.on_update(lambda e: self.view.inbox.record(mode=True))
        for handle in c.param_inputs():
            handle.on_update(guarded(self.change_param))
        if c.slice is not None:
            c.slice.on_update(guarded(lambda e: self.view.inbox.record(slice=int(e.target.value))))

    def _guarded(self, fn):
        def callback(event) -> None:
            if event.client is None:  # set by the server (syncing), not by the user
                return
            try:
                fn(event)
            except (ValueError, KeyError, LimitReached) as exc:
                self.view.inbox.record(message=str(exc).strip("'\""), info=True)

        return callback

    def require(self):
        session = self.view.session
        if session is None:
            raise ValueError("session: none is open; pick one or create the paper demo")
        return session

    def change_param(self, event) -> None:
        self.param_touch = time.monotonic()
        patch = _gui.param_patch(self.view.controls, event.target)
        self.require().update(params=patch)

    def new_demo_session(self) -> None:
        from neurofield import core

        free, start, goal = core.paper_setup(seed=0)
        session = self.view.manager.create(free, start=start, goal=goal)
        self.view.show_session(session.id)

    def new_building_session(self) -> None:
        """A 3-D session on the library's built-in building (shown as voxels)."""
        from neurofield.server.library import BUILDING_3D, BUILTIN_MAPS

        free, start, goal, _ = BUILTIN_MAPS[BUILDING_3D]()
        session = self.view.manager.create(free, start=start, goal=goal)
        self.view.show_session(session.id)

    def run_or_pause(self) -> None:
        session = self.require()
        if session.playing:
            self.we_play = False
            session.pause()
            return
        if session.start is not None and session.summary(rows=False)["start_active"]:
            session.reset()
        self.we_play = True
        session.play(float(self.view.controls.wave_fps.value))

    def reset(self) -> None:
        session = self.require()
        self.we_play = False
        session.pause()
        session.reset()

    def robot_walk(self) -> None:
        """Walk the session's own robot at the walk speed, or stop it if it walks."""
        session = self.require()
        robot = session.robot_json()
        if robot is not None and robot["state"] in ("walking", "blocked"):
            session.robot_action("stop")
        else:
            session.robot_action("walk", speed=float(self.view.controls.speed.value))

    def plan(self) -> None:
        session = self.require()
        # Run the wave first so the surface shows the LTA the robot climbs (the page does
        # the same).
        if session.reached_tick is None and session.start is not None:
            session.pause()
            session.run()
        session.plan()
