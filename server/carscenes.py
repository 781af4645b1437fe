"""The configuration-space scenes the API opens (``POST /api/car/scene``): each a viser
server of its own (``server.scene.car.start_car_scene``) on ``127.0.0.1`` and a free port,
for one plan's lattice, the car driving along its path.  At most the server's
``car_scenes`` are open: opening one more stops the oldest (its id is in the answer's
``closed``); ``DELETE /api/car/scene/{id}`` stops one, the server's shutdown every one.

The scenes listen on the loopback interface only: their address is for a browser on the
machine that runs the server.
"""

from __future__ import annotations

import secrets
import threading
from collections import OrderedDict

from neurofield.server import cars

#: The default of the ``car_scenes`` setting: C-space scenes open at once.
DEFAULT_LIMIT = 2
HOST = "127.0.0.1"


class CarScenes:
    """The open scenes, oldest first (thread-safe)."""

    def __init__(self, limit: int = DEFAULT_LIMIT) -> None:
        self.limit = int(limit)
        self._open: OrderedDict[str, object] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        with self._lock:
            return len(self._open)

    def ids(self) -> list[str]:
        with self._lock:
            return list(self._open)

    def get(self, scene_id: str):
        with self._lock:
            return self._open.get(scene_id)

    def open(self, body, settings, library) -> dict:
        """Plan ``body`` (a ``CarPlanRequest``; its field is not sent) and serve its
        lattice and path; the answer of ``POST /api/car/scene``.  ``ValueError`` /
        ``TooLarge`` / ``NotFound`` as ``POST /api/car/plan``'s."""
        from neurofield.server.scene.car import start_car_scene

        body = body.model_copy(update={"include_field": False, "nav_path": False})
        space = cars.space_for(body, settings, library)
        result = space.plan(
            (body.start.x, body.start.y, body.start.theta),
            (body.goal.x, body.goal.y, body.goal.theta),
            body.engine,
            position_tolerance=body.position_tolerance,
            heading_tolerance=body.heading_tolerance,
            heuristic_weight=body.heuristic_weight,
            analytic_expansion=body.analytic_expansion,
        )
        handle = start_car_scene(space, result, host=HOST, port=0, settings=settings)
        scene_id = secrets.token_hex(6)
        closed = []
        with self._lock:
            self._open[scene_id] = handle
            while len(self._open) > self.limit:
                old_id, old = self._open.popitem(last=False)
                closed.append((old_id, old))
        for _, old in closed:
            old.stop()
        return {
            "id": scene_id,
            "url": f"http://{HOST}:{handle.port}/",
            "port": handle.port,
            "reached": bool(result.reached),
            "reason": result.reason,
            "voxels": len(handle.voxels.centres),
            "factor": int(handle.voxels.factor),
            "poses": 0 if handle.poses is None else len(handle.poses),
            "open": len(self),
            "limit": self.limit,
            "closed": [old_id for old_id, _ in closed],
        }

    def close(self, scene_id: str) -> bool:
        """Stop scene ``scene_id``; False when no such scene is open."""
        with self._lock:
            handle = self._open.pop(scene_id, None)
        if handle is None:
            return False
        handle.stop()
        return True

    def close_all(self) -> None:
        with self._lock:
            handles = list(self._open.values())
            self._open.clear()
        for handle in handles:
            handle.stop()
