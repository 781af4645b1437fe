"""A car's configuration space in 3-D: the heading lattice ``(x, y, theta)`` of a
:class:`~neurofield.core.vehicle.CarSpace` as voxels with ``theta`` up, and a plan's poses
as a line through them (forward and reverse in their own colours), on a viser server of its
own (``127.0.0.1`` by default; the API's Host rule applies to its page).

::

    from neurofield.server.scene.car import start_car_scene
    handle = start_car_scene(space, space.plan(start, goal), port=0)  # handle.port
    handle.show_pose(10)  # the car at the path's pose 10 (the panel's "pose" slider)
    handle.stop()

The car drives along the plan: its footprint as a prism on the map under the stack (at
``z = 0``) and a sphere on the path's line at its ``(x, y, theta)``, at the pose the
panel's ``pose`` slider names; ``drive`` plays the slider through the poses, a pose a frame
(``DRIVE_FPS`` a second), from the start again at the end.

Scene units are cells: state ``(row, col, b)`` is the voxel centred at ``x = col + 1/2``,
``y = H - row - 1/2`` (the map's frame, as the 2-D scene lies) and ``z = (b + 1/2) *
dz``, ``dz = layer_height``; the bins stack from ``theta = 0`` at the bottom to just under
a full turn at the top.  What is drawn of the blocked states (the footprint at that state
touches an obstacle or leaves the map) is their surface: those with a free neighbour among
their six (``theta`` wraps, off the map counts as blocked), coloured lighter higher up.
Above ``MAX_VOXELS`` surface voxels, blocks of ``factor`` states a side along each axis
are drawn instead (a block is blocked when any of its states is).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np
from neurofield.server.scene._car_display import heading_wxyz, prism, scene_xy

#: The most voxels drawn (more: blocks of states).
MAX_VOXELS = 150_000
LOW_RGB = np.array([60, 66, 84], dtype=np.float64)
HIGH_RGB = np.array([150, 160, 190], dtype=np.float64)
FORWARD_RGB = (40, 150, 220)
REVERSE_RGB = (240, 110, 60)
START_RGB = (60, 200, 120)
GOAL_RGB = (242, 193, 78)
CAR_RGB = (90, 210, 255)
PREFIX = "/neurofield/car"
#: Poses a second the ``drive`` checkbox moves the car by.
DRIVE_FPS = 30.0


def layer_height(shape) -> float:
    """The height of one heading layer [cells]: the stack of all bins is half the map's
    longer side tall."""
    h, w, bins = shape
    return 0.5 * max(h, w) / bins


def surface(blocked: np.ndarray) -> np.ndarray:
    """The blocked states (bool ``(H, W, B)``) with a free one among their six neighbours;
    axis 2 wraps, beyond the map's edge counts as blocked."""
    padded = np.pad(blocked, ((1, 1), (1, 1), (0, 0)), constant_values=True)
    inner = padded[1:-1, 1:-1]
    free_near = (
        ~padded[:-2, 1:-1]
        | ~padded[2:, 1:-1]
        | ~padded[1:-1, :-2]
        | ~padded[1:-1, 2:]
        | ~np.roll(inner, 1, axis=2)
        | ~np.roll(inner, -1, axis=2)
    )
    return blocked & free_near


def _pool(blocked: np.ndarray, factor: int) -> np.ndarray:
    """Blocks of ``factor`` states a side: blocked when any state is (edges padded free)."""
    h, w, b = blocked.shape
    pad = [(0, -n % factor) for n in (h, w, b)]
    grid = np.pad(blocked, pad, constant_values=False)
    H, W, B = grid.shape
    return grid.reshape(H // factor, factor, W // factor, factor, B // factor, factor).any(
        axis=(1, 3, 5)
    )


@dataclass
class CarVoxels:
    """What the scene draws of a configuration space (numpy only)."""

    factor: int  # states per block side (1: every state)
    dz: float  # one heading layer's height [cells]
    centres: np.ndarray  # float32 (n, 3): the surface voxels' centres
    colours: np.ndarray  # uint8 (n, 3)
    size: np.ndarray  # float32 (3,): a voxel's extent along x, y, z
    shape: tuple = field(default=())


def car_voxels(free: np.ndarray, max_voxels: int = MAX_VOXELS) -> CarVoxels:
    """The voxels of ``free`` (bool ``(H, W, headings)``, ``CarSpace.free``)."""
    free = np.asarray(free, dtype=bool)
    if free.ndim != 3:
        raise ValueError(f"free must be (H, W, headings), got shape {free.shape}")
    dz = layer_height(free.shape)
    factor = 1
    while True:
        blocks = ~free if factor == 1 else _pool(~free, factor)
        shell = surface(blocks)
        if np.count_nonzero(shell) <= max_voxels:
            break
        factor += 1
    h = free.shape[0]
    rows, cols, bins = np.nonzero(shell)
    centres = np.stack(
        [
            (cols + 0.5) * factor,
            h - (rows + 0.5) * factor,
            (bins + 0.5) * factor * dz,
        ],
        axis=1,
    ).astype(np.float32)
    top = max(1, blocks.shape[2] - 1)
    t = (bins / top)[:, None]
    colours = np.clip(LOW_RGB + t * (HIGH_RGB - LOW_RGB), 0, 255).astype(np.uint8)
    size = np.array([factor, factor, factor * dz], dtype=np.float32)
    return CarVoxels(factor, dz, centres, colours, size, free.shape)


def path_segments(space, poses: np.ndarray, reverse: np.ndarray, dz: float):
    """A plan's poses as line segments through the voxels: ``(segments (k, 2, 3) float32,
    gears (k,) bool)`` in scene cells, the heading ``theta`` (mod a full turn) scaled to the
    layers' height; a segment across the wrap (from just under a turn to just over 0) is
    left out, so the line leaves the top and comes back at the bottom."""
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    if len(poses) < 2:
        return np.zeros((0, 2, 3), np.float32), np.zeros(0, bool)
    bins = space.free.shape[2]
    ox, oy = space.origin
    res = space.resolution
    x = (poses[:, 0] - ox) / res
    y = (poses[:, 1] - oy) / res
    z = np.mod(poses[:, 2], 2 * math.pi) / space.bin_width * dz + 0.5 * dz
    points = np.stack([x, y, z], 1)
    seg = np.stack([points[:-1], points[1:]], 1)
    keep = np.abs(np.diff(z)) < 0.5 * bins * dz
    gears = np.asarray(reverse, dtype=bool)[1:]
    return seg[keep].astype(np.float32), gears[keep]


def state_xyz(space, state, dz: float) -> tuple[float, float, float]:
    """The scene point of lattice state ``(row, col, bin)``."""
    row, col, b = (int(v) for v in state)
    h = space.free.shape[0]
    return (col + 0.5, h - row - 0.5, (b + 0.5) * dz)


def car_mesh(space, height: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The vehicle's footprint as a prism in scene cells (its frame: ``x`` along the
    heading), ``height`` cells tall (default: a third of its width, at least one cell)."""
    vehicle = space.vehicle
    outline = np.asarray(vehicle.outline, dtype=np.float64) / space.resolution
    if height is None:
        height = max(1.0, vehicle.width / space.resolution / 3.0)
    return prism(outline, height)


def pose_xyz(space, pose, dz: float) -> tuple[float, float, float]:
    """The scene point of a pose ``(x, y, theta)`` [m, m, rad] in the C-space (the path's
    line: ``theta`` up, as :func:`path_segments`)."""
    x, y = scene_xy(float(pose[0]), float(pose[1]), space.resolution, space.origin)
    z = (float(pose[2]) % (2 * math.pi)) / space.bin_width * dz + 0.5 * dz
    return (x, y, z)


@dataclass
class CarSceneHandle:
    """A running car scene: ``port``, the viser ``server``, the ``nodes`` it added; with a
    path, its ``poses`` and the ``index`` of the one the car stands at."""

    port: int
    server: object
    voxels: CarVoxels
    nodes: dict = field(default_factory=dict)
    gui: dict = field(default_factory=dict)
    space: object = None
    poses: np.ndarray | None = None
    index: int = 0
    _halt: threading.Event = field(default_factory=threading.Event)
    _driver: threading.Thread | None = None

    def show_pose(self, index: int) -> None:
        """The car at pose ``index`` of the path (clipped to the path)."""
        if self.poses is None or self.server is None:
            return
        k = int(min(max(index, 0), len(self.poses) - 1))
        self.index = k
        pose = self.poses[k]
        x, y = scene_xy(float(pose[0]), float(pose[1]), self.space.resolution, self.space.origin)
        wxyz = heading_wxyz(float(pose[2]))
        with self.server.atomic():
            self.nodes["car"].position = (x, y, 0.0)
            self.nodes["car"].wxyz = wxyz
            self.nodes["car_state"].position = pose_xyz(self.space, pose, self.voxels.dz)
        slider = self.gui.get("pose")
        if slider is not None and int(slider.value) != k:
            slider.value = k  # (its callback comes back here with k: nothing more)

    def _drive(self) -> None:
        """Advance the slider while ``drive`` is ticked (the scene's own thread)."""
        while not self._halt.wait(1.0 / DRIVE_FPS):
            box = self.gui.get("drive")
            if box is not None and box.value and self.poses is not None:
                self.show_pose((self.index + 1) % len(self.poses))

    def stop(self) -> None:
        """Stop the viser server and the car's driving; frees the port.  Safe to call
        twice."""
        self._halt.set()
        driver, self._driver = self._driver, None
        if driver is not None and driver is not threading.current_thread():
            driver.join(timeout=5)
        server, self.server = self.server, None
        if server is not None:
            server.stop()


def start_car_scene(space, result=None, *, host: str = "127.0.0.1", port: int = 0, settings=None):
    """Serve ``space``'s configuration space (and ``result``'s path, a
    :class:`~neurofield.core.vehicle.CarPath`, when given) on a viser server at
    ``host:port`` (``0``: a free port; ``handle.port`` is the one bound).  A page request
    whose Host is not a name of this server is a 400 (``NEUROFIELD_ALLOWED_HOSTS``)."""
    from neurofield.server import security
    from neurofield.server.scene import _viser_private
    from neurofield.server.scene._field_nodes import CUBE_FACES, CUBE_VERTICES
    from neurofield.server.settings import get_settings

    settings = settings or get_settings()

    def foreign_host(name: str | None) -> str | None:
        if security.host_allowed(name, settings):
            return None
        return f"host: {name!r} is not a name of this server (NEUROFIELD_ALLOWED_HOSTS)"

    server = _viser_private.viser_server(foreign_host, host=host, port=port, verbose=False)
    server.gui.configure_theme(show_share_button=False, dark_mode=False)
    server.scene.set_up_direction("+z")
    vox = car_voxels(space.free)
    handle = CarSceneHandle(port=server.get_port(), server=server, voxels=vox, space=space)
    scene = server.scene
    h, w, bins = space.free.shape
    n = len(vox.centres)
    centres, colours = vox.centres, vox.colours
    scales = np.tile(vox.size, (max(n, 1), 1))
    if n == 0:  # viser wants at least the arrays' shapes: one invisible box
        centres, colours = np.zeros((1, 3), np.float32), np.zeros((1, 3), np.uint8)
        scales = np.zeros((1, 3), np.float32)
    handle.nodes["voxels"] = scene.add_batched_meshes_simple(
        f"{PREFIX}/voxels",
        CUBE_VERTICES,
        CUBE_FACES,
        np.tile(np.array([1.0, 0.0, 0.0, 0.0], np.float32), (len(centres), 1)),
        centres,
        batched_scales=scales,
        batched_colors=colours,
        lod="off",
        flat_shading=True,
        cast_shadow=False,
        receive_shadow=False,
    )
    handle.nodes["ground"] = scene.add_box(
        f"{PREFIX}/ground",
        color=(200, 200, 205),
        dimensions=(w, h, 0.02),
        position=(w / 2.0, h / 2.0, -0.02),
        cast_shadow=False,
        receive_shadow=False,
    )
    if result is not None and result.reached:
        seg, gears = path_segments(space, result.poses, result.reverse, vox.dz)
        for name, gear, rgb in (("forward", False, FORWARD_RGB), ("reverse", True, REVERSE_RGB)):
            part = seg[gears == gear]
            if len(part):
                handle.nodes[name] = scene.add_line_segments(
                    f"{PREFIX}/path/{name}", part, rgb, thickness=0.2
                )
        for name, state, rgb in (
            ("start", result.states[0], START_RGB),
            ("goal", result.states[-1], GOAL_RGB),
        ):
            handle.nodes[name] = scene.add_icosphere(
                f"{PREFIX}/{name}",
                radius=0.6,
                color=rgb,
                position=state_xyz(space, state, vox.dz),
            )
    if result is not None and result.reached:
        _add_car(handle, space, result)
    side = float(max(h, w))
    server.initial_camera.look_at = (w / 2.0, h / 2.0, bins * vox.dz / 2.0)
    server.initial_camera.position = (w / 2.0 - 0.9 * side, h / 2.0 - 1.1 * side, 0.9 * side)
    return handle


def _add_car(handle: CarSceneHandle, space, result) -> None:
    """The car on the map and on the path's line, the ``pose`` slider and ``drive``."""
    server = handle.server
    handle.poses = np.asarray(result.poses, dtype=np.float64).reshape(-1, 3)
    vertices, faces = car_mesh(space)
    handle.nodes["car"] = server.scene.add_mesh_simple(
        f"{PREFIX}/car", vertices, faces, color=CAR_RGB, flat_shading=True, cast_shadow=False
    )
    handle.nodes["car_state"] = server.scene.add_icosphere(
        f"{PREFIX}/car_state", radius=0.5, color=CAR_RGB
    )
    last = len(handle.poses) - 1
    slider = server.gui.add_slider("pose", min=0, max=max(last, 1), step=1, initial_value=0)
    slider.disabled = last == 0
    slider.on_update(lambda _event: handle.show_pose(int(slider.value)))
    handle.gui["pose"] = slider
    handle.gui["drive"] = server.gui.add_checkbox("drive", initial_value=False)
    handle.show_pose(0)
    handle._driver = threading.Thread(target=handle._drive, name="car-scene-drive", daemon=True)
    handle._driver.start()
