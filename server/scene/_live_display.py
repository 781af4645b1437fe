"""The session's own robot and its moving obstacles on the scene, from their events
(``robot``, ``movers``): every viewer of the session sees the same robot walk and re-route
as the map changes (the page draws them too)."""

from __future__ import annotations

from neurofield.server.scene._field_nodes import FieldNodes

STATE_RGB = {
    "walking": (90, 210, 255),
    "reached": (76, 211, 138),
    "blocked": (255, 93, 115),
}
IDLE_RGB = (200, 210, 230)
MOVER_RGB = (180, 120, 255)


class LiveDisplay:
    """The server robot (a cyan sphere) and the movers (violet blocks) of one client view."""

    def __init__(self, field: FieldNodes) -> None:
        self.field = field
        self.robot: dict | None = None  # the newest robot event (or session JSON's robot)
        self.movers: list[dict] = []
        self._robot_node = None
        self._mover_nodes: list = []

    def clear(self) -> None:
        if self._robot_node is not None:
            self._robot_node.remove()
            self._robot_node = None
        for node in self._mover_nodes:
            node.remove()
        self._mover_nodes = []

    def forget(self) -> None:
        """Another session: nothing of the old one's robot and movers stays."""
        self.clear()
        self.robot, self.movers = None, []

    def show(self) -> None:
        """Draw what is known (after a rebuild too)."""
        self.show_robot(self.robot)
        self.show_movers(self.movers)

    def show_robot(self, robot: dict | None) -> None:
        self.robot = robot
        layout = self.field.layout
        if robot is None or layout is None or robot.get("cell") is None:
            if self._robot_node is not None:
                self._robot_node.remove()
                self._robot_node = None
            return
        cell = tuple(int(v) for v in robot["cell"])
        x, y = layout.cell_xy(cell)
        position = (x, y, self.field.top_at(cell) + 1.2 * layout.factor)
        color = STATE_RGB.get(robot.get("state"), IDLE_RGB)
        if self._robot_node is not None:
            self._robot_node.remove()
        self._robot_node = self.field.client.scene.add_icosphere(
            "/neurofield/server-robot",
            radius=1.2 * layout.factor,
            color=color,
            subdivisions=2,
            position=position,
            cast_shadow=False,
            receive_shadow=False,
        )

    def show_movers(self, movers: list[dict]) -> None:
        self.movers = list(movers)
        for node in self._mover_nodes:
            node.remove()
        self._mover_nodes = []
        layout = self.field.layout
        if layout is None:
            return
        scene = self.field.client.scene
        for i, m in enumerate(self.movers):
            (r0, c0), (r1, c1) = m["cells"]
            h, w = r1 - r0 + 1, c1 - c0 + 1
            x0, y0 = layout.cell_xy((r0, c0))
            x1, y1 = layout.cell_xy((r1, c1))
            top = max(self.field.top_at((r0, c0)), self.field.top_at((r1, c1)))
            height = 3.0 * layout.factor
            self._mover_nodes.append(
                scene.add_box(
                    f"/neurofield/movers/{i}",
                    color=MOVER_RGB,
                    dimensions=(w, h, height),
                    position=((x0 + x1) / 2, (y0 + y1) / 2, top + height / 2),
                    cast_shadow=False,
                    receive_shadow=False,
                )
            )
