"""Pointer input on the scene: clicks and drags on the ground become paint strokes and
start / goal moves on the session, by the panel's edit mode; on a 3-D session's voxels a
click paints onto the face clicked or erases the voxel (``on_voxel_click``).

viser runs the callbacks on its thread pool; they read the field's geometry (replaced
whole by the worker) and act on the session directly (its methods are thread-safe).
"""

from __future__ import annotations

import threading

import numpy as np
from neurofield.server.errors import NotFound
from neurofield.server.scene import _surface, _voxels
from neurofield.server.scene._field_nodes import FieldNodes

PAINT_MODES = ("paint", "erase")


def brush_cells(shape, factor: int, keep_out, cell, previous=None) -> list[list[int]]:
    """Cells a stroke from ``previous`` to ``cell`` covers: whole display blocks of
    ``factor`` cells, never a cell of ``keep_out`` (the start and the goal).

    >>> brush_cells((4, 4), 2, {(0, 0)}, (1, 1))
    [[0, 1], [1, 0], [1, 1]]
    """
    h, w = shape
    out: set[tuple[int, int]] = set()
    for r, c in _surface.segment_cells(previous or cell, cell):
        r0, c0 = (r // factor) * factor, (c // factor) * factor
        for rr in range(r0, min(r0 + factor, h)):
            for cc in range(c0, min(c0 + factor, w)):
                if (rr, cc) not in keep_out:
                    out.add((rr, cc))
    return [[r, c] for r, c in sorted(out)]


class PointerInput:
    """Turns one client's clicks and drags into session edits.

    ``session()`` is the view's current session (or None), ``mode()`` the edit mode,
    ``report(text)`` shows a refusal in the panel.
    """

    def __init__(self, client, field: FieldNodes, *, session, mode, report) -> None:
        self.client = client
        self.field = field
        self._session = session
        self._mode = mode
        self._report = report
        self._drag_cell: tuple[int, int] | None = None
        self._drag_lock = threading.Lock()

    def on_click(self, event) -> None:
        geometry = self.field.geometry
        if geometry is None:
            return
        layout, tops = geometry
        cell = _surface.ray_to_cell(layout, tops, event.ray_origin, event.ray_direction)
        if cell is not None:
            self.apply(cell, None)

    def on_drag(self, event) -> None:
        geometry = self.field.geometry
        if geometry is None:
            return
        layout, tops = geometry
        # viser runs callbacks on a thread pool, so a drag's phases can arrive out of order
        # (an update before its start): strokes are drawn under one lock, and a segment with
        # no previous cell starts from the drag's own start point.
        x0, y0, _ = event.start_position
        start_cell = layout.cell_at(x0, y0)
        with self._drag_lock:
            if event.phase == "start":
                if self._drag_cell is not None:
                    return  # an update of this drag came first and drew from start_cell
                cell, previous = start_cell, None
            else:
                origin = np.asarray(self.client.camera.position, dtype=np.float64)
                direction = np.asarray(event.end_position, dtype=np.float64) - origin
                cell = _surface.ray_to_cell(layout, tops, origin, direction)
                previous = self._drag_cell if self._drag_cell is not None else start_cell
            if cell is not None:
                self.apply(cell, previous)
                self._drag_cell = cell
            if event.phase == "end":
                self._drag_cell = None

    def on_voxel_click(self, event, voxels) -> None:
        """A click on a 3-D session's voxels: paint puts a voxel on the face (or tile, or
        ground) clicked, erase removes the obstacle voxel clicked, set start / set goal
        move them to the free voxel in front of what was clicked."""
        geometry = voxels.geometry
        mode, session = self._mode(), self._session()
        if geometry is None or session is None or mode == "view":
            return
        layout, blocked, top = geometry
        if layout.factor > 1:
            self._report(
                f"this volume is shown in blocks of {layout.factor}³: edit it slice by slice "
                "on the page or through the API"
            )
            return
        hit = _voxels.pick_voxel(layout, blocked, top, event.ray_origin, event.ray_direction)
        if hit is None:
            return
        kind, cell, previous = hit
        free_cell = previous if kind == "obstacle" else cell
        try:
            if mode == "erase":
                if kind == "obstacle":
                    session.paint([list(cell)], obstacle=False)
            elif free_cell is None:
                return
            elif mode == "paint":
                if free_cell not in {session.start, *session.goals}:
                    session.paint([list(free_cell)], obstacle=True)
            elif mode == "set start":
                session.update(start=free_cell)
            elif mode == "set goal":
                session.update(goal=free_cell)
        except (ValueError, NotFound) as exc:
            self._report(str(exc).strip("'\""))

    def apply(self, cell: tuple[int, int], previous: tuple[int, int] | None) -> None:
        """Do what the edit mode says at ``cell`` (a stroke from ``previous``)."""
        mode = self._mode()
        session = self._session()
        if session is None or mode == "view":
            return
        try:
            if mode in PAINT_MODES:
                layout = self.field.layout
                factor = 1 if layout is None else layout.factor
                keep_out = {session.start, *session.goals}
                cells = brush_cells(session.shape, factor, keep_out, cell, previous)
                session.paint(cells, obstacle=mode == "paint")
            elif mode == "set start":
                session.update(start=cell)
            elif mode == "set goal":
                session.update(goal=cell)
        except (ValueError, NotFound) as exc:
            self._report(str(exc).strip("'\""))
