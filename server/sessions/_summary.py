"""A session as its REST JSON (``SessionSummary``, and ``SessionOut`` with the grid), read
from the session's public views: the world and the snapshot are immutable values, so no
lock is taken."""

from __future__ import annotations

from neurofield.server import costs, grids, pieces, planning


def summary_json(session, *, rows: bool, grid_form: str | None, later: list | None) -> dict:
    """See ``Session.summary``."""
    world, snap = session.world, session.snapshot
    shape = world.free.shape
    height, width = grids.plane(shape)
    out = {
        "id": session.id,
        "shape": list(shape),
        "height": height,
        "width": width,
        "periodic": list(world.flags),
        "start": None if world.start is None else list(world.start),
        "goal": None if world.goal is None else list(world.goal),
        "goals": [list(g) for g in world.goals],
        "has_cost": world.cost is not None,
        "params": planning.merge_params(world.params, None),
        "tick": snap.tick,
        "active_count": snap.active_count,
        "start_active": snap.start_active,
        "reached_tick": session.reached_tick,
        "playing": session.playing,
        "fps": session.fps,
        "viewers": session.viewers,
        "warnings": session.warnings,
        "settled": session.settled,
        "robot": session.robot.json(),
        "movers": session.movers.json(),
        "fleet": session.fleet.json(),
        "car": session.car.json(),
        "inhibition_bound": planning.inhibition_bound_json(
            len(shape), float(world.params["disturbance"])
        ),
        "inhibition_range": planning.inhibition_range(len(shape)),
        "resolution": None if world.frame is None else world.frame.resolution,
        "origin": None if world.frame is None else list(world.frame.origin),
    }
    if rows:
        out.update(grid_and_cost(world, grid_form, later))
        # the cells the imported map left unknown, packed like a grid (bit 1 = unknown)
        out["unknown"] = None if world.unknown is None else grids.packed_grid(world.unknown)
    return out


def grid_and_cost(world, grid_form: str | None, later: list | None) -> dict:
    """A summary's ``grid`` and ``cost``; with ``later`` (a list) big ones are placeholders
    and ``(kind, array)`` goes on ``later`` for ``pieces.with_later`` (the same world's
    arrays: they are immutable)."""
    if later is None:
        return {"grid": grids.grid_json(world.free, grid_form), "cost": costs.cost_json(world.cost)}
    out = {}
    if pieces.rows_later(world.free, grid_form):
        later.append(("rows", world.free))
        out["grid"] = {"rows": list(pieces.ROWS_LATER)}
    else:
        out["grid"] = grids.grid_json(world.free, grid_form)
    if world.cost is not None and world.cost.size > pieces.STREAM_CELLS:
        later.append(("cost", world.cost))
        out["cost"] = costs.cost_placeholder(world.cost)
    else:
        out["cost"] = costs.cost_json(world.cost)
    return out
