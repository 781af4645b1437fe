"""Car-like robots: ``POST /api/car/plan`` plans a vehicle on a map's heading lattice."""

from __future__ import annotations

from fastapi import APIRouter, Request
from neurofield.server import cars, offload
from neurofield.server.deps import LibraryDep, SettingsDep
from neurofield.server.errors import error_responses
from neurofield.server.schemas.car import CarPlanRequest, CarPlanResponse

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
