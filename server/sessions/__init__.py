"""Field sessions: a world (grid, start, goal, params), its running ``core.NeuralField`` and
everyone watching it. A session is built from parts with one job each, which hear of the
session's edits through events (``_events.Hub``) rather than reading each other's state:

- ``_world.World``: what a session plans in, an immutable value, and the functions that
  check a change of it;
- ``_session.Session``: the parts put together, the changes of its world, the events its
  listeners get, its lifetime;
- ``_running.RunningField``: the field, what readers see of it, steps and runs in chunks;
- ``_robot.Robot`` and ``_movers.Movers``: the robot that walks the field and the moving
  obstacles it keeps out of the way of;
- ``_fleet.Fleet``: many agents walking at once on ``core.mapf`` plans, replanned together
  when the map is edited;
- ``_car.Car``: a car-like robot walking a ``core.vehicle`` plan pose by pose, replanned
  from its pose when the map is edited;
- ``_planning.Planner``: ``core.plan`` on the session's world;
- ``_ticker.Player`` and ``_ticker.Ticker``: whether a session plays, and the thread that
  plays it (the event loop never ticks);
- ``_summary``: a session as its REST JSON;
- ``_manager.SessionManager``: all sessions, their limits and idle eviction;
- ``_events``: the edits the parts react to, the listeners, and the lock long work hands
  over between chunks;
- ``_arm.ArmSession``: a session whose world is an arm among obstacles (its C-space torus).
"""

from neurofield.server.sessions._arm import ARM_LINKS, ArmSession, ArmState, arm_state
from neurofield.server.sessions._car import DEFAULT_MAX_STATES as CAR_MAX_STATES
from neurofield.server.sessions._fleet import DEFAULT_TIME_LIMIT as FLEET_TIME_LIMIT
from neurofield.server.sessions._fleet import MAX_FLEET_AGENTS
from neurofield.server.sessions._manager import DEFAULT_MAX_STEP_TICKS, SessionManager
from neurofield.server.sessions._running import Snapshot
from neurofield.server.sessions._session import Session
from neurofield.server.sessions._world import World

__all__ = [
    "ARM_LINKS",
    "CAR_MAX_STATES",
    "DEFAULT_MAX_STEP_TICKS",
    "FLEET_TIME_LIMIT",
    "MAX_FLEET_AGENTS",
    "ArmSession",
    "ArmState",
    "Session",
    "SessionManager",
    "Snapshot",
    "World",
    "arm_state",
]
