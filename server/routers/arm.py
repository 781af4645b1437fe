"""A planar arm in its configuration space: stateless plans and arm sessions.

``POST /api/arm/plan`` builds the C-space of ``links`` among ``circles`` / ``polygons``
(``core.cspace``) and plans on it; arm sessions (``/api/arm/sessions``) hold an arm
instead of a grid, their field runs on the C-space torus and streams like any session
(``/api/sessions/{id}/stream``, step, play, ...), and a PATCH of the arm's obstacles
rebuilds the C-space and restarts the wave.
"""

from __future__ import annotations

from fastapi import APIRouter, Request
from neurofield.server import arms, offload, planning
from neurofield.server.deps import SessionsDep, SettingsDep
from neurofield.server.errors import error_responses
from neurofield.server.schemas import (
    ArmPlanRequest,
    ArmPlanResponse,
    ArmSessionCreate,
    ArmSessionPatch,
    SessionOut,
)
from neurofield.server.sessions import ArmSession, arm_state

router = APIRouter(prefix="/api/arm", tags=["arm"])

SPEC_FIELDS = ("links", "circles", "polygons", "thickness", "joint_limits", "resolution")


def _plan(body: ArmPlanRequest, settings) -> dict:
    spec = arms.check_spec(arms.ArmSpec.from_body(body.model_dump()), settings)
    params = planning.merge_params(
        None, body.model_dump(include={"metric", "corner_cutting", "engine"})
    )
    # the work budget of /api/plan, over the C-space's cells (the build is the big lane's too)
    cells = spec.resolution ** len(spec.links)
    work = planning.check_work(cells, 1, params, settings, grid="resolution")
    return offload.in_its_lane(
        work,
        settings,
        lambda: arms.plan_json(
            spec, body.start, body.goal, params, include_cspace=body.include_cspace
        ),
    )


@router.post(
    "/plan",
    response_model=ArmPlanResponse,
    response_model_exclude_none=False,
    responses=error_responses(413, 422),
)
async def plan(body: ArmPlanRequest, settings: SettingsDep, request: Request) -> dict:
    """Plan the arm from pose ``start`` to pose ``goal`` [rad] through its C-space.

    The C-space has ``resolution`` cells per joint, periodic on the joints without limits;
    a cell is blocked when any pose in it may collide (the sweep bound of ``core.cspace``),
    so moving linearly between consecutive poses of ``path`` never collides. An unreachable
    goal is not an error: ``reached`` is false and ``reason`` says why.

    The work budget is ``/api/plan``'s, over the C-space's cells (resolution ** links):
    over NEUROFIELD_MAX_PLAN_WORK a 413; over NEUROFIELD_BIG_PLAN_WORK the plan (and the
    C-space's build) waits for its turn in the big plans' lane and stops once its client
    goes.
    """
    return await offload.planned(request, _plan, body, settings)


def _arm_session(sessions, session_id: str) -> ArmSession:
    session = sessions.get(session_id)
    if not isinstance(session, ArmSession):
        raise ValueError(f"session: {session_id!r} holds a grid, not an arm")
    return session


@router.post(
    "/sessions",
    status_code=201,
    response_model=SessionOut,
    responses=error_responses(413, 422, 429),
)
def create_session(body: ArmSessionCreate, sessions: SessionsDep, settings: SettingsDep) -> dict:
    """A session on a 2-link arm: its grid is the C-space torus (``resolution`` squared)."""
    given = body.model_dump(include=set(SPEC_FIELDS), exclude_none=True)
    state = arm_state(arms.ArmSpec.from_body(given), body.start, body.goal, settings)
    params = None if body.params is None else body.params.model_dump(exclude_unset=True)
    return sessions.create_arm(state, params).summary()


@router.patch(
    "/sessions/{session_id}",
    response_model=SessionOut,
    responses=error_responses(404, 413, 422),
)
def patch_session(
    session_id: str, body: ArmSessionPatch, sessions: SessionsDep, settings: SettingsDep
) -> dict:
    """Change the arm, its obstacles, the resolution or the start/goal poses [rad]; the
    C-space is rebuilt and the wave restarts (``reset`` event with reason ``arm``)."""
    session = _arm_session(sessions, session_id)
    given = body.model_fields_set
    changes = {}
    spec = arms.ArmSpec.from_body(
        {**session.arm.spec.to_json(), **body.model_dump(include=given & set(SPEC_FIELDS))}
    )
    for name in given & set(SPEC_FIELDS):
        changes[name] = getattr(spec, name)
    session.change_arm(settings, spec_changes=changes, start=body.start, goal=body.goal)
    return session.summary()


@router.post(
    "/sessions/{session_id}/path",
    response_model=ArmPlanResponse,
    responses=error_responses(404, 422),
)
def path(session_id: str, sessions: SessionsDep) -> dict:
    """Plan on the arm session (its poses and params); viewers get a ``path`` event whose
    ``path`` is the cells and ``angles`` / ``tip`` the joint path."""
    return _arm_session(sessions, session_id).arm_plan_json()
