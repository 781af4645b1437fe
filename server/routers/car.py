"""Car-like robots: ``POST /api/car/plan`` plans a vehicle on a map's heading lattice;
``POST /api/car/scene`` opens that lattice in 3-D (``server.carscenes``)."""

from __future__ import annotations

from fastapi import APIRouter, Request, Response
from neurofield.server import cars, offload
from neurofield.server.deps import LibraryDep, SettingsDep
from neurofield.server.errors import NotFound, error_responses
from neurofield.server.schemas.car import CarPlanRequest, CarPlanResponse, CarSceneOut

router = APIRouter(prefix="/api/car", tags=["car"])


@router.post(
    "/plan",
    response_model=CarPlanResponse,
    responses=error_responses(404, 413, 422),
)
async def plan(
    body: CarPlanRequest, settings: SettingsDep, library: LibraryDep, request: Request
) -> dict:
    """Plan a car-like ``vehicle`` from pose ``start`` to pose ``goal`` [m, m, rad] on
    ``grid`` (or the stored ``map``, in its own resolution and origin by default).

    The poses snap to the heading lattice (the cell holding them, the nearest heading bin;
    ``start`` and ``goal`` in the answer say by how much).  Every pose of ``poses`` keeps
    the footprint off every blocked cell; ``reverse`` flags the poses driven backwards.
    A footprint that fits nowhere, a start or goal in collision and a pose off the map are
    422s; an unreachable goal is not an error: ``reached`` is false and ``reason`` says why.
    """
    return await offload.planned(request, cars.plan_json, body, settings, library)


@router.post(
    "/scene",
    response_model=CarSceneOut,
    status_code=201,
    responses=error_responses(404, 413, 422),
)
async def open_scene(
    body: CarPlanRequest, settings: SettingsDep, library: LibraryDep, request: Request
) -> dict:
    """Open the configuration space of a plan in 3-D: the body is ``POST /api/car/plan``'s
    (its ``include_field`` and ``nav_path`` are ignored); the server plans it and serves
    the lattice's blocked states as voxels (``theta`` up), the path through them and the
    car driving along it (a ``pose`` slider, ``drive`` to play it) on a viser server of its
    own on 127.0.0.1.  The answer's ``url`` is its page.  At most ``car_scenes`` are open
    (``NEUROFIELD_CAR_SCENES``): one more stops the oldest (``closed``)."""
    scenes = request.app.state.car_scenes
    return await offload.planned(request, scenes.open, body, settings, library)


@router.delete("/scene/{scene_id}", status_code=204, responses=error_responses(404))
async def close_scene(scene_id: str, request: Request) -> Response:
    """Stop a configuration-space scene (its port is free again)."""
    if not request.app.state.car_scenes.close(scene_id):
        raise NotFound(f"scene: no open scene with id {scene_id!r}")
    return Response(status_code=204)
