"""The session's own robot, its moving obstacles, its fleet and its car on the scene, from
their events (``robot``, ``movers``, ``fleet``, ``car``): every viewer of the session sees
the same robot walk and re-route as the map changes (the page draws them too), the fleet's
plan in space-time: each agent's path a line going up one ``factor`` a tick (time up) from
where the plan was made, in the agent's colour (the fleet page's), and the agents as points
on their lines at the step they have walked to; and the car driving on the surface: its
footprint a prism at its pose (in its state's colour), its path a line over the surface,
forward and reverse runs in the car page's colours."""

from __future__ import annotations

import colorsys
import itertools

import numpy as np
from neurofield.server.scene._car_display import heading_wxyz, outline_of, prism, scene_xy
from neurofield.server.scene._field_nodes import FieldNodes

STATE_RGB = {
    "walking": (90, 210, 255),
    "reached": (76, 211, 138),
    "blocked": (255, 93, 115),
}
IDLE_RGB = (200, 210, 230)
MOVER_RGB = (180, 120, 255)
GOLDEN = 137.50776405003785  # [deg] the fleet page's hues, a golden angle apart
FLEET_TUBES = "/neurofield/fleet/tubes"
FLEET_AGENTS = "/neurofield/fleet/agents"
CAR_PATH = "/neurofield/car/path"
CAR_BODY = "/neurofield/car/body"
CAR_STATE_RGB = {  # the page's colours of a car's states (static/js/common/car.js)
    "planning": (201, 210, 227),
    "driving": (90, 209, 255),
    "reached": (76, 211, 138),
    "blocked": (255, 93, 115),
}
CAR_FORWARD_RGB = (94, 200, 229)
CAR_REVERSE_RGB = (255, 138, 101)


def agent_rgb(i: int) -> tuple[int, int, int]:
    """Agent ``i``'s colour, as the fleet page's ``agentColour(i)`` (static/js/fleet)."""
    hue = (i * GOLDEN + 12) % 360
    light = 0.62 if i % 2 == 0 else 0.55
    r, g, b = colorsys.hls_to_rgb(hue / 360, light, 0.78)
    return round(r * 255), round(g * 255), round(b * 255)


def fleet_segments(paths, cell_xy, base, dz: float) -> np.ndarray:
    """``(N, 2, 3)`` segments of the plan in space-time: agent ``i``'s cell ``k`` ticks after
    the plan at height ``base[i] + k * dz`` (a wait is a vertical segment)."""
    out = []
    for i, path in enumerate(paths):
        points = [(*cell_xy(tuple(c)), base[i] + k * dz) for k, c in enumerate(path)]
        out.extend(itertools.pairwise(points))
    return np.asarray(out, dtype=np.float32).reshape(-1, 2, 3)


class LiveDisplay:
    """The server robot (a cyan sphere) and the movers (violet blocks) of one client view."""

    def __init__(self, field: FieldNodes) -> None:
        self.field = field
        self.robot: dict | None = None  # the newest robot event (or session JSON's robot)
        self.movers: list[dict] = []
        self.fleet: dict | None = None  # the session's fleet JSON (cells and step kept current)
        self._robot_node = None
        self._mover_nodes: list = []
        self._fleet_nodes: list = []
        self._fleet_z0 = 0.0  # the height of the lines' tick 0
        self.car: dict | None = None  # the session's car JSON (pose and state kept current)
        self._car_nodes: dict = {}

    def clear(self) -> None:
        if self._robot_node is not None:
            self._robot_node.remove()
            self._robot_node = None
        for node in self._mover_nodes:
            node.remove()
        self._mover_nodes = []
        self._clear_fleet()
        self._clear_car()

    def _clear_car(self) -> None:
        for node in self._car_nodes.values():
            node.remove()
        self._car_nodes = {}

    def _clear_fleet(self) -> None:
        for node in self._fleet_nodes:
            node.remove()
        self._fleet_nodes = []

    def forget(self) -> None:
        """Another session: nothing of the old one's robot, movers and fleet stays."""
        self.clear()
        self.robot, self.movers, self.fleet, self.car = None, [], None, None

    def show(self) -> None:
        """Draw what is known (after a rebuild too)."""
        self.show_robot(self.robot)
        self.show_movers(self.movers)
        self.show_fleet(self.fleet)
        self.show_car(self.car)

    # -- the car -----------------------------------------------------------------------
    def car_event(self, event: dict) -> None:
        """A ``car`` event: the whole car (set, planning, replanned, gone) or a tick's step."""
        if event.get("reason") == "step":
            if self.car is not None:
                keys = ("pose", "index", "reverse", "state", "steps")
                self.car = {**self.car, **{k: event[k] for k in keys}}
                self._show_car_body()
            return
        self.show_car(event.get("car"))

    def _surface_at(self, xy) -> float:
        """The surface's height under scene point ``xy`` (0 off the map)."""
        cell = self.field.layout.cell_at(*xy)
        return 0.0 if cell is None else self.field.top_at(cell)

    def car_xy(self, pose) -> tuple[float, float]:
        """The scene point of a pose [m] of the car (its world frame)."""
        car = self.car
        return scene_xy(float(pose[0]), float(pose[1]), car["resolution"], car["origin"])

    def show_car(self, car: dict | None) -> None:
        self.car = car
        self._clear_car()
        layout = self.field.layout
        if car is None or layout is None:
            return
        path = car.get("path")
        lift = 0.3 * layout.factor
        if path and len(path["poses"]) >= 2:
            points = []
            for pose in path["poses"]:
                xy = self.car_xy(pose)
                points.append((*xy, self._surface_at(xy) + lift))
            segments = np.asarray(list(itertools.pairwise(points)), dtype=np.float32)
            gears = np.asarray(path["reverse"][1:], dtype=bool)
            rgb = np.where(gears[:, None], CAR_REVERSE_RGB, CAR_FORWARD_RGB).astype(np.uint8)
            self._car_nodes["path"] = self.field.client.scene.add_line_segments(
                CAR_PATH,
                points=segments,
                colors=np.repeat(rgb[:, None, :], 2, axis=1),
                thickness=3.0,
                thickness_units="screen",
            )
        outline = outline_of(car["vehicle"]) / car["resolution"]
        vertices, faces = prism(outline, max(1.0, 0.4 * float(np.ptp(outline[:, 1]))))
        self._car_nodes["body"] = self.field.client.scene.add_mesh_simple(
            CAR_BODY,
            vertices,
            faces,
            color=CAR_STATE_RGB.get(car.get("state"), IDLE_RGB),
            flat_shading=True,
            cast_shadow=False,
            receive_shadow=False,
        )
        self._show_car_body()

    def _show_car_body(self) -> None:
        """The car's prism at its pose, on the surface, in its state's colour."""
        node, car = self._car_nodes.get("body"), self.car
        if node is None or car is None:
            return
        xy = self.car_xy(car["pose"])
        node.position = (*xy, self._surface_at(xy))
        node.wxyz = heading_wxyz(float(car["pose"][2]))
        node.color = CAR_STATE_RGB.get(car.get("state"), IDLE_RGB)

    def fleet_event(self, event: dict) -> None:
        """A ``fleet`` event: a whole fleet (set, replanned, gone) or a tick's step."""
        if event.get("reason") == "step":
            if self.fleet is not None:
                keys = ("cells", "step", "steps", "state")
                self.fleet = {**self.fleet, **{k: event[k] for k in keys}}
                self._show_fleet_agents()
            return
        self.show_fleet(event.get("fleet"))

    def _fleet_base(self) -> float:
        """One height for tick 0 of every line (so a height is one tick for all agents):
        above the field's tops under the plan's cells."""
        cells = {tuple(c) for p in self.fleet["paths"] for c in p}
        return max(self.field.top_at(c) for c in cells) + self.field.layout.factor

    def show_fleet(self, fleet: dict | None) -> None:
        self.fleet = fleet
        self._clear_fleet()
        layout = self.field.layout
        if fleet is None or layout is None or not fleet.get("paths"):
            return
        colours = [agent_rgb(i) for i in range(len(fleet["paths"]))]
        self._fleet_z0 = self._fleet_base()  # once a plan: the steps only move the points
        base = [self._fleet_z0] * len(fleet["paths"])
        segments = fleet_segments(fleet["paths"], layout.cell_xy, base, layout.factor)
        if len(segments):
            per_agent = [len(p) - 1 for p in fleet["paths"]]
            rgb = np.repeat(np.asarray(colours, dtype=np.uint8), per_agent, axis=0)
            self._fleet_nodes.append(
                self.field.client.scene.add_line_segments(
                    FLEET_TUBES,
                    points=segments,
                    colors=np.repeat(rgb[:, None, :], 2, axis=1),
                    thickness=3.0,
                    thickness_units="screen",
                )
            )
        self._show_fleet_agents()

    def _show_fleet_agents(self) -> None:
        """The agents as points on their lines, at the step they have walked to."""
        fleet, layout = self.fleet, self.field.layout
        if fleet is None or layout is None or not fleet.get("paths"):
            return
        base, step, paths = self._fleet_z0, int(fleet["step"]), fleet["paths"]
        points = [
            (*layout.cell_xy(tuple(c)), base + min(step, len(paths[i]) - 1) * layout.factor)
            for i, c in enumerate(fleet["cells"])
        ]
        colours = [agent_rgb(i) for i in range(len(points))]
        node = self.field.client.scene.add_point_cloud(
            FLEET_AGENTS,
            points=np.asarray(points, dtype=np.float32),
            colors=np.asarray(colours, dtype=np.uint8),
            point_size=1.6 * layout.factor,
            point_shape="circle",
        )
        self._fleet_nodes = [n for n in self._fleet_nodes if n.name != FLEET_AGENTS] + [node]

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
