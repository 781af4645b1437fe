"""A client view's live updates, throttled: the newest frame at most ``1 / COLOUR_SECONDS``
times a second, the heights (a read of the LTA) at most every ``SURFACE_SECONDS`` and never
more than a tenth of the time, the panel's info text every ``INFO_SECONDS``. Only the
view's worker thread calls it."""

from __future__ import annotations

import time

COLOUR_SECONDS = 1.0 / 25.0  # at most 25 wavefront updates per second
SURFACE_SECONDS = 0.08  # at least this between two height updates (12.5 a second)
INFO_SECONDS = 0.25


class Refresh:
    """When the view last showed a frame, the heights and the info text, and the updates
    that are due (``todo``: the worker's ``_pending.Pending`` backlog)."""

    def __init__(self, field, voxels, arm) -> None:
        self.field = field  # _field_nodes.FieldNodes: the 2-D field
        self.voxels = voxels  # _voxel_nodes.VoxelNodes: a 3-D session's volume
        self.arm = arm  # _arm_display.ArmDisplay: an arm session's torus
        self._last = {"colour": 0.0, "surface": 0.0, "info": 0.0}

    def rebuilt(self, now: float) -> None:
        """The scene was rebuilt from the session's state: colours and heights are new."""
        self._last["colour"] = self._last["surface"] = now

    def info_due(self, now: float) -> bool:
        """Whether the info text may be shown again (then it counts as shown)."""
        if now - self._last["info"] < INFO_SECONDS:
            return False
        self._last["info"] = now
        return True

    def live(self, todo, session, now: float) -> None:
        """Show the newest frame and heights of ``session`` when they are due."""
        if self.voxels.active:
            self._volume(todo, session, now)
            return
        shown = False
        if todo.frame is not None and now - self._last["colour"] >= COLOUR_SECONDS:
            frame, todo.frame = todo.frame, None
            if self.field.show_frame(frame):
                self._last["colour"] = now
                shown = True
        if todo.surface and now - self._last["surface"] >= SURFACE_SECONDS:
            todo.surface = False
            started = time.monotonic()
            self.field.read_lta(session)
            self.arm.show_lta(session)  # an arm session's torus
            # Fields read in full (cost layers, noise): keep the read to a tenth of the
            # time; the wavefront field's block maxima cost ~16 k blocks, not its cells.
            self._last["surface"] = now + 10 * (time.monotonic() - started)
            self.field.push_heights(session.start, session.goals)
        elif shown:
            self.field.push_colours()

    def _volume(self, todo, session, now: float) -> None:
        """A 3-D session's live updates: the wavefront shell, then the LTA on the cut."""
        if todo.frame is not None and now - self._last["colour"] >= COLOUR_SECONDS:
            frame, todo.frame = todo.frame, None
            if self.voxels.show_frame(frame):
                self._last["colour"] = now
        if todo.surface and now - self._last["surface"] >= SURFACE_SECONDS:
            todo.surface = False
            started = time.monotonic()
            self.voxels.read_lta(session)
            self.voxels.push_colours()
            self._last["surface"] = now + 10 * (time.monotonic() - started)
