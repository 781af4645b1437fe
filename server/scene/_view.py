"""One browser client's view: its session, its control panel, and the worker that keeps
its scene in step.

Every client gets its own view (viser's client-scoped scene and GUI), so two browsers can
watch two different sessions. Events arrive from three sides -- the session's listener
(any thread, with the session's lock held), viser's GUI and pointer callbacks (viser's
thread pool) -- and all of them only record what changed (``_pending.Inbox``); one worker
thread per view applies the changes to the scene at a bounded rate (newest frame wins:
``_refresh``). That keeps the listener instant, throttles big fields, and means only one
thread ever touches the view's scene handles. The scene's parts live in their own modules:
the field boxes (``_field_nodes``), the robot (``_walk_display``), clicks and drags
(``_input``), the panel's info text (``_info``), and for a 3-D session the voxels, the
wavefront shell and the robot in the volume (``_voxel_nodes``).
"""

from __future__ import annotations

import logging
import threading
import time

import viser
from neurofield.server import memory, planning
from neurofield.server.scene import _gui, _viser_private
from neurofield.server.scene._actions import PanelActions
from neurofield.server.scene._arm_display import ArmDisplay
from neurofield.server.scene._field_nodes import FieldNodes
from neurofield.server.scene._info import engine_line, info_text
from neurofield.server.scene._input import PAINT_MODES, PointerInput
from neurofield.server.scene._live_display import LiveDisplay
from neurofield.server.scene._pending import Inbox, Pending
from neurofield.server.scene._refresh import Refresh
from neurofield.server.scene._voxel_nodes import VoxelNodes, VoxelWalkDisplay
from neurofield.server.scene._walk_display import WalkDisplay

log = logging.getLogger("neurofield.scene")

LOOP_SECONDS = 1.0 / 50.0  # worker wake-up period while something animates
PARAMS_QUIET_SECONDS = 0.75  # panel follows outside param changes this long after a local one


class ClientView:
    """The scene and panel of one connected client (see the module docstring)."""

    def __init__(
        self,
        client: viser.ClientHandle,
        manager,
        session_id: str | None,
        *,
        config: dict,
        connected=lambda: True,
    ) -> None:
        self.client = client
        self._connected = connected  # False once viser dropped the client
        self.manager = manager
        self.controls = _gui.build_controls(client.gui, config)
        self.session = None
        self.attached = threading.Event()  # set once the first session (or none) is shown
        self.field = FieldNodes(client, on_click=self._click, on_drag=self._drag)
        self.robot = WalkDisplay(self.field)
        self.live = LiveDisplay(self.field)  # the session's own robot and its movers
        # a 3-D session instead of the field
        self.voxels = VoxelNodes(client, on_click=self._voxel_click)
        self.voxel_robot = VoxelWalkDisplay(self.voxels)
        self.arm = ArmDisplay(client)  # arm sessions: the arm beside its C-space
        self.pointer = PointerInput(
            client,
            self.field,
            session=lambda: self.session,
            mode=lambda: self.controls.mode.value,
            report=lambda text: self.inbox.record(message=text, info=True),
        )
        self.inbox = Inbox()
        self.inbox.record(attach=True, want=session_id, options=True, mode=True, info=True)
        self._remove_listener = None
        self._closed = False
        # Worker-only state.
        self._backlog = Pending()  # recorded work not done yet (throttled updates)
        self._message = ""
        self._engine = ""  # which engine made the plan shown, and why (until the next reset)
        self.refresh = Refresh(self.field, self.voxels, self.arm)  # throttled live updates
        self.actions = PanelActions(self)
        self._thread = threading.Thread(
            target=self._loop, name=f"scene-client-{client.client_id}", daemon=True
        )
        self._thread.start()

    @property
    def walker(self):
        """The robot display of the session shown (the volume's for a 3-D session)."""
        return self.voxel_robot if self.voxels.active else self.robot

    @property
    def layout(self):
        """The field's ``_surface.Layout`` (None without a session)."""
        return self.field.layout

    # -- requests from other threads -----------------------------------------------------
    def show_session(self, session_id: str | None) -> None:
        """Switch this view to ``session_id`` (None: the newest session)."""
        self.inbox.record(attach=True, want=session_id)

    def sessions_changed(self, event: dict) -> None:
        """Manager listener: a session was created or deleted."""
        current = self.session
        if event.get("type") == "deleted" and current is not None and current.id == event["id"]:
            self.inbox.record(attach=True, want=None, options=True)
        else:
            self.inbox.record(options=True)

    def close(self) -> None:
        with self.inbox.lock:
            self._closed = True
            remove, self._remove_listener = self._remove_listener, None
        self.inbox.wake.set()
        if remove is not None:
            remove()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=5)

    def _on_session_event(self, event) -> None:
        # Called with the session's lock held, from whatever thread caused the event:
        # only record it.
        self.inbox.record_event(event, we_play=self.actions.we_play)

    # -- pointer callbacks (viser's thread pool) -----------------------------------------
    def _click(self, event) -> None:
        self.pointer.on_click(event)

    def _drag(self, event) -> None:
        self.pointer.on_drag(event)

    def _voxel_click(self, event) -> None:
        self.pointer.on_voxel_click(event, self.voxels)

    # -- the worker ----------------------------------------------------------------------
    def _loop(self) -> None:
        try:
            self._run()
        finally:
            # The view is garbage once this thread ends (a cycle): have it collected
            # then, not at the collector's leisure (server.memory).
            memory.collect_soon()

    def _run(self) -> None:
        last = time.monotonic()
        while True:
            animating = (
                self.robot.walking
                or self.voxel_robot.walking
                or self.arm.walking
                or self._backlog.busy()
            )
            self.inbox.wake.wait(LOOP_SECONDS if animating else 1.0)
            self.inbox.wake.clear()
            if self._closed or not self._connected():
                return
            now = time.monotonic()
            dt, last = now - last, now
            try:
                self._work(now, dt)
            except Exception:  # keep the view alive whatever one update did
                if self._closed or not self._connected():
                    return  # the client left during the update: nothing to report
                log.exception("scene view of client %s failed", self.client.client_id)

    def _work(self, now: float, dt: float) -> None:
        todo = self._backlog
        todo.absorb(self.inbox.take())
        if todo.message is not None:
            self._message, todo.message = todo.message, None
        if todo.attach:
            todo.attach = False
            self._attach(todo.want)
        if todo.options:
            todo.options = False
            self._refresh_options()
        if todo.mode:
            todo.mode = False
            self.field.bind_drag(self.controls.mode.value in PAINT_MODES)
        session = self.session
        if todo.pause:
            todo.pause = False
            if session is not None:
                self.actions.we_play = False
                session.pause()
        path_event, todo.path_event = todo.path_event, None
        if todo.slice is not None:
            top, todo.slice = todo.slice, None
            if self.voxels.active and top != self.voxels.top:
                self.voxels.set_top(top)
                todo.info = True
        if todo.rebuild:
            todo.rebuild, todo.frame, todo.surface = False, None, False
            self._rebuild()
            self.refresh.rebuilt(now)
        elif session is not None:
            self.refresh.live(todo, session, now)
        if todo.movers is not None:
            movers, todo.movers = todo.movers, None
            self.live.show_movers(movers)
        if todo.robot_event is not None:
            robot, todo.robot_event = todo.robot_event, None
            self.live.show_robot(robot)
        if todo.fleet_events:
            events, todo.fleet_events = todo.fleet_events, None
            for event in _last_whole_on(events):
                self.live.fleet_event(event)
        if todo.car_events:
            events, todo.car_events = todo.car_events, None
            for event in _last_whole_on(events):
                self.live.car_event(event)
        quiet = now - self.actions.param_touch >= PARAMS_QUIET_SECONDS
        if todo.params and session is not None and quiet:
            # Not while the user is moving a control: an older reset would move it back.
            todo.params = False
            _gui.show_params(self.controls, session.params, len(session.shape))
        if path_event is not None:
            self._message = self.walker.start(path_event)
            self._engine = engine_line(path_event)
            self.arm.start(path_event)
            todo.info = True
        self.arm.advance(dt, float(self.controls.speed.value))
        line = self.walker.advance(dt, float(self.controls.speed.value))
        if line is not None:
            self._message, todo.info = line, True
        if todo.info and self.refresh.info_due(now):
            todo.info = False
            self._show_info()

    # -- what the view shows -------------------------------------------------------------
    def _attach(self, session_id: str | None) -> None:
        session = None
        if session_id is not None:
            try:
                session = self.manager.get(session_id)
            except KeyError:
                self._message = f"session: no session with id {session_id!r}"
        if session is None:
            sessions = self.manager.list()
            session = sessions[-1] if sessions else None
        if self._remove_listener is not None:
            self._remove_listener()
            self._remove_listener = None
        self.session = session
        self.actions.we_play = False
        if session is not None:
            self._remove_listener = session.add_listener(self._on_session_event, viewer=True)
            _gui.show_params(self.controls, session.params, len(session.shape))
            _gui.show_session_rate(self.controls, session.fps)
            _viser_private.show_session_in_url(self.client, session.id)
        self._refresh_options()
        self.live.forget()
        if session is not None and len(session.shape) == 2:
            self.live.robot, self.live.movers = session.robot_json(), session.movers_json()
            self.live.fleet = session.fleet.json()
            self.live.car = session.car.json()
        self._rebuild(new_session=True)
        if session is not None:
            self._show_last_plan(session)
        self._backlog.info = True
        self.attached.set()

    def _show_last_plan(self, session) -> None:
        """A new view shows the session's plan as walked (the session drops its plan when
        the grid, start, goal or params change)."""
        result = session.last_plan
        if result is None or (self.field.layout is None and not self.voxels.active):
            return
        event = planning.result_json(result)
        self._message = self.walker.start(event, finished=True)
        self._engine = engine_line(event)
        self.arm.start(event, finished=True)

    def _refresh_options(self) -> None:
        ids = [s.id for s in self.manager.list()]
        current = self.session.id if self.session is not None else _gui.NO_SESSION
        options = ids if ids else [_gui.NO_SESSION]
        if current not in options:
            options = [current, *options]
        self.controls.session.options = options
        self.controls.session.value = current

    def _rebuild(self, *, new_session: bool = False) -> None:
        session = self.session
        self.robot.clear()
        self.voxel_robot.clear()
        self.live.clear()
        self._engine = ""
        if session is None:
            self.field.clear()
            self.voxels.clear()
            self.arm.clear()
            _gui.show_volume(self.controls, None)
            return
        self._backlog.params = True  # params changed elsewhere show in the panel (_work)
        if len(session.shape) == 3:
            self.field.clear()
            self.arm.clear()
            aim = self.voxels.rebuild(session) or new_session
            if aim:
                self.voxels.aim_camera()
                _gui.show_volume(self.controls, self.voxels.layout.depth, self.voxels.top)
            return
        self.voxels.clear()
        _gui.show_volume(self.controls, None)
        aim = self.field.rebuild(session) or new_session
        if aim:
            self.field.aim_camera()
        self.live.show()
        self.arm.show(session, self.field.layout, aim=aim)

    def _show_info(self) -> None:
        self.controls.info.content = info_text(
            self.session, self.field.layout, self.voxels, self._message, self._engine
        )


def _last_whole_on(events: list) -> list:
    """The fleet (or car) events worth showing: from the last whole fleet (car) on, and of
    the steps after it only the newest (a fleet's step carries every agent's cell, a car's
    its pose)."""
    whole = [i for i, e in enumerate(events) if e.get("reason") != "step"]
    events = events[whole[-1] :] if whole else events
    head = [e for e in events if e.get("reason") != "step"]
    steps = [e for e in events if e.get("reason") == "step"]
    return head + steps[-1:]
