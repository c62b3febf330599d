"""Crowd workers' phase-1 endpoints: entry, next segment, answers, heartbeat, submit."""

from __future__ import annotations

import datetime as dt

from fastapi import APIRouter, Request, Response, status
from pydantic import BaseModel, Field
from sqlalchemy.orm import Session

from tracklabel.api.auth import set_session_cookie
from tracklabel.api.deps import (
    SESSION_COOKIE,
    CurrentUser,
    DatabaseDep,
    SessionDep,
    SettingsDep,
    client_address,
    in_one_thread,
    in_one_thread_with,
)
from tracklabel.api.params import Finite, FrameIndex, Id, LinkToken
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import SessionOut
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import User
from tracklabel.phase1 import campaigns, repository, service

router = APIRouter(prefix="/api/phase1", tags=["phase1"], route_class=TransactionalRoute)


class EnterIn(BaseModel):
    params: dict[str, str] = Field(default_factory=dict, max_length=20)


class CampaignRef(BaseModel):
    id: int
    name: str
    status: str


class EnterOut(SessionOut):
    campaign: CampaignRef


class VideoRef(BaseModel):
    id: int
    width: int
    height: int
    num_frames: int
    fps: float


class QueryRef(BaseModel):
    frame: int
    x: float
    y: float
    bbox: tuple[float, float, float, float] | None


class AnswerOut(BaseModel):
    frame: int
    visible: bool
    x: float | None
    y: float | None


class AssignmentOut(BaseModel):
    id: int
    task_id: int
    campaign: CampaignRef
    video: VideoRef
    query: QueryRef
    frames: list[int]
    answers: list[AnswerOut]
    expires_at: dt.datetime
    lease_seconds: int
    submitted: bool
    segment_index: int
    segment_count: int
    completion_code: str | None
    redirect_url: str | None


class AnswerIn(BaseModel):
    idempotency_key: str = Field(min_length=8, max_length=64)
    frame: FrameIndex
    visible: bool
    x: Finite | None = None
    y: Finite | None = None
    duration_ms: int | None = Field(default=None, ge=0, le=86_400_000)


class AnswersIn(BaseModel):
    answers: list[AnswerIn] = Field(min_length=1, max_length=500)


class SavedOut(BaseModel):
    idempotency_key: str
    frame: int


class SaveOut(BaseModel):
    saved: list[SavedOut]
    lease_active: bool


class HeartbeatOut(BaseModel):
    expires_at: dt.datetime


class SubmitOut(BaseModel):
    completion_code: str
    redirect_url: str | None
    consolidated: bool


def _assignment_out(a: service.Assignment) -> AssignmentOut:
    c = a.campaign
    done = a.lease.submitted_at is not None
    return AssignmentOut(
        id=a.lease.id,
        task_id=a.task.id,
        campaign=CampaignRef(id=c.id, name=c.name, status=c.status),
        video=VideoRef(
            id=a.video.id,
            width=a.video.width,
            height=a.video.height,
            num_frames=a.video.num_frames,
            fps=a.video.fps,
        ),
        query=QueryRef(frame=a.query.frame, x=a.query.x, y=a.query.y, bbox=a.query.bbox),
        frames=a.task.frames,
        answers=[
            AnswerOut(frame=f, visible=x.visible, x=x.x, y=x.y)
            for f, x in sorted(a.answers.items())
        ],
        expires_at=a.lease.expires_at,
        lease_seconds=c.lease_seconds,
        submitted=done,
        segment_index=a.task.segment_index,
        segment_count=a.segment_count,
        completion_code=c.completion_code if done else None,
        redirect_url=c.redirect_url if done else None,
    )


@router.post("/enter/{token}")
def enter(
    token: LinkToken,
    body: EnterIn,
    request: Request,
    response: Response,
    session: SessionDep,
    settings: SettingsDep,
) -> EnterOut:
    """A worker arrives through a campaign link with the crowd platform's ids."""
    cookie = request.cookies.get(SESSION_COOKIE)
    found = auth_service.resolve_session(session, cookie) if cookie else None
    user, campaign = campaigns.enter_campaign(
        session,
        settings.secret_key,
        token,
        body.params,
        address=client_address(request),
        browser_user=found[0] if found is not None else None,
        limits=settings.entry_limits,
    )
    issued = auth_service.start_session(session, user, settings.session_days)
    out = set_session_cookie(request, response, settings, issued)
    return EnterOut(
        user=out.user,
        csrf_token=out.csrf_token,
        campaign=CampaignRef(id=campaign.id, name=campaign.name, status=campaign.status),
    )


@router.get("/campaigns/resolve/{token}")
def resolve_campaign(
    token: LinkToken, _user: CurrentUser, session: SessionDep, settings: SettingsDep
) -> CampaignRef:
    """The campaign of a link. Resolving is no entry: a personal link's worker works in the
    campaign the admin made them for (phase1.entries.grant), entrants come through /enter."""
    c = campaigns.campaign_from_token(session, settings.secret_key, token)
    return CampaignRef(id=c.id, name=c.name, status=c.status)


@router.post(
    "/campaigns/{campaign_id}/next",
    response_model=AssignmentOut,
    responses={204: {"description": "no work left in this campaign"}},
)
def next_assignment(
    campaign_id: Id,
    user: CurrentUser,
    db: DatabaseDep,
    session: SessionDep,
    settings: SettingsDep,
) -> AssignmentOut | Response:
    """The worker's current segment (to resume), else a new one under a lease."""
    lease_id = service.next_assignment(
        db, campaign_id, user.id, session, max_active_leases=settings.max_active_leases
    )
    if lease_id is None:
        return Response(status_code=status.HTTP_204_NO_CONTENT)
    return _assignment_out(service.get_assignment(session, lease_id, user))


@router.get("/assignments/{lease_id}")
async def get_assignment(lease_id: Id, request: Request) -> AssignmentOut:
    def work(session: Session, user: User) -> AssignmentOut:
        return _assignment_out(service.get_assignment(session, lease_id, user))

    return await in_one_thread(request, work)


@router.post("/assignments/{lease_id}/heartbeat")
async def heartbeat(lease_id: Id, request: Request) -> HeartbeatOut:
    def work(session: Session, user: User) -> HeartbeatOut:
        return HeartbeatOut(expires_at=service.heartbeat(session, lease_id, user).expires_at)

    return await in_one_thread(request, work)


@router.post("/assignments/{lease_id}/answers")
async def save_answers(lease_id: Id, body: AnswersIn, request: Request) -> SaveOut:
    """Idempotent: resending an answer with the same key stores nothing new."""
    items = [service.AnswerIn(**a.model_dump()) for a in body.answers]

    def lookup(
        session: Session, session_id: str, now: dt.datetime
    ) -> tuple[User, str, repository.SaveTarget | None] | None:
        return repository.save_context(session, session_id, now, lease_id)

    def work(session: Session, user: User, target: repository.SaveTarget | None) -> SaveOut:
        result = service.save_answers(session, lease_id, user, items, target)
        return SaveOut(
            saved=[
                SavedOut(idempotency_key=a.idempotency_key, frame=a.frame) for a in result.saved
            ],
            lease_active=result.lease_active,
        )

    return await in_one_thread_with(request, lookup, work)


@router.post("/assignments/{lease_id}/submit")
def submit(lease_id: Id, user: CurrentUser, session: SessionDep) -> SubmitOut:
    result = service.submit(session, lease_id, user)
    return SubmitOut(
        completion_code=result.completion_code,
        redirect_url=result.redirect_url,
        consolidated=result.revision is not None,
    )
