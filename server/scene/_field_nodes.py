"""The scene nodes of one session's field: the boxes (coloured by LTA height and by the
cost layer's terrain), the ground, the start post and one post per goal.

Only the view's worker calls the methods; :attr:`FieldNodes.geometry` (``(layout, tops)``)
is replaced whole, so pointer callbacks on other threads may read it at any time.
"""

from __future__ import annotations

import numpy as np
import viser
from neurofield.server.scene import _surface

START_RGB = (40, 200, 90)
GOAL_RGB = (250, 190, 30)

# A unit cube centred at the origin (outward winding): the shape of every block.
CUBE_VERTICES = np.array(
    [
        [-0.5, -0.5, -0.5],
        [0.5, -0.5, -0.5],
        [0.5, 0.5, -0.5],
        [-0.5, 0.5, -0.5],
        [-0.5, -0.5, 0.5],
        [0.5, -0.5, 0.5],
        [0.5, 0.5, 0.5],
        [-0.5, 0.5, 0.5],
    ],
    dtype=np.float32,
)
# The same cube standing on z = 0: a block's height is its z scale alone, so a height
# update sends the scales (and colours), never the positions.
COLUMN_VERTICES = CUBE_VERTICES + np.array([0.0, 0.0, 0.5], dtype=np.float32)
CUBE_FACES = np.array(
    [
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [2, 3, 7],
        [2, 7, 6],
        [0, 4, 7],
        [0, 7, 3],
        [1, 2, 6],
        [1, 6, 5],
    ],
    dtype=np.uint32,
)


def camera_pose(height: int, width: int) -> tuple[tuple, tuple]:
    """``(position, look_at)`` of the camera for a grid: from the south, above, whole grid."""
    side = float(max(height, width))
    return (width / 2.0, -0.45 * height, 0.8 * side), (width / 2.0, height / 2.0, 0.0)


class FieldNodes:
    """The field boxes of one client's scene, kept in step with a session's state."""

    def __init__(self, client: viser.ClientHandle, *, on_click, on_drag) -> None:
        self.client = client
        self._on_click = on_click
        self._on_drag = on_drag
        self.layout: _surface.Layout | None = None
        self.geometry: tuple | None = None  # (layout, tops): read by pointer callbacks
        self.nodes: dict[str, object] = {}
        self.painting = False  # drag callbacks installed (paint / erase modes)
        self._free: np.ndarray | None = None
        self._obstacle: np.ndarray | None = None
        self._lta: np.ndarray | None = None
        self._cost: np.ndarray | None = None  # the cost layer's blocks (None: no layer)
        self._goals: tuple = ()  # the goals shown (one post each)
        self._active: np.ndarray | None = None
        self._seen: np.ndarray | None = None  # blocks active at any time since reset
        self._front: np.ndarray | None = None  # blocks active for the first time

    # -- whole rebuilds ------------------------------------------------------------------
    def clear(self) -> None:
        for handle in self.nodes.values():
            handle.remove()
        self.nodes.clear()
        self.layout = None
        self.geometry = None

    def rebuild(self, session) -> bool:
        """Show ``session``'s grid, LTA, activity and markers; True for a new layout."""
        with session.lock:
            free = session.free
            lta, active = session.lta, session.active
            start, goals = session.start, session.goals
            cost = session.cost
        layout = _surface.Layout.for_shape(free.shape)
        self._free = free
        self._obstacle = _surface.block_obstacle(free, layout.factor)
        self._lta = _surface.block_lta(lta, free, layout.factor)
        self._cost = _surface.block_cost(cost, free, layout.factor)
        self._seen = None
        self.set_active(_surface.block_any(active, layout.factor))
        new_layout = layout != self.layout or "field" not in self.nodes
        if new_layout:
            self.layout = layout
            self._add_boxes(layout)
        self.push_heights(start, goals)
        self.place_marker("start", start, START_RGB)
        self.place_goals(goals)
        return new_layout

    def aim_camera(self) -> None:
        position, look_at = camera_pose(self.layout.height, self.layout.width)
        # Position first: setting it moves look_at along (viser's rule).
        self.client.camera.position = position
        self.client.camera.look_at = look_at

    def _add_boxes(self, layout: _surface.Layout) -> None:
        scene = self.client.scene
        for name in ("field", "ground"):
            if name in self.nodes:
                self.nodes.pop(name).remove()
        n = int(np.prod(layout.display_shape))
        positions = np.zeros((n, 3), dtype=np.float32)
        positions[:, :2] = layout.block_centres()
        scales = np.ones((n, 3), dtype=np.float32)
        scales[:, :2] = layout.block_sizes()
        wxyzs = np.tile(np.array([1.0, 0.0, 0.0, 0.0], dtype=np.float32), (n, 1))
        field = scene.add_batched_meshes_simple(
            "/neurofield/field",
            COLUMN_VERTICES,
            CUBE_FACES,
            wxyzs,
            positions,
            batched_scales=scales,
            batched_colors=np.zeros((n, 3), dtype=np.uint8),
            lod="off",
            flat_shading=True,
            cast_shadow=False,
            receive_shadow=False,
        )
        h, w = layout.height, layout.width
        margin = 0.1 * max(h, w)
        ground = scene.add_box(
            "/neurofield/ground",
            color=(200, 200, 205),
            dimensions=(w + 2 * margin, h + 2 * margin, 0.02),
            position=(w / 2.0, h / 2.0, -0.02),
            cast_shadow=False,
            receive_shadow=False,
        )
        for handle in (field, ground):
            handle.on_click(self._on_click)
        self.nodes["field"], self.nodes["ground"] = field, ground
        self.bind_drag(self.painting)

    def bind_drag(self, painting: bool) -> None:
        """Install the drag callbacks (they take left-drags away from the camera, so only
        paint / erase install them)."""
        self.painting = painting
        for name in ("field", "ground"):
            handle = self.nodes.get(name)
            if handle is None:
                continue
            handle.remove_drag_callback("all")
            if painting:
                handle.on_drag("left")(self._on_drag)

    # -- live updates --------------------------------------------------------------------
    def set_active(self, active_blocks: np.ndarray) -> None:
        seen = self._seen
        if seen is None or seen.shape != active_blocks.shape:
            seen = np.zeros_like(active_blocks)
        self._front = active_blocks & ~seen
        self._seen = seen | active_blocks
        self._active = active_blocks

    def show_frame(self, frame: bytes) -> bool:
        """Take the activity of a binary STA frame; False when it is of another grid."""
        if self.layout is None:
            return False
        shape, active_blocks = _surface.frame_blocks(frame, self.layout.factor)
        if shape != (self.layout.height, self.layout.width):
            return False
        self.set_active(active_blocks)
        return True

    def read_lta(self, session) -> None:
        # the field's block maxima directly (obstacles hold LTA 0): no full LTA copy
        blocks = session.lta_blocks(self.layout.factor)
        if blocks.shape == self.layout.display_shape:
            self._lta = blocks

    def push_heights(self, start, goals) -> None:
        """Box heights from the LTA; ``goals``: one cell or a tuple of them (their posts
        follow the surface)."""
        field = self.nodes.get("field")
        if field is None:
            return
        tops = _surface.block_tops(self._lta, self._obstacle, self.layout.factor)
        scales = np.array(field.batched_scales, dtype=np.float32)
        scales[:, 2] = tops.ravel()
        with self.client.atomic():
            field.batched_scales = scales
            self.push_colours()
        self.geometry = (self.layout, tops)
        self._follow_surface(start, goals)

    def push_colours(self) -> None:
        field = self.nodes.get("field")
        if field is not None:
            field.batched_colors = _surface.box_colours(
                self._lta, self._obstacle, self._active, self._front, self._cost
            )

    def top_at(self, cell) -> float:
        """Height of the box top under ``cell`` [world units] (0 before any box)."""
        geometry = self.geometry
        if geometry is None:
            return 0.0
        layout, tops = geometry
        i, j = layout.block_of(cell)
        return float(tops[min(i, tops.shape[0] - 1), min(j, tops.shape[1] - 1)])

    # -- markers -------------------------------------------------------------------------
    def place_marker(self, name: str, cell, rgb) -> None:
        handle = self.nodes.get(name)
        if cell is None:
            if handle is not None:
                handle.visible = False
            return
        f = self.layout.factor
        height = 6.0 * f
        x, y = self.layout.cell_xy(cell)
        position = (x, y, self.top_at(cell) + height / 2.0)
        if handle is None:
            handle = self.client.scene.add_cylinder(
                f"/neurofield/{name}",
                radius=1.0 * f,
                height=height,
                color=rgb,
                position=position,
                cast_shadow=False,
                receive_shadow=False,
            )
            self.nodes[name] = handle
        handle.position = position
        handle.visible = True

    def place_goals(self, goals) -> None:
        """One post per goal (``goal``, ``goal-1``, ...); posts of goals gone are hidden."""
        goals = tuple(goals)
        self._goals = goals
        self.place_marker("goal", goals[0] if goals else None, GOAL_RGB)
        for i, cell in enumerate(goals[1:], start=1):
            self.place_marker(f"goal-{i}", cell, GOAL_RGB)
        i = max(1, len(goals))
        while f"goal-{i}" in self.nodes:
            self.place_marker(f"goal-{i}", None, GOAL_RGB)
            i += 1

    def _follow_surface(self, start, goals) -> None:
        """Keep the markers standing on the (rising) surface."""
        if goals is None or (len(goals) and not isinstance(goals[0], tuple | list)):
            goals = () if goals is None else (tuple(goals),)
        names = [("start", start)] + [
            ("goal" if i == 0 else f"goal-{i}", g) for i, g in enumerate(goals)
        ]
        for name, cell in names:
            handle = self.nodes.get(name)
            if handle is not None and cell is not None and handle.visible:
                x, y = self.layout.cell_xy(cell)
                handle.position = (x, y, self.top_at(cell) + 3.0 * self.layout.factor)
