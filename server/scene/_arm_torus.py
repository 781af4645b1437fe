"""The C-space of an arm session as the torus it is: a point cloud on a torus surface,
coloured like the field's boxes (by LTA; blocked cells dark), with a sphere at the arm's
current pose. Joint 0 runs round the torus's big circle, joint 1 round its tube, so the
seam of the flat field closes up here and the wave visibly wraps round.

Large C-spaces are shown every ``stride``-th cell per axis (at most ``MAX_SIDE`` points).
"""

from __future__ import annotations

import math

import numpy as np
import viser
from neurofield.server.scene import _surface

ROOT = "/neurofield/arm/torus"
MAX_SIDE = 120
POSE_RGB = (230, 40, 60)


def torus_points(q0, q1, major: float, minor: float) -> np.ndarray:
    """float32 (..., 3): points of the torus at joint angles ``q0`` (round the big circle)
    and ``q1`` (round the tube), centred at the origin, its axis along ``z``.

    >>> torus_points(0.0, 0.0, 2.0, 0.5).tolist()
    [2.5, 0.0, 0.0]
    >>> torus_points(math.pi / 2, math.pi / 2, 2.0, 0.5).round(6).tolist()
    [0.0, 2.0, 0.5]
    """
    q0, q1 = np.asarray(q0, dtype=np.float64), np.asarray(q1, dtype=np.float64)
    ring = major + minor * np.cos(q1)
    return np.stack([ring * np.cos(q0), ring * np.sin(q0), minor * np.sin(q1)], axis=-1).astype(
        np.float32
    )


class TorusNodes:
    """The torus of one client's scene for one arm session's C-space."""

    def __init__(self, client: viser.ClientHandle, cspace, *, centre, major: float) -> None:
        self.client = client
        n = cspace.resolution
        self.stride = max(1, math.ceil(n / MAX_SIDE))
        idx = np.arange(0, n, self.stride)
        self.index = np.ix_(idx, idx)
        self.cspace = cspace
        self.major, self.minor = float(major), 0.4 * float(major)
        self.centre = (float(centre[0]), float(centre[1]), self.minor * 1.15)
        centres = cspace.angles(np.c_[idx, idx])  # cell centres of both axes at once
        q0, q1 = np.meshgrid(centres[:, 0], centres[:, 1], indexing="ij")
        points = torus_points(q0, q1, self.major, self.minor).reshape(-1, 3)
        self.blocked = ~cspace.free[self.index]
        spacing = 2 * math.pi * (self.major + self.minor) / len(idx)
        self.cloud = client.scene.add_point_cloud(
            f"{ROOT}/cells",
            points,
            self.colours(np.zeros(self.blocked.shape)),
            point_size=1.3 * spacing,
            point_shape="circle",
            position=self.centre,
        )
        self.marker = client.scene.add_icosphere(
            f"{ROOT}/pose",
            radius=1.2 * spacing,
            color=POSE_RGB,
            subdivisions=2,
            position=self.centre,
            cast_shadow=False,
        )

    def colours(self, lta: np.ndarray) -> np.ndarray:
        return _surface.box_colours(lta, self.blocked)

    def show_lta(self, lta: np.ndarray) -> None:
        """Colour the points by the session's LTA (the C-space's shape)."""
        self.cloud.colors = self.colours(np.asarray(lta, dtype=np.float64)[self.index])

    def show_pose(self, q) -> None:
        p = torus_points(q[0], q[1], self.major, self.minor) + np.asarray(self.centre, np.float32)
        self.marker.position = tuple(float(v) for v in p)

    def remove(self) -> None:
        self.cloud.remove()
        self.marker.remove()
