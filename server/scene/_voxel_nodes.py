"""The scene nodes of a 3-D session: obstacle voxels, the wavefront shell, the LTA cut,
start and goal, and the robot walking through the volume (geometry: ``_voxels``).

Only the view's worker calls the methods; :attr:`VoxelNodes.geometry` (``(layout,
blocked, top)``) is replaced whole, so click callbacks on other threads may read it.

Nodes (all under ``/neurofield/voxels/``): ``obstacles`` (batched boxes, the obstacles'
visible surface at z <= top), ``front`` (a point cloud: the voxels active for the first
time, glowing orange), ``cut`` (batched thin tiles: slice z = top's free voxels coloured by
LTA), ``ground``, ``start`` and ``goal`` (spheres), ``path``, ``robot``, ``trail``.
"""

from __future__ import annotations

import numpy as np
import viser
from neurofield.server import wire
from neurofield.server.scene import _voxels
from neurofield.server.scene._field_nodes import CUBE_FACES, CUBE_VERTICES, GOAL_RGB, START_RGB
from neurofield.server.scene._robot import Walk
from neurofield.server.scene._walk_display import PATH_RGB, ROBOT_RGB, trail_colours

FRONT_RGB = (255, 140, 30)
PREFIX = "/neurofield/voxels"


def _identity(n: int) -> np.ndarray:
    return np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (n, 1))


class VoxelNodes:
    """The voxels of one client's scene, kept in step with a 3-D session's state."""

    def __init__(self, client: viser.ClientHandle, *, on_click=None) -> None:
        self.client = client
        self._on_click = on_click
        self.geometry: tuple | None = None  # (layout, blocked blocks, top): for clicks
        self.layout: _voxels.VoxelLayout | None = None
        self.top = 0  # the slice control: cells at z <= top are shown
        self.nodes: dict[str, object] = {}
        self._blocked: np.ndarray | None = None  # obstacle blocks
        self._lta: np.ndarray | None = None  # LTA blocks
        self._seen: np.ndarray | None = None
        self._front: np.ndarray | None = None
        self._cut: np.ndarray | None = None  # the cut's tiles (block indices)
        self._markers: dict[str, tuple] = {}

    @property
    def active(self) -> bool:
        """Whether a 3-D session is shown."""
        return self.layout is not None

    def clear(self) -> None:
        for handle in self.nodes.values():
            handle.remove()
        self.nodes.clear()
        self.layout = None
        self.geometry = None
        self._markers = {}

    # -- whole rebuilds ------------------------------------------------------------------
    def rebuild(self, session, top: int | None = None) -> bool:
        """Show ``session``'s volume cut at ``top`` (None: keep the cut, or the whole
        volume for a new shape); True for a new layout."""
        with session.lock:
            free = session.free
            lta, active = session.lta, session.active
            start, goals = session.start, session.goals
        layout = _voxels.VoxelLayout.for_shape(free.shape)
        new_layout = layout != self.layout
        if new_layout:
            self.clear()
            self.layout = layout
            self.top = layout.depth - 1
        if top is not None:
            self.top = int(min(max(top, 0), layout.depth - 1))
        f = layout.factor
        self._blocked = _voxels.block_any(~free, f)
        self._lta = _voxels.block_max(np.where(free, lta, 0.0), f)
        self._seen = None
        self.set_active(_voxels.block_any(active, f))
        # one sphere per goal: goal, goal-1, ...; spheres of goals gone are hidden
        markers = {"start": start, "goal": goals[0] if goals else None}
        markers.update({f"goal-{i}": g for i, g in enumerate(goals[1:], start=1)})
        i = max(1, len(goals))
        while f"goal-{i}" in self.nodes:
            markers[f"goal-{i}"] = None
            i += 1
        self._markers = markers
        if new_layout:
            self._add_ground()
        self.draw()
        return new_layout

    def set_top(self, top: int) -> None:
        """Move the cut: show z <= ``top``."""
        if self.layout is None:
            return
        self.top = int(min(max(int(top), 0), self.layout.depth - 1))
        self.draw()

    def draw(self) -> None:
        """(Re)draw what depends on the cut: obstacles, cut tiles, front, markers."""
        layout = self.layout
        btop = layout.block_top(self.top)
        surface = _voxels.obstacle_surface(self._blocked, btop)
        self._cut = _voxels.cut_blocks(self._blocked, btop)
        with self.client.atomic():
            self._boxes(
                "obstacles",
                surface,
                _voxels.obstacle_colours(surface, layout.display_shape[0]),
                height=1.0,
            )
            self._boxes(
                "cut",
                self._cut,
                _voxels.cut_colours(self._lta, self._cut),
                height=_voxels.CUT_THICKNESS,
            )
            self.push_front()
            for name, cell in self._markers.items():
                self._marker(name, cell, START_RGB if name == "start" else GOAL_RGB)
        self.geometry = (layout, self._blocked, self.top)

    def _add_ground(self) -> None:
        layout = self.layout
        h, w = layout.height, layout.width
        margin = 0.1 * max(h, w)
        self.nodes["ground"] = self.client.scene.add_box(
            f"{PREFIX}/ground",
            color=(200, 200, 205),
            dimensions=(w + 2 * margin, h + 2 * margin, 0.02),
            position=(w / 2.0, h / 2.0, -0.02),
            cast_shadow=False,
            receive_shadow=False,
        )
        if self._on_click is not None:
            self.nodes["ground"].on_click(self._on_click)

    def _boxes(self, name: str, blocks: np.ndarray, colours: np.ndarray, *, height: float):
        """Batched boxes at ``blocks`` (replaced whole: their number changes with the cut)."""
        old = self.nodes.pop(name, None)
        if old is not None:
            old.remove()
        f = self.layout.factor
        n = len(blocks)
        positions = self.layout.block_xyz(blocks)
        scales = np.full((n, 3), float(f), dtype=np.float32)
        if height != 1.0:  # thin tiles lying at the bottom of their voxels
            scales[:, 2] = height * f
            positions[:, 2] -= (1.0 - height) * f / 2.0
        if n == 0:  # viser wants at least the arrays' shapes: one invisible box
            positions, scales = np.zeros((1, 3), np.float32), np.zeros((1, 3), np.float32)
            colours = np.zeros((1, 3), np.uint8)
        self.nodes[name] = self.client.scene.add_batched_meshes_simple(
            f"{PREFIX}/{name}",
            CUBE_VERTICES,
            CUBE_FACES,
            _identity(len(positions)),
            positions,
            batched_scales=scales,
            batched_colors=colours,
            lod="off",
            flat_shading=True,
            cast_shadow=False,
            receive_shadow=False,
        )
        if self._on_click is not None:
            self.nodes[name].on_click(self._on_click)

    def aim_camera(self) -> None:
        layout = self.layout
        side = float(max(layout.height, layout.width, layout.depth))
        centre = (layout.width / 2.0, layout.height / 2.0, layout.depth / 2.0)
        self.client.camera.position = (centre[0], -0.6 * layout.height, layout.depth + 0.9 * side)
        self.client.camera.look_at = centre

    # -- live updates --------------------------------------------------------------------
    def set_active(self, active_blocks: np.ndarray) -> None:
        seen = self._seen
        if seen is None or seen.shape != active_blocks.shape:
            seen = np.zeros_like(active_blocks)
        self._front = active_blocks & ~seen
        self._seen = seen | active_blocks

    def show_frame(self, frame: bytes) -> bool:
        """Take the activity of a binary STA3 frame; False when it is of another grid."""
        layout = self.layout
        if layout is None:
            return False
        try:
            _, active = wire.decode_frame(frame)
        except ValueError:
            return False
        if active.shape != (layout.depth, layout.height, layout.width):
            return False
        self.set_active(_voxels.block_any(active, layout.factor))
        self.push_front()
        return True

    def push_front(self) -> None:
        """The wavefront at z <= top as a point cloud of glowing voxels."""
        blocks = _voxels.front_blocks(self._front, self.layout.block_top(self.top))
        points = self.layout.block_xyz(blocks)
        handle = self.nodes.get("front")
        if handle is None:
            self.nodes["front"] = self.client.scene.add_point_cloud(
                f"{PREFIX}/front",
                points,
                FRONT_RGB,
                point_size=0.8 * self.layout.factor,
                point_shape="rounded",
                precision="float32",
                point_shading="flat",
            )
        else:
            handle.points = points

    def read_lta(self, session) -> None:
        with session.lock:
            free, lta = session.free, session.lta
        if free.shape != (self.layout.depth, self.layout.height, self.layout.width):
            return
        self._lta = _voxels.block_max(np.where(free, lta, 0.0), self.layout.factor)

    def push_colours(self) -> None:
        """The cut's tiles in their current LTA colours."""
        handle = self.nodes.get("cut")
        if handle is not None and self._cut is not None and len(self._cut):
            handle.batched_colors = _voxels.cut_colours(self._lta, self._cut)

    # -- markers -------------------------------------------------------------------------
    def _marker(self, name: str, cell, rgb) -> None:
        handle = self.nodes.get(name)
        if cell is None:
            if handle is not None:
                handle.visible = False
            return
        position = tuple(float(v) for v in self.layout.xyz(cell)[0])
        if handle is None:
            handle = self.client.scene.add_icosphere(
                f"{PREFIX}/{name}",
                radius=0.45 * self.layout.factor,
                color=rgb,
                subdivisions=2,
                position=position,
                cast_shadow=False,
                receive_shadow=False,
            )
            self.nodes[name] = handle
        handle.position = position
        handle.visible = True


class VoxelWalkDisplay:
    """The robot of a 3-D session: the planned path through the volume and the sphere
    walking it (``_robot.Walk`` keeps the time)."""

    def __init__(self, voxels: VoxelNodes) -> None:
        self.voxels = voxels
        self.walk: Walk | None = None
        self.nodes: dict[str, object] = {}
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

    def start(self, event: dict, *, finished: bool = False) -> str:
        """Show the plan of a ``path`` event and walk it (``finished``: already walked)."""
        self.clear()
        layout = self.voxels.layout
        path = np.asarray(event.get("path") or [], dtype=np.int64)
        if layout is None or path.ndim != 2 or path.shape[1] != 3 or len(path) == 0:
            return event.get("reason") or "no path"
        self.walk = Walk(path, event.get("early_stops") or ())
        self._finished = False
        self._reached = bool(event.get("reached"))
        self._reason = event.get("reason")
        scene = self.voxels.client.scene
        if len(path) >= 2:
            self.nodes["path"] = scene.add_line_segments(
                f"{PREFIX}/path", self._segments(path), PATH_RGB, thickness=0.12
            )
        self.nodes["robot"] = scene.add_icosphere(
            f"{PREFIX}/robot",
            radius=0.4,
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
        if self.walk is None or self._finished:
            return None
        return self._show(self.walk.advance(dt, speed))

    def _show(self, entered: list[int]) -> str | None:
        walk = self.walk
        robot = self.nodes.get("robot")
        if robot is not None:
            robot.position = self._robot_xyz()
        cells = walk.path[: walk.index + 1]
        if len(cells) >= 2:
            points = self._segments(cells)
            colours = trail_colours(len(points), walk.stops)
            trail = self.nodes.get("trail")
            if trail is None:
                self.nodes["trail"] = self.voxels.client.scene.add_line_segments(
                    f"{PREFIX}/trail", points, colours, thickness=0.3
                )
            else:
                with self.voxels.client.atomic():
                    trail.points = points
                    trail.colors = colours
        if walk.done:
            self._finished = True
            if self._reached:
                return f"reached the goal in {len(walk.path) - 1} steps"
            return f"stopped: {self._reason or 'no path'}"
        return None

    def _segments(self, cells) -> np.ndarray:
        pts = self.voxels.layout.xyz(cells)
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        # across a periodic seam: no line over the whole volume
        jumps = np.abs(np.diff(np.asarray(cells, dtype=np.int64), axis=0)).max(axis=1) > 1
        segments[jumps, 1] = segments[jumps, 0]
        return segments

    def _robot_xyz(self) -> tuple[float, float, float]:
        return tuple(float(v) for v in self.voxels.layout.xyz(self.walk.position())[0])
