"""An arm session's arm in the 3-D scene: beside the C-space field, the workspace's table
with the obstacles as posts (cylinders standing on it), the links as cylinders and the
joints as spheres; north of both the C-space as a torus coloured by LTA (``_arm_torus``)
with a sphere at the arm's pose. A plan's joint path (the ``angles`` of its ``path``
event) is walked while the red sphere walks the same plan on the C-space boxes.

Placement and the walk's clock are ``_arm_geometry``; this module only owns the nodes.
Sessions without an arm show nothing here.
"""

from __future__ import annotations

import numpy as np
import viser
from neurofield.core.cspace import PlanarArm
from neurofield.server.scene._arm_geometry import ArmFrame, ArmWalk, link_pose
from neurofield.server.scene._arm_torus import TorusNodes

ROOT = "/neurofield/arm"
TABLE_RGB = (205, 210, 218)
POST_RGB = (150, 72, 72)
LINK_RGB = (60, 120, 220)
JOINT_RGB = (30, 40, 60)
TIP_RGB = (230, 40, 60)
GOAL_RGB = (242, 193, 78)


class ArmDisplay:
    """The arm nodes of one client's scene (see the module docstring)."""

    def __init__(self, client: viser.ClientHandle) -> None:
        self.client = client
        self.nodes: dict[str, object] = {}
        self.frame: ArmFrame | None = None
        self.arm: PlanarArm | None = None
        self.walk: ArmWalk | None = None
        self.pose: np.ndarray | None = None
        self.torus: TorusNodes | None = None
        self._last_angles = None

    @property
    def walking(self) -> bool:
        return self.walk is not None and not self.walk.done

    def clear(self) -> None:
        for handle in self.nodes.values():
            handle.remove()
        self.nodes.clear()
        if self.torus is not None:
            self.torus.remove()
        self.frame = self.arm = self.walk = self.pose = self.torus = None

    def show(self, session, layout, *, aim: bool = False) -> None:
        """Rebuild for ``session`` (nothing unless it is an arm session); ``aim`` points the
        camera at the field and the table together."""
        self.clear()
        state = getattr(session, "arm", None)
        if state is None or layout is None:
            return
        spec = state.spec
        self._last_angles = getattr(session, "last_angles", None)
        self.arm = PlanarArm(spec.links, spec.joint_limits, thickness=spec.thickness)
        self.frame = frame = ArmFrame.beside(layout.height, layout.width, self.arm.reach)
        scene = self.client.scene
        self.nodes["table"] = scene.add_box(
            f"{ROOT}/table",
            color=TABLE_RGB,
            dimensions=(frame.side, frame.side, 0.01 * frame.side),
            position=(*frame.centre, -0.005 * frame.side),
            cast_shadow=False,
        )
        for k, (x, y, r) in enumerate(spec.circles):
            self.nodes[f"post{k}"] = scene.add_cylinder(
                f"{ROOT}/post{k}",
                radius=max(r * frame.scale, 1e-3),
                height=frame.post_height,
                color=POST_RGB,
                position=frame.xyz((x, y), z=frame.post_height / 2.0),
            )
        radius = max(0.5 * spec.thickness * frame.scale, 0.012 * frame.side)
        for i, length in enumerate(self.arm.link_lengths):
            self.nodes[f"link{i}"] = scene.add_cylinder(
                f"{ROOT}/link{i}",
                radius=radius,
                height=float(length) * frame.scale,  # links are rigid: only moved, never resized
                color=LINK_RGB,
                cast_shadow=False,
            )
        for j in range(self.arm.links + 1):
            last = j == self.arm.links
            self.nodes[f"joint{j}"] = scene.add_icosphere(
                f"{ROOT}/joint{j}",
                radius=(2.2 if last else 1.7) * radius,
                color=TIP_RGB if last else JOINT_RGB,
                subdivisions=2,
                cast_shadow=False,
            )
        if state.goal is not None:
            tip = self.arm.tip(state.goal)
            self.nodes["goal"] = scene.add_icosphere(
                f"{ROOT}/goal",
                radius=2.2 * radius,
                color=GOAL_RGB,
                opacity=0.6,
                position=frame.xyz(tip),
                cast_shadow=False,
            )
        right = frame.centre[0] + frame.side / 2.0
        major = 0.28 * layout.height  # the torus north of the field and the table
        self.torus = TorusNodes(
            self.client,
            state.cspace,
            centre=(right / 2.0, 1.1 * layout.height + 1.45 * major),
            major=major,
        )
        self.show_lta(session)
        if state.start is not None:
            self.set_pose(np.asarray(state.start, dtype=float))
        if aim:
            # from the south, high enough for field and table, a little right of their
            # middle: the control panel covers the right of the view
            middle = (0.56 * right, 0.8 * layout.height)
            self.client.camera.position = (middle[0], -0.6 * right, 0.75 * right)
            self.client.camera.look_at = (*middle, 0.0)

    def set_pose(self, q: np.ndarray) -> None:
        """Put the links and joints at pose ``q`` [rad]."""
        if self.arm is None:
            return
        self.pose = np.asarray(q, dtype=float)
        pts = [self.frame.xyz(p) for p in self.arm.points(self.pose)]
        for i in range(self.arm.links):
            position, wxyz, _ = link_pose(pts[i], pts[i + 1])
            link = self.nodes[f"link{i}"]
            link.position = position
            link.wxyz = wxyz
        for j, p in enumerate(pts):
            self.nodes[f"joint{j}"].position = p
        if self.torus is not None:
            self.torus.show_pose(self.pose)

    def show_lta(self, session) -> None:
        """Colour the torus by the session's LTA now."""
        if self.torus is not None:
            self.torus.show_lta(session.lta)

    def start(self, event: dict, *, finished: bool = False) -> None:
        """Walk the joint path of a ``path`` event (arm sessions send ``angles``)."""
        angles = event.get("angles")
        if angles is None and finished:  # a new view shows the session's last plan
            angles = self._last_angles
        if self.arm is None or not angles:
            self.walk = None
            return
        self.walk = ArmWalk(angles)
        if finished:
            self.walk.t = len(self.walk.angles) - 1.0
        self.set_pose(self.walk.pose())

    def advance(self, dt: float, speed: float) -> None:
        """Move ``dt`` seconds on at ``speed`` path poses per second."""
        if self.walking:
            self.set_pose(self.walk.advance(dt, speed))
