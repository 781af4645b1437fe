"""The thin layer between arm requests and ``core.cspace``: checks, the C-space, JSON.

An :class:`ArmSpec` is what a request (or an arm session) says about the arm and its
workspace; :func:`check_spec` holds it to the settings' limits, :func:`build` turns it into
a ``core.cspace.CSpace`` and :func:`plan_json` answers ``POST /api/arm/plan``. Errors are
``ValueError("<field>: <problem>")`` (422) or ``TooLarge`` (413), named as on the wire.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from neurofield.core.cspace import CSpace, PlanarArm
from neurofield.server import grids, planning
from neurofield.server.errors import TooLarge

# core's argument names -> the request's field names
_CORE_NAMES = {
    "link_lengths": "links",
    "joint_limits": "joint_limits",
    "thickness": "thickness",
    "circles": "circles",
    "polygons": "polygons",
}


@dataclasses.dataclass(frozen=True)
class ArmSpec:
    """An arm and its workspace, as plain tuples [m, rad] (hashable, JSON-ready)."""

    links: tuple[float, ...]
    resolution: int
    circles: tuple[tuple[float, float, float], ...] = ()
    polygons: tuple[tuple[tuple[float, float], ...], ...] = ()
    thickness: float = 0.0
    joint_limits: tuple[tuple[float, float] | None, ...] | None = None

    @classmethod
    def from_body(cls, body: dict) -> ArmSpec:
        """From a request's fields (pydantic already checked their types)."""
        limits = body.get("joint_limits")
        return cls(
            links=tuple(float(v) for v in body["links"]),
            resolution=int(body["resolution"]),
            circles=tuple(tuple(float(v) for v in c) for c in body.get("circles") or ()),
            polygons=tuple(
                tuple(tuple(float(v) for v in p) for p in poly)
                for poly in body.get("polygons") or ()
            ),
            thickness=float(body.get("thickness") or 0.0),
            joint_limits=None
            if limits is None
            else tuple(None if lim is None else (float(lim[0]), float(lim[1])) for lim in limits),
        )

    def to_json(self) -> dict:
        return {
            "links": list(self.links),
            "resolution": self.resolution,
            "circles": [list(c) for c in self.circles],
            "polygons": [[list(p) for p in poly] for poly in self.polygons],
            "thickness": self.thickness,
            "joint_limits": None
            if self.joint_limits is None
            else [None if lim is None else list(lim) for lim in self.joint_limits],
        }

    def replace(self, **changes) -> ArmSpec:
        return dataclasses.replace(self, **changes)


def check_spec(spec: ArmSpec, settings, *, links: int | None = None) -> ArmSpec:
    """``spec`` within the settings' limits (``links``: exactly that many links)."""
    n = len(spec.links)
    if links is not None and n != links:
        raise ValueError(
            f"links: an arm session holds {links} links (its C-space streams as a 2-D sheet), "
            f"got {n}"
        )
    if n > settings.arm_max_links:
        raise ValueError(f"links: at most {settings.arm_max_links} links, got {n}")
    r = spec.resolution
    if not 3 <= r <= settings.arm_max_resolution:
        raise ValueError(f"resolution: must be from 3 to {settings.arm_max_resolution}, got {r}")
    cells = r**n
    if cells > settings.arm_max_cells:
        raise TooLarge(
            f"resolution: {r}^{n} = {cells} C-space cells is over the limit of "
            f"{settings.arm_max_cells} cells"
        )
    count = len(spec.circles) + len(spec.polygons)
    if count > settings.arm_max_obstacles:
        raise ValueError(
            f"circles: {count} circles and polygons is over the limit of "
            f"{settings.arm_max_obstacles} obstacles"
        )
    if spec.joint_limits is not None and len(spec.joint_limits) != n:
        raise ValueError(
            f"joint_limits: one [lo, hi] or null per link ({n}), got {len(spec.joint_limits)}"
        )
    return spec


def _named(exc: ValueError) -> ValueError:
    """core's ``"link_lengths[1] must be ..."`` as ``"links[1]: must be ..."``."""
    text = str(exc)
    for core_name, field in _CORE_NAMES.items():
        if text.startswith(core_name):
            head, _, rest = text.partition(" ")
            return ValueError(f"{field}{head[len(core_name) :]}: {rest}")
    return exc


def build(spec: ArmSpec) -> CSpace:
    """The C-space of ``spec`` (``ValueError`` named as the request's fields)."""
    try:
        arm = PlanarArm(spec.links, spec.joint_limits, thickness=spec.thickness)
        return arm.cspace(
            circles=spec.circles or None,
            polygons=[np.asarray(p) for p in spec.polygons],
            resolution=spec.resolution,
        )
    except ValueError as exc:
        raise _named(exc) from None


def check_pose(cs: CSpace, name: str, q) -> tuple[float, ...]:
    """``q`` as a tuple of finite angles of the arm's length, and its cell free."""
    q = tuple(float(v) for v in q)
    n = cs.arm.links
    if len(q) != n or not all(math.isfinite(v) for v in q):
        raise ValueError(f"{name}: must be {n} finite joint angles [rad], got {list(q)}")
    cs.check_pose(q, name)
    return q


def packed_cspace(cs: CSpace) -> dict:
    """The C-space as a packed grid (docs/design.md §10.2: base64 bits, C order, 1 = free)."""
    return grids.packed_grid(cs.free)


def plan_json(spec: ArmSpec, start, goal, params: dict, *, include_cspace: bool) -> dict:
    """The body of ``POST /api/arm/plan``."""
    cs = build(spec)
    start = check_pose(cs, "start", start)
    goal = check_pose(cs, "goal", goal)
    options = planning.plan_options(params)
    with planning.wire_errors():
        out = cs.plan(start, goal, options)
    data = path_json(out, cs)
    if include_cspace:
        data["cspace"] = packed_cspace(cs)
    return data


def path_json(path, cs: CSpace) -> dict:
    """An ``ArmPath`` as JSON, with the engine's reason and the grid's layout."""
    data = path.to_dict()
    data["cost"] = data["cost"] if math.isfinite(data["cost"]) else None
    data["engine_reason"] = path.result.engine_reason
    data["resolution"] = cs.resolution
    data["periodic"] = list(cs.periodic)
    data["origins"] = list(cs.origins)
    return data
