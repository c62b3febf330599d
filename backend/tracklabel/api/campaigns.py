"""Admin endpoints for phase-1 campaigns."""

from __future__ import annotations

import datetime as dt
from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request, status
from fastapi.responses import Response
from pydantic import BaseModel, Field

from tracklabel.api.deps import AdminUser, SessionDep, SettingsDep, StoreDep, client_address
from tracklabel.api.params import Count, Finite, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.api.schemas import WorkerIn, WorkerOut
from tracklabel.auth import service as auth_service
from tracklabel.gold import repository as gold_repository
from tracklabel.phase1 import campaigns, entries, payments, progress, repository
from tracklabel.tasks.models import Campaign

router = APIRouter(prefix="/api/campaigns", tags=["campaigns"], route_class=TransactionalRoute)


class CampaignIn(BaseModel):
    name: str = Field(min_length=1, max_length=128)
    video_ids: list[Id] = Field(min_length=1, max_length=10_000)
    segment_length: Count = 0
    redundancy: int = Field(default=1, ge=1, le=20)
    lease_seconds: int = Field(default=1800, ge=30, le=7 * 86400)
    gold_share: Finite = Field(default=0.0, ge=0, le=1)
    completion_code: str | None = Field(default=None, min_length=1, max_length=64)
    redirect_url: str | None = Field(default=None, max_length=1024)
    # Imported gold videos mixed in at the gold share (each gets a copy for this campaign).
    gold_video_ids: list[Id] = Field(default_factory=list, max_length=1000)
    # Entry needs MTurk's assignmentId and hitId, or Prolific's SESSION_ID and STUDY_ID.
    require_platform_ids: bool = False
    # A new lease lasts this long (at most lease_seconds) until its first saved answer.
    first_answer_seconds: int = Field(default=300, ge=30, le=7 * 86400)
    # Workers answering faster (median seconds per frame) are flagged in the payment sheet.
    min_seconds_per_frame: Finite = Field(default=0.0, ge=0, le=3600)


class CampaignPatch(BaseModel):
    status: Literal["active", "paused", "closed"]


class CampaignOut(BaseModel):
    id: int
    name: str
    segment_length: int
    redundancy: int
    lease_seconds: int
    gold_share: float
    completion_code: str
    redirect_url: str | None
    require_platform_ids: bool
    first_answer_seconds: int
    min_seconds_per_frame: float
    status: str
    created_at: dt.datetime
    link: str
    video_ids: list[int]
    gold_video_ids: list[Id]


class CampaignCreatedOut(CampaignOut):
    tasks: int
    tracks: int
    skipped_tracks: int
    gold_tasks: int
    # What could still let a worker tell the gold videos apart (frame size, fps, length).
    warnings: list[str]


class VideoProgressOut(BaseModel):
    video_id: int
    name: str
    tracks: int
    tracks_done: int
    segments: int
    slots: int
    slots_submitted: int
    active_leases: int
    gold: bool


class WorkerProgressOut(BaseModel):
    user_id: int
    display_name: str
    platform: str | None
    external_id: str | None
    answers: int
    segments_submitted: int
    active_leases: int
    seconds_working: float
    median_seconds_per_answer: float | None
    gold_frames: int
    gold_within_2: float | None
    gold_mean_error: float | None
    gold_visibility_accuracy: float | None


class ProgressOut(BaseModel):
    campaign_id: int
    videos: list[VideoProgressOut]
    workers: list[WorkerProgressOut]


def _out(request: Request, secret: str, session: SessionDep, c: Campaign) -> dict[str, object]:
    token = campaigns.campaign_token(secret, c)
    copies = {g.video_id: g.source_video_id for g in gold_repository.campaign_copies(session, c.id)}
    return {
        "id": c.id,
        "name": c.name,
        "segment_length": c.segment_length,
        "redundancy": c.redundancy,
        "lease_seconds": c.lease_seconds,
        "gold_share": c.gold_share,
        "completion_code": c.completion_code,
        "redirect_url": c.redirect_url,
        "require_platform_ids": c.require_platform_ids,
        "first_answer_seconds": c.first_answer_seconds,
        "min_seconds_per_frame": c.min_seconds_per_frame,
        "status": c.status,
        "created_at": c.created_at,
        "link": f"{request.base_url}c/{token}",
        "video_ids": [
            v.id for v in repository.campaign_videos(session, c.id) if v.id not in copies
        ],
        "gold_video_ids": sorted({v for v in copies.values() if v is not None}),
    }


@router.post("", status_code=status.HTTP_201_CREATED)
def create_campaign(
    body: CampaignIn,
    request: Request,
    admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
    store: StoreDep,
) -> CampaignCreatedOut:
    spec = campaigns.CampaignSpec(**body.model_dump())
    created = campaigns.create_campaign(session, spec, admin.id, store)
    return CampaignCreatedOut(
        **_out(request, settings.secret_key, session, created.campaign),
        tasks=created.tasks,
        tracks=created.tracks,
        skipped_tracks=created.skipped_tracks,
        gold_tasks=created.gold_tasks,
        warnings=created.warnings,
    )


@router.get("")
def list_campaigns(
    request: Request, _admin: AdminUser, session: SessionDep, settings: SettingsDep
) -> list[CampaignOut]:
    return [
        CampaignOut.model_validate(_out(request, settings.secret_key, session, c))
        for c in repository.list_campaigns(session)
    ]


@router.get("/{campaign_id}")
def get_campaign(
    campaign_id: Id,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
) -> CampaignOut:
    c = campaigns.get_campaign(session, campaign_id)
    return CampaignOut.model_validate(_out(request, settings.secret_key, session, c))


@router.patch("/{campaign_id}")
def update_campaign(
    campaign_id: Id,
    body: CampaignPatch,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
) -> CampaignOut:
    c = campaigns.set_status(session, campaigns.get_campaign(session, campaign_id), body.status)
    return CampaignOut.model_validate(_out(request, settings.secret_key, session, c))


@router.delete("/{campaign_id}", status_code=status.HTTP_204_NO_CONTENT)
def delete_campaign(
    campaign_id: Annotated[int, Path(ge=1, le=2**31 - 1)],
    _admin: AdminUser,
    session: SessionDep,
    store: StoreDep,
    force: Annotated[bool, Query(description="delete even while workers hold leases")] = False,
) -> None:
    """Delete the campaign with its segments, assignments and answers (the tracks' revisions
    stay). Refused (409 ``active_leases``) while workers hold a segment, unless forced."""
    campaigns.delete_campaign(
        session, store, campaigns.get_campaign(session, campaign_id), force=force
    )


@router.get("/{campaign_id}/progress")
def campaign_progress(campaign_id: Id, _admin: AdminUser, session: SessionDep) -> ProgressOut:
    p = progress.campaign_progress(session, campaigns.get_campaign(session, campaign_id))
    return ProgressOut.model_validate(p, from_attributes=True)


@router.get(
    "/{campaign_id}/workers.csv",
    response_class=Response,
    responses={200: {"content": {"text/csv": {}}}},
)
def workers_csv(campaign_id: Id, _admin: AdminUser, session: SessionDep) -> Response:
    """Work per worker, for paying crowd workers."""
    c = campaigns.get_campaign(session, campaign_id)
    body = progress.workers_csv(progress.campaign_progress(session, c))
    filename = f"campaign-{c.id}-workers.csv"
    return Response(
        body,
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


@router.get(
    "/{campaign_id}/payments.csv",
    response_class=Response,
    responses={200: {"content": {"text/csv": {}}}},
)
def payments_csv(
    campaign_id: Id,
    _admin: AdminUser,
    session: SessionDep,
    platform: Annotated[
        Literal["mturk", "prolific", "link"] | None,
        Query(description="only this platform's entries (mturk: the file for MTurk's upload)"),
    ] = None,
) -> Response:
    """One row per entry (platform assignment) with the platform's ids, the work, the checks
    it fails, and Approve ("x") for submitted work without a flag (phase1.payments)."""
    c = campaigns.get_campaign(session, campaign_id)
    body = payments.payment_sheet(session, c, platform)
    filename = f"campaign-{c.id}-payments{'-' + platform if platform else ''}.csv"
    return Response(
        body,
        media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


@router.post("/{campaign_id}/workers", status_code=status.HTTP_201_CREATED)
def create_campaign_worker(
    campaign_id: Id,
    body: WorkerIn,
    request: Request,
    _admin: AdminUser,
    session: SessionDep,
    settings: SettingsDep,
) -> WorkerOut:
    """A worker with a personal signed link that opens this campaign."""
    c = campaigns.get_campaign(session, campaign_id)
    worker = auth_service.create_worker(session, display_name=body.display_name, external_id=None)
    entries.grant(session, c, worker, client_address(request))
    token = auth_service.worker_link_token(settings.secret_key, worker)
    ctoken = campaigns.campaign_token(settings.secret_key, c)
    return WorkerOut(
        id=worker.id,
        display_name=worker.display_name,
        link=f"{request.base_url}w/{token}?campaign={ctoken}",
    )


class AnswerRow(BaseModel):
    id: int
    assignment_id: int
    task_id: int
    track_id: int
    worker_id: int
    frame: int
    visible: bool
    x: float | None
    y: float | None
    duration_ms: int | None
    created_at: dt.datetime


@router.get("/{campaign_id}/answers")
def campaign_answers(
    campaign_id: Id, _admin: AdminUser, session: SessionDep, track_id: Id | None = None
) -> list[AnswerRow]:
    """Every saved answer (all saves, oldest first; the newest per frame counts)."""
    campaigns.get_campaign(session, campaign_id)
    return [
        AnswerRow(
            id=a.id,
            assignment_id=a.lease_id,
            task_id=a.task_id,
            track_id=tid,
            worker_id=a.user_id,
            frame=a.frame,
            visible=a.visible,
            x=a.x,
            y=a.y,
            duration_ms=a.duration_ms,
            created_at=a.created_at,
        )
        for a, tid in repository.campaign_answers_with_tracks(session, campaign_id, track_id)
    ]
