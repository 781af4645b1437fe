"""Field sessions: a world (grid, start, goal, params), its running ``core.NeuralField`` and
everyone watching it.

- ``_session.Session``: the state, its changes and the events its listeners get;
- ``_running.Running``: steps and runs in chunks, playing (mixed into ``Session``);
- ``_planning.Planning``: ``core.plan`` on the session's world (mixed into ``Session``);
- ``_ticker.Ticker``: the thread that plays a session (the event loop never ticks);
- ``_manager.SessionManager``: all sessions, their limits and idle eviction;
- ``_events``: the listeners and the lock long work hands over between chunks;
- ``_arm.ArmSession``: a session whose world is an arm among obstacles (its C-space torus).
"""

from neurofield.server.sessions._arm import ARM_LINKS, ArmSession, ArmState, arm_state
from neurofield.server.sessions._manager import DEFAULT_MAX_STEP_TICKS, SessionManager
from neurofield.server.sessions._session import Session, Snapshot, World

__all__ = [
    "ARM_LINKS",
    "DEFAULT_MAX_STEP_TICKS",
    "ArmSession",
    "ArmState",
    "Session",
    "SessionManager",
    "Snapshot",
    "World",
    "arm_state",
]
