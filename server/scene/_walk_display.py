"""The robot on the scene: the planned path, the red sphere walking it, its trail and the
marks where it stopped early and replanned (the walk's clock is ``_robot.Walk``)."""

from __future__ import annotations

import numpy as np
from neurofield.server.scene._field_nodes import FieldNodes
from neurofield.server.scene._robot import Walk

ROBOT_RGB = (230, 40, 60)
PATH_RGB = (235, 235, 235)
# After each early stop the trail changes colour: every replanned leg is seen on its own.
TRAIL_LEGS_RGB = np.array(
    [[230, 40, 60], [250, 140, 30], [150, 60, 220], [20, 150, 200]], dtype=np.uint8
)
STOP_RGB = (200, 40, 220)
NAMES = ("robot", "path", "trail")


def trail_colours(segments: int, stops: list[int]) -> np.ndarray:
    """uint8 (segments, 2, 3): segment i (path cell i -> i + 1) coloured by its leg, the
    number of early stops at or before cell i."""
    leg = np.searchsorted(np.asarray(stops, dtype=np.int64), np.arange(segments), side="right")
    rgb = TRAIL_LEGS_RGB[leg % len(TRAIL_LEGS_RGB)]
    return np.repeat(rgb[:, None, :], 2, axis=1)


class WalkDisplay:
    """One walk at a time on one client's scene, standing on the field's boxes."""

    def __init__(self, field: FieldNodes) -> None:
        self.field = field
        self.walk: Walk | None = None
        self.nodes: dict[str, object] = {}
        self.stop_marks: list = []
        self._finished = True
        self._reached = False
        self._reason: str | None = None

    @property
    def walking(self) -> bool:
        return self.walk is not None and not self._finished

    def clear(self) -> None:
        self.walk = None
        self._finished = True
        for handle in self.nodes.values():
            handle.remove()
        self.nodes.clear()
        for handle in self.stop_marks:
            handle.remove()
        self.stop_marks = []

    def start(self, event: dict, *, finished: bool = False) -> str:
        """Show the plan of a ``path`` event and start walking it (``finished=True``: show
        it already walked, the robot at its end); returns the line for the panel."""
        self.clear()
        layout = self.field.layout
        path = np.asarray(event.get("path") or [], dtype=np.int64).reshape(-1, 2)
        if layout is None or len(path) == 0:
            return event.get("reason") or "no path"
        self.walk = Walk(path, event.get("early_stops") or ())
        self._finished = False
        self._reached = bool(event.get("reached"))
        self._reason = event.get("reason")
        f = layout.factor
        scene = self.field.client.scene
        if len(path) >= 2:
            self.nodes["path"] = scene.add_line_segments(
                "/neurofield/path", self._points(path, 0.3 * f), PATH_RGB, thickness=0.15 * f
            )
        self.nodes["robot"] = scene.add_icosphere(
            "/neurofield/robot",
            radius=1.5 * f,
            color=ROBOT_RGB,
            subdivisions=2,
            position=self._robot_xyz(),
            cast_shadow=False,
            receive_shadow=False,
        )
        if finished:
            return self._show(self.walk.finish())
        return f"walking {len(path)} cells"

    def advance(self, dt: float, speed: float) -> str | None:
        """Move the robot on by ``dt`` seconds; a line for the panel when something happened."""
        if self.walk is None or self._finished:
            return None
        return self._show(self.walk.advance(dt, speed))

    def _show(self, entered: list[int]) -> str | None:
        walk = self.walk
        message = None
        for index in entered:
            if index in walk.stops:
                k = walk.stops.index(index) + 1
                cell = walk.path[index]
                self._mark_stop(k, cell)
                message = f"early stop {k} at ({int(cell[0])}, {int(cell[1])}): replanning"
        robot = self.nodes.get("robot")
        if robot is not None:
            robot.position = self._robot_xyz()
        self._draw_trail(walk)
        if walk.done:
            self._finished = True
            message = self._outcome()
        return message

    def _outcome(self) -> str:
        if self._reached:
            return f"reached the goal in {len(self.walk.path) - 1} steps"
        return f"stopped: {self._reason or 'no path'}"

    def _points(self, cells, lift: float) -> np.ndarray:
        layout, top_at = self.field.layout, self.field.top_at
        pts = np.array([(*layout.cell_xy(c), top_at(c) + lift) for c in cells], dtype=np.float32)
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        # on a torus (an arm's C-space) a step across the seam jumps from one edge to the
        # other: draw it as nothing rather than as a line across the whole field
        jumps = np.abs(np.diff(np.asarray(cells, dtype=np.int64), axis=0)).max(axis=1) > 1
        segments[jumps, 1] = segments[jumps, 0]
        return segments

    def _robot_xyz(self) -> tuple[float, float, float]:
        layout = self.field.layout
        r, c = self.walk.position()
        x, y = c + 0.5, layout.height - r - 0.5  # cell_xy, between two cells
        return x, y, self.field.top_at((round(r), round(c))) + 1.5 * layout.factor

    def _mark_stop(self, k: int, cell) -> None:
        layout = self.field.layout
        f = layout.factor
        scene = self.field.client.scene
        x, y = layout.cell_xy(cell)
        z = self.field.top_at(cell)
        self.stop_marks.append(
            scene.add_cylinder(
                f"/neurofield/stops/{k}",
                radius=0.9 * f,
                height=3.0 * f,
                color=STOP_RGB,
                position=(x, y, z + 1.5 * f),
                cast_shadow=False,
                receive_shadow=False,
            )
        )
        self.stop_marks.append(
            scene.add_label(
                f"/neurofield/stop_labels/{k}",
                f"stop {k}",
                position=(x, y, z + 3.5 * f),
                anchor="bottom-center",
            )
        )

    def _draw_trail(self, walk: Walk) -> None:
        cells = [tuple(c) for c in walk.path[: walk.index + 1]]
        if len(cells) < 2:
            return
        f = self.field.layout.factor
        points = self._points(cells, 0.5 * f)
        colours = trail_colours(len(points), walk.stops)
        trail = self.nodes.get("trail")
        if trail is None:
            self.nodes["trail"] = self.field.client.scene.add_line_segments(
                "/neurofield/trail", points, colours, thickness=0.6 * f
            )
        else:
            with self.field.client.atomic():
                trail.points = points
                trail.colors = colours
