"""The thin layer between car requests and ``core.vehicle``: the map, the lattice, JSON.

Lattices are cached (two, least recently used first out) by map content, cost layer,
frame and vehicle, so repeated plans on one map skip the configuration space and reuse the A*
heuristic's 2-D distance fields, which ``CarSpace`` caches per goal.  Errors are
``ValueError("<field>: <problem>")`` (422) or ``TooLarge`` (413), named as on the wire.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
from collections import OrderedDict

import numpy as np
from neurofield.core.vehicle import CarSpace, Vehicle
from neurofield.server import costs, grids, wire
from neurofield.server.errors import NotFound, TooLarge
from neurofield.server.schemas.car import MAX_FIELD_STATES

#: The most lattice states (cells x headings) one request may ask for: a 384 x 384 map at 72
#: headings is 10.6 million.
MAX_STATES = 12_000_000
#: Lattices kept: each holds its searches' work arrays, ~52 bytes a state (250 MB at 4.7
#: million states), so only a couple.
CACHE_SIZE = 2

_cache: OrderedDict[tuple, CarSpace] = OrderedDict()
_lock = threading.Lock()


def _map(body, settings, library) -> tuple[np.ndarray, float, tuple, np.ndarray | None]:
    """The grid, resolution, origin and cost layer a request names (a stored map's own
    frame and cost layer by default)."""
    meta = {}
    stored_cost = None
    if (body.grid is None) == (body.map is None):
        raise ValueError("grid: give exactly one of `grid` and `map`")
    if body.map is not None:
        try:
            stored = library.get(body.map)
        except KeyError:
            raise NotFound(f"map: no map named {body.map!r}") from None
        free = np.asarray(stored["free"], dtype=bool)
        meta = stored.get("meta") or {}
        stored_cost = stored.get("cost")
        field = "map"
    else:
        free = grids.free_from_grid(body.grid, max_cells=settings.max_cells, field="grid")
        field = "grid"
    if free.ndim != 2:
        raise ValueError(f"{field}: a car plans on a 2-D map, got {free.ndim} axes")
    resolution = body.resolution if body.resolution is not None else meta.get("resolution")
    if resolution is None:
        raise ValueError("resolution: required (metres per cell) for this map")
    origin = body.origin if body.origin is not None else meta.get("origin") or [0.0, 0.0]
    cost = getattr(body, "cost", None)
    if cost is not None:
        cost = costs.cost_from_json(cost, free.shape)
    elif stored_cost is not None:
        cost = np.asarray(stored_cost, dtype=np.float64)
    return free, float(resolution), tuple(float(v) for v in origin), cost


def space_for(body, settings, library) -> CarSpace:
    """The (cached) lattice of the request's vehicle on its map (and cost layer)."""
    free, resolution, origin, cost = _map(body, settings, library)
    v = body.vehicle
    if v.headings % 4:
        raise ValueError(f"vehicle.headings: must be a multiple of 4, got {v.headings}")
    states = free.size * v.headings * (2 if v.reverse and v.direction_change_penalty else 1)
    if states > MAX_STATES:
        raise TooLarge(
            f"grid: {free.shape[0]} x {free.shape[1]} cells at {v.headings} headings is "
            f"{states} lattice states, over the limit of {MAX_STATES}"
        )
    if getattr(body, "include_field", False) and free.size * v.headings > MAX_FIELD_STATES:
        raise TooLarge(
            f"include_field: {free.shape[0]} x {free.shape[1]} cells at {v.headings} headings "
            f"is {free.size * v.headings} states, over the limit of {MAX_FIELD_STATES}; plan "
            "without it or on fewer headings"
        )
    key = (
        hashlib.blake2b(np.packbits(free).tobytes(), digest_size=16).hexdigest(),
        free.shape,
        resolution,
        origin,
        json.dumps(v.model_dump(), sort_keys=True),
        None if cost is None else hashlib.blake2b(cost.tobytes(), digest_size=16).hexdigest(),
    )
    with _lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit
    space = vehicle_of(v).cspace(free, resolution=resolution, origin=origin, cost=cost)
    with _lock:
        _cache[key] = space
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return space


def vehicle_of(v) -> Vehicle:
    """The ``core.vehicle.Vehicle`` of a request's ``vehicle`` (``CarVehicle``);
    ``ValueError`` naming ``vehicle.<argument>``."""
    if v.headings % 4:
        raise ValueError(f"vehicle.headings: must be a multiple of 4, got {v.headings}")
    if v.footprint is not None and (v.length is not None or v.width is not None):
        raise ValueError("vehicle.footprint: give length and width or footprint, not both")
    if v.footprint is None:
        for name in ("length", "width"):
            if getattr(v, name) is None:
                raise ValueError(f"vehicle.{name}: required (or a footprint polygon)")
    try:
        return Vehicle(
            v.length,
            v.width,
            v.turning_radius,
            v.reverse,
            reverse_penalty=v.reverse_penalty,
            direction_change_penalty=v.direction_change_penalty,
            headings=v.headings,
            footprint=v.footprint,
        )
    except ValueError as exc:
        raise ValueError(f"vehicle.{exc}") from None


def put_car(session, body, settings) -> None:
    """``PUT /api/sessions/{id}/car``: the request's car on ``session``."""
    spec = {
        "vehicle": body.vehicle.model_dump(),
        "start": body.start.model_dump(),
        "goal": body.goal.model_dump(),
        "engine": body.engine,
        "heuristic_weight": body.heuristic_weight,
        "analytic_expansion": body.analytic_expansion,
        "position_tolerance": body.position_tolerance,
        "heading_tolerance": body.heading_tolerance,
    }
    session.set_car(
        vehicle_of(body.vehicle),
        spec,
        resolution=body.resolution,
        origin=body.origin,
        max_states=settings.car_max_states,
    )


def plan_json(body, settings, library) -> dict:
    """The body of ``POST /api/car/plan``."""
    began = time.perf_counter()
    space = space_for(body, settings, library)
    start = (body.start.x, body.start.y, body.start.theta)
    goal = (body.goal.x, body.goal.y, body.goal.theta)
    result = space.plan(
        start,
        goal,
        body.engine,
        position_tolerance=body.position_tolerance,
        heading_tolerance=body.heading_tolerance,
        keep_field=bool(body.include_field),  # the field engine's one wave gives both
        heuristic_weight=body.heuristic_weight,
        analytic_expansion=body.analytic_expansion,
    )
    out = result.to_dict()
    out["time"] = time.perf_counter() - began
    out["resolution"] = space.resolution
    out["origin"] = list(space.origin)
    if body.nav_path:
        out["nav_path"] = result.to_nav_path(body.frame_id)
    if body.include_field:
        cost = result.cost_field
        if cost is None:  # a search planned: the field's wave runs for the picture alone
            cost = space.cost_to_goal(
                goal,
                position_tolerance=body.position_tolerance,
                heading_tolerance=body.heading_tolerance,
            )
        out["field"] = wire.lta_base64(cost)
        out["field_shape"] = list(cost.shape)
        out["field_encoding"] = "base64"
        out["field_dtype"] = "<f4"
    return out
