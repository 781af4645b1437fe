"""``CarPath``: a plan on the heading lattice, in metres, with its ROS ``nav_msgs/Path`` form."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class CarPath:
    """What :meth:`CarSpace.plan` found.

    Attributes
    ----------
    reached : bool
    cost : float [m] -- the lattice cost: each primitive's length (times ``reverse_penalty``
        when reversing) and each direction change's penalty, rounded up to a whole tick
        (``resolution / ticks_per_cell``); ``inf`` when not reached
    length : float [m] -- the path's exact arc length
    poses : (k, 3) float64 -- ``x, y`` [m] and ``theta`` [rad, continuous along the path:
        no jumps of 2 pi] from the start state to the goal state, consecutive poses at most
        ``resolution / 4`` of arc length apart
    reverse : (k,) bool -- the pose is driven backwards (the first pose takes the first
        move's gear)
    states : (m, 3) int64 -- the lattice states passed, ``(row, col, heading bin)``
    primitives : list of dict -- the moves between them (start and end bin, ``dx, dy``
        [cells], ``word``, ``reverse``, ``length`` [m])
    engine : str -- ``"exact"``, ``"astar"``, ``"field"`` or ``"hybrid"``
    expansions : int -- states expanded (searches) or neurons fired (field)
    ticks : int or None -- the field's ticks until the start's neuron fired
    start, goal : dict -- the pose asked for, the lattice state it snapped to and by how much
    reason : str or None -- why not reached
    cost_field : (H, W, headings) float64 or None -- the lattice cost [m] to the goal from every
        state (``inf``: unreachable), kept by ``plan(..., keep_field=True)`` on the field
    optimal : bool -- the cost is the lattice optimum (every engine but ``"hybrid"``)
    weight : float -- the cost is at most this times the lattice optimum (``"hybrid"``'s
        ``heuristic_weight``; 1 for the exact engines)
    analytic_tries : int -- ``"hybrid"``: obstacle-free curves to the goal tried (the last
        moves are such a curve when they are marked ``analytic``)
    """

    reached: bool
    cost: float
    length: float
    poses: np.ndarray
    reverse: np.ndarray
    states: np.ndarray
    primitives: list
    engine: str
    expansions: int
    ticks: int | None
    start: dict
    goal: dict
    reason: str | None = None
    warnings: list = field(default_factory=list)
    cost_field: np.ndarray | None = field(default=None, repr=False)
    optimal: bool = True
    weight: float = 1.0
    analytic_tries: int = 0

    @property
    def cusps(self) -> int:
        """How many times the path changes between forward and reverse."""
        gears = [p["reverse"] for p in self.primitives]
        return sum(a != b for a, b in itertools.pairwise(gears))

    def to_dict(self) -> dict:
        """JSON-ready plain types (``cost`` is ``None`` when not reached)."""
        return {
            "reached": bool(self.reached),
            "cost": float(self.cost) if math.isfinite(self.cost) else None,
            "length": float(self.length),
            "poses": self.poses.tolist(),
            "reverse": [bool(v) for v in self.reverse],
            "states": self.states.tolist(),
            "primitives": list(self.primitives),
            "cusps": self.cusps,
            "engine": self.engine,
            "expansions": int(self.expansions),
            "ticks": None if self.ticks is None else int(self.ticks),
            "start": self.start,
            "goal": self.goal,
            "reason": self.reason,
            "warnings": list(self.warnings),
            "optimal": bool(self.optimal),
            "weight": float(self.weight),
            "analytic_tries": int(self.analytic_tries),
        }

    def to_nav_path(self, frame_id: str = "map") -> dict:
        """The poses as a ROS ``nav_msgs/Path`` message in JSON form (what rosbridge and
        ``rosidl`` JSON converters read): a header and ``geometry_msgs/PoseStamped`` poses
        whose orientation is the quaternion of a rotation by ``theta`` about ``z``.

        >>> p = CarPath(True, 0.0, 0.0, np.array([[1.0, 2.0, math.pi]]), np.zeros(1, bool),
        ...             np.zeros((1, 3), int), [], "exact", 0, None, {}, {})
        >>> q = p.to_nav_path()["poses"][0]["pose"]
        >>> q["position"], {k: round(v, 6) for k, v in q["orientation"].items()}
        ({'x': 1.0, 'y': 2.0, 'z': 0.0}, {'x': 0.0, 'y': 0.0, 'z': 1.0, 'w': 0.0})
        """
        header = {"frame_id": frame_id, "stamp": {"sec": 0, "nanosec": 0}}
        poses = []
        for x, y, theta in self.poses.tolist():
            th = math.remainder(theta, 2.0 * math.pi)  # in [-pi, pi]: w >= 0
            poses.append(
                {
                    "header": header,
                    "pose": {
                        "position": {"x": x, "y": y, "z": 0.0},
                        "orientation": {
                            "x": 0.0,
                            "y": 0.0,
                            "z": math.sin(th / 2.0),
                            "w": math.cos(th / 2.0),
                        },
                    },
                }
            )
        return {"header": header, "poses": poses}
