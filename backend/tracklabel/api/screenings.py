"""Admin endpoints for screening candidate refiners on gold (gold.screening)."""

from __future__ import annotations

import datetime as dt
from typing import Literal

from fastapi import APIRouter, Request, status
from pydantic import BaseModel, Field

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep, StoreDep
from tracklabel.api.params import Finite, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.gold import screening as service
from tracklabel.gold.refine import queue_gold

router = APIRouter(prefix="/api/screenings", tags=["screenings"], route_class=TransactionalRoute)


class ScreeningIn(BaseModel):
    # A refiner account that never refined real work (it becomes a candidate).
    candidate_id: Id
    gold_video_ids: list[Id] = Field(min_length=1, max_length=100)
    # Share of visible gold points within 2 px to pass; unset: the configured default (0.8).
    threshold: Finite | None = Field(default=None, gt=0, le=1)


class DecisionIn(BaseModel):
    action: Literal["promote", "reject"]


class CandidateOut(BaseModel):
    id: int
    username: str | None
    display_name: str
    screening_status: Literal["candidate", "promoted", "rejected"]


class ScreeningOut(BaseModel):
    id: int
    candidate: CandidateOut
    queue_id: int
    queue_name: str
    gold_video_ids: list[int]
    threshold: float
    # Where the candidate signs in and finds the screening on their refinement home.
    link: str
    tracks: int
    submitted: int
    complete: bool
    frames: int
    within_2: float | None  # % of visible ground-truth points
    mean_error: float | None  # px
    visibility_accuracy: float | None  # %
    # Against the threshold once every track is submitted; null before.
    passed: bool | None
    decision: Literal["promoted", "rejected"] | None
    decided_at: dt.datetime | None
    created_at: dt.datetime


def _out(request: Request, session: SessionDep, r: service.ScreeningResult) -> ScreeningOut:
    s, c = r.screening, r.candidate
    return ScreeningOut(
        id=s.id,
        candidate=CandidateOut(
            id=c.id,
            username=c.username,
            display_name=c.display_name,
            screening_status=c.screening_status,
        ),
        queue_id=r.queue.id,
        queue_name=r.queue.name,
        gold_video_ids=queue_gold(session, r.queue.id).video_ids,
        threshold=s.threshold,
        link=f"{request.base_url}refine",
        tracks=r.tracks,
        submitted=r.submitted,
        complete=r.complete,
        frames=r.frames,
        within_2=r.within_2,
        mean_error=r.mean_error,
        visibility_accuracy=r.visibility_accuracy,
        passed=r.passed,
        decision=s.decision,
        decided_at=s.decided_at,
        created_at=s.created_at,
    )


@router.post("", status_code=status.HTTP_201_CREATED)
def create_screening(
    body: ScreeningIn,
    request: Request,
    admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    store: StoreDep,
) -> ScreeningOut:
    """Screen a candidate refiner on copies of these gold videos: a refinement queue only they
    are given; until promoted they get no real work."""
    spec = service.ScreeningSpec(body.candidate_id, body.gold_video_ids, body.threshold)
    s = service.create_screening(session, store, spec, admin.id, settings.screening_threshold)
    return _out(request, session, service.result(session, s))


@router.get("")
def list_screenings(request: Request, _admin: AdminUser, session: SessionDep) -> list[ScreeningOut]:
    return [_out(request, session, r) for r in service.results(session)]


@router.get("/{screening_id}")
def get_screening(
    screening_id: Id, request: Request, _admin: AdminUser, session: SessionDep
) -> ScreeningOut:
    s = service.get_screening(session, screening_id)
    return _out(request, session, service.result(session, s))


@router.post("/{screening_id}/decision")
def decide(
    screening_id: Id, body: DecisionIn, request: Request, admin: AdminUser, session: SessionDep
) -> ScreeningOut:
    """Promote the candidate (real work from now on) or reject them (none, ever); final."""
    s = service.get_screening(session, screening_id)
    return _out(request, session, service.decide(session, s, body.action, admin))
