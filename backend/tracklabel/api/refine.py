"""Phase 2/3 refinement (refiners and admins) and review (admins)."""

from __future__ import annotations

import datetime as dt
from typing import Literal

import numpy as np
from fastapi import APIRouter, Response, status
from pydantic import BaseModel, Field

from tracklabel.api.deps import AdminUser, DatabaseDep, SessionDep, StaffUser, StoreDep
from tracklabel.api.params import Finite, FrameIndex, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.gold import refine as gold_refine
from tracklabel.media import service as media_service
from tracklabel.refine import progress, review, service
from tracklabel.refine import repository as refine_repository
from tracklabel.refine.viewed import mask_to_ranges
from tracklabel.tracks.models import TrackRevision
from tracklabel.tracks.provenance import Provenance, frame_provenance
from tracklabel.tracks.repository import get_track

router = APIRouter(tags=["refine"], route_class=TransactionalRoute)

# One (x, y, visible) per frame; x and y may be null on a hidden frame (last known position).
# Finite is checked by the service (a 400 naming the frame), not here.
PointIn = tuple[float | None, float | None, bool]
PointOut = tuple[float, float, bool]
ViewedRange = tuple[FrameIndex, FrameIndex]  # first and last frame viewed, inclusive
MAX_FRAMES = 100_000


# ---- bodies ------------------------------------------------------------------------------


class QueueIn(BaseModel):
    name: str = Field(min_length=1, max_length=128)
    lease_seconds: int = Field(default=1800, ge=60, le=7 * 86400)
    gold_share: Finite = Field(default=0.0, ge=0, le=1)
    assist_enabled: bool = False
    # Imported gold videos mixed in at the gold share, a video at a time (each gets a copy
    # for this queue; its tracks are queued between the real ones as those are queued).
    gold_video_ids: list[Id] = Field(default_factory=list, max_length=1000)


class QueuePatch(BaseModel):
    status: Literal["active", "paused"] | None = None
    assist_enabled: bool | None = None
    gold_share: Finite | None = Field(default=None, ge=0, le=1)
    # More gold videos (those the queue has stay).
    gold_video_ids: list[Id] | None = Field(default=None, max_length=1000)


class QueueOut(BaseModel):
    id: int
    name: str
    # "screening": a candidate refiner's screening on gold (api/screenings.py).
    kind: Literal["work", "screening"]
    lease_seconds: int
    gold_share: float
    gold_video_ids: list[int]
    assist_enabled: bool
    status: str
    created_at: dt.datetime
    tasks: int
    open: int
    active: int
    done: int


class RefineVideoProgressOut(BaseModel):
    video_id: int
    name: str
    challenging: bool
    tasks: int
    open: int
    active: int
    done: int
    phase3: int
    # A copy of a gold video (admins only see this).
    gold: bool


class RefinerProgressOut(BaseModel):
    user_id: int
    name: str
    active: int
    submitted: int


class QueueDetailOut(QueueOut):
    videos: list[RefineVideoProgressOut]
    refiners: list[RefinerProgressOut]
    # What could still let a refiner tell the gold videos apart (frame size, fps, length).
    gold_warnings: list[str]


class EnqueueIn(BaseModel):
    track_ids: list[Id] = Field(default_factory=list, max_length=100_000)
    video_ids: list[Id] = Field(default_factory=list, max_length=10_000)
    dataset_ids: list[Id] = Field(default_factory=list, max_length=1_000)


class EnqueueOut(BaseModel):
    queued: int
    skipped: dict[str, int]


class ChallengingIn(BaseModel):
    challenging: bool


class ChallengingOut(BaseModel):
    video_id: int
    challenging: bool
    phase3_tasks: int


class RefineVideoRef(BaseModel):
    id: int
    name: str
    width: int
    height: int
    num_frames: int
    fps: float


class RefineQueryRef(BaseModel):
    id: int
    kind: str
    frame: int
    x: float
    y: float
    bbox: tuple[float, float, float, float] | None


class ReviewNoteOut(BaseModel):
    comment: str
    reviewer: str | None
    created_at: dt.datetime


class RefineAssignmentOut(BaseModel):
    id: int
    task_id: int
    track_id: int
    phase: int
    queue: dict[str, int | str | bool]
    video: RefineVideoRef
    query: RefineQueryRef
    base_revision_id: int
    head_revision_id: int
    points: list[PointOut]
    # The head's provenance: frames still holding an assist's unconfirmed proposal, and
    # proposals a person confirmed.
    machine_frames: list[int]
    confirmed_frames: list[int]
    viewed: list[ViewedRange]
    phase1_spread: list[float | None] | None
    # Phase-1 answers per frame (0: nobody answered it, "not labelled").
    phase1_answers: list[int] | None
    review: ReviewNoteOut | None
    submitted: bool
    expires_at: dt.datetime
    lease_seconds: int


class RefineHeartbeatIn(BaseModel):
    viewed: list[ViewedRange] = Field(default_factory=list, max_length=10_000)


class RefineHeartbeatOut(BaseModel):
    expires_at: dt.datetime
    viewed_frames: int


class RevisionIn(BaseModel):
    idempotency_key: str = Field(min_length=8, max_length=64)
    parent_id: Id
    editor_id: str = Field(min_length=1, max_length=64)
    points: list[PointIn] = Field(min_length=1, max_length=MAX_FRAMES)
    viewed: list[ViewedRange] = Field(default_factory=list, max_length=10_000)
    edited_frames: list[FrameIndex] = Field(default_factory=list, max_length=MAX_FRAMES)
    # Provenance of this state (tracks/provenance.py): unconfirmed and confirmed assist
    # proposals; every other frame is human.
    machine_frames: list[FrameIndex] = Field(default_factory=list, max_length=MAX_FRAMES)
    confirmed_frames: list[FrameIndex] = Field(default_factory=list, max_length=MAX_FRAMES)


class SavedRevisionOut(BaseModel):
    revision_id: int
    parent_id: int | None
    created_at: dt.datetime
    viewed_frames: int
    created: bool


class RefineSubmitIn(BaseModel):
    revision_id: Id
    viewed: list[ViewedRange] = Field(default_factory=list, max_length=10_000)


class RefineSubmitOut(BaseModel):
    revision_id: int
    phase3_queued: bool


class HomeItemOut(BaseModel):
    lease_id: int | None
    task_id: int
    queue_id: int
    queue_name: str
    track_id: int
    video_id: int
    video_name: str
    query_frame: int
    phase: int
    state: Literal["active", "expired", "submitted", "returned"]
    comment: str | None
    updated_at: dt.datetime


class QueueAvailabilityOut(BaseModel):
    queue_id: int
    name: str
    status: str
    available: int


class RefinerHomeOut(BaseModel):
    items: list[HomeItemOut]
    queues: list[QueueAvailabilityOut]


class RevisionRef(BaseModel):
    id: int
    phase: int
    author: str | None
    parent_id: int | None
    created_at: dt.datetime
    source: str | None


class ReviewTrackOut(BaseModel):
    track_id: int
    query: RefineQueryRef
    status: str
    accepted_revision_id: int | None
    head: RevisionRef | None
    points: list[PointOut] | None
    task_phase: int | None
    task_status: str | None
    refiner: str | None
    # The phase-1 consensus: clicks' spread (px) and answers per frame; null without one.
    phase1_spread: list[float | None] | None = None
    phase1_answers: list[int] | None = None


class VideoReviewOut(BaseModel):
    video: RefineVideoRef
    challenging: bool
    tracks: list[ReviewTrackOut]


class ReviewEventOut(BaseModel):
    id: int
    action: str
    revision_id: int | None
    reviewer: str | None
    comment: str
    created_at: dt.datetime


class HistoryOut(BaseModel):
    track_id: int
    accepted_revision_id: int | None
    head_revision_id: int | None
    revisions: list[RevisionRef]
    reviews: list[ReviewEventOut]


class RevisionPointsOut(RevisionRef):
    points: list[PointOut]


class CompareOut(BaseModel):
    a: int
    b: int
    moved_px: list[float | None]
    flips: list[int]
    frames_moved: int
    mean_moved_px: float | None
    max_moved_px: float | None
    flips_to_hidden: int
    flips_to_visible: int


class ReviewIn(BaseModel):
    action: Literal["accept", "return"]
    revision_id: Id
    comment: str = Field(default="", max_length=4000)


# ---- helpers -----------------------------------------------------------------------------


def _points(points) -> list[PointOut]:  # type: ignore[no-untyped-def]
    return [(float(x), float(y), bool(v > 0.5)) for x, y, v in points]


def _provenance(revision: TrackRevision) -> dict[str, list[int]]:
    codes = frame_provenance(revision.meta, revision.num_frames)
    return {
        "machine_frames": [int(t) for t in np.flatnonzero(codes == Provenance.unconfirmed)],
        "confirmed_frames": [int(t) for t in np.flatnonzero(codes == Provenance.confirmed)],
    }


def _video(v) -> RefineVideoRef:  # type: ignore[no-untyped-def]
    return RefineVideoRef(
        id=v.id, name=v.name, width=v.width, height=v.height, num_frames=v.num_frames, fps=v.fps
    )


def _query(q) -> RefineQueryRef:  # type: ignore[no-untyped-def]
    return RefineQueryRef(id=q.id, kind=q.kind, frame=q.frame, x=q.x, y=q.y, bbox=q.bbox)


def _queue_out(session: SessionDep, p: progress.QueueProgress) -> dict[str, object]:
    q = p.queue
    gold = gold_refine.queue_gold(session, q.id)
    return {
        "id": q.id,
        "name": q.name,
        "kind": "screening" if gold.screening else "work",
        "lease_seconds": q.lease_seconds,
        "gold_share": q.gold_share,
        "gold_video_ids": gold.video_ids,
        "assist_enabled": q.assist_enabled,
        "status": q.status,
        "created_at": q.created_at,
        "tasks": p.tasks,
        "open": p.open,
        "active": p.active,
        "done": p.done,
    }


def _assignment_out(a: service.RefineAssignment) -> RefineAssignmentOut:
    return RefineAssignmentOut(
        id=a.lease.id,
        task_id=a.task.id,
        track_id=a.track.id,
        phase=a.phase,
        queue={"id": a.queue.id, "name": a.queue.name, "assist_enabled": a.queue.assist_enabled},
        video=_video(a.video),
        query=_query(a.query),
        base_revision_id=a.base.id,
        head_revision_id=a.head.id,
        points=_points(a.points),
        **_provenance(a.head),
        viewed=mask_to_ranges(a.viewed),
        phase1_spread=a.phase1_spread,
        phase1_answers=a.phase1_answers,
        review=ReviewNoteOut(**vars(a.review)) if a.review else None,
        submitted=a.submitted,
        expires_at=a.lease.expires_at,
        lease_seconds=a.queue.lease_seconds,
    )


def _revision_ref(r, author: str | None) -> RevisionRef:  # type: ignore[no-untyped-def]
    return RevisionRef(
        id=r.id,
        phase=r.phase,
        author=author,
        parent_id=r.parent_id,
        created_at=r.created_at,
        source=(r.meta or {}).get("source"),
    )


# ---- admin: queues -----------------------------------------------------------------------


@router.post("/api/refine/queues", status_code=status.HTTP_201_CREATED)
def create_queue(body: QueueIn, admin: AdminUser, session: SessionDep, store: StoreDep) -> QueueOut:
    queue = service.create_queue(session, service.QueueSpec(**body.model_dump()), admin.id, store)
    return QueueOut.model_validate(_queue_out(session, progress.queue_progress(session, queue)))


@router.get("/api/refine/queues")
def list_queues(_admin: AdminUser, session: SessionDep) -> list[QueueOut]:
    return [
        QueueOut.model_validate(_queue_out(session, progress.queue_progress(session, q)))
        for q in refine_repository.list_queues(session)
    ]


@router.get("/api/refine/queues/{queue_id}")
def get_queue(queue_id: Id, _admin: AdminUser, session: SessionDep) -> QueueDetailOut:
    queue = service.get_queue(session, queue_id)
    p = progress.queue_progress(session, queue)
    return QueueDetailOut(
        **_queue_out(session, p),
        videos=[RefineVideoProgressOut.model_validate(v, from_attributes=True) for v in p.videos],
        refiners=[RefinerProgressOut.model_validate(r, from_attributes=True) for r in p.refiners],
        gold_warnings=gold_refine.queue_warnings(session, queue),
    )


@router.patch("/api/refine/queues/{queue_id}")
def update_queue(
    queue_id: Id, body: QueuePatch, _admin: AdminUser, session: SessionDep, store: StoreDep
) -> QueueOut:
    queue = service.update_queue(
        session,
        service.get_queue(session, queue_id),
        **body.model_dump(exclude_none=True),
        store=store,
    )
    return QueueOut.model_validate(_queue_out(session, progress.queue_progress(session, queue)))


@router.post("/api/refine/queues/{queue_id}/tracks")
def enqueue(queue_id: Id, body: EnqueueIn, _admin: AdminUser, session: SessionDep) -> EnqueueOut:
    """Queue tracks for phase 2: by id, or every track of some videos or datasets."""
    result = service.enqueue(
        session,
        service.get_queue(session, queue_id),
        body.track_ids,
        body.video_ids,
        body.dataset_ids,
    )
    return EnqueueOut(queued=result.queued, skipped=result.skipped)


@router.put("/api/videos/{video_id}/challenging")
def set_challenging(
    video_id: Id, body: ChallengingIn, _admin: AdminUser, session: SessionDep
) -> ChallengingOut:
    """Flag a video as challenging: its finished phase-2 tracks go to phase 3."""
    video = media_service.get_video(session, video_id)
    n = service.set_challenging(session, video, body.challenging)
    return ChallengingOut(video_id=video.id, challenging=video.challenging, phase3_tasks=n)


# ---- refiners ----------------------------------------------------------------------------


@router.get("/api/refine/home")
def home(user: StaffUser, session: SessionDep) -> RefinerHomeOut:
    h = progress.refiner_home(session, user)
    return RefinerHomeOut(
        items=[HomeItemOut.model_validate(i, from_attributes=True) for i in h.items],
        queues=[QueueAvailabilityOut.model_validate(q, from_attributes=True) for q in h.queues],
    )


@router.post(
    "/api/refine/queues/{queue_id}/next",
    response_model=RefineAssignmentOut,
    responses={204: {"description": "nothing left in this queue for you"}},
)
def next_track(
    queue_id: Id, user: StaffUser, db: DatabaseDep, session: SessionDep
) -> RefineAssignmentOut | Response:
    """The refiner's current track in the queue (to resume), else the next one."""
    lease_id = service.next_task(db, queue_id, user, session)
    if lease_id is None:
        return Response(status_code=status.HTTP_204_NO_CONTENT)
    return _assignment_out(service.get_assignment(session, lease_id, user))


@router.get("/api/refine/assignments/{lease_id}")
def get_assignment(lease_id: Id, user: StaffUser, session: SessionDep) -> RefineAssignmentOut:
    return _assignment_out(service.get_assignment(session, lease_id, user))


@router.post("/api/refine/assignments/{lease_id}/heartbeat")
def heartbeat(
    lease_id: Id, body: RefineHeartbeatIn, user: StaffUser, session: SessionDep
) -> RefineHeartbeatOut:
    r = service.heartbeat(session, lease_id, user, body.viewed)
    return RefineHeartbeatOut(expires_at=r.expires_at, viewed_frames=r.viewed_frames)


@router.post(
    "/api/refine/assignments/{lease_id}/revisions",
    status_code=status.HTTP_201_CREATED,
    responses={409: {"description": "the track changed since (body: error, detail, head)"}},
)
def save_revision(
    lease_id: Id, body: RevisionIn, user: StaffUser, session: SessionDep, response: Response
) -> SavedRevisionOut:
    """Autosave: a new immutable revision on top of ``parent_id`` (idempotent by key)."""
    saved = service.save_revision(session, lease_id, user, service.RevisionIn(**body.model_dump()))
    if not saved.created:
        response.status_code = status.HTTP_200_OK
    r = saved.revision
    return SavedRevisionOut(
        revision_id=r.id,
        parent_id=r.parent_id,
        created_at=r.created_at,
        viewed_frames=saved.viewed_frames,
        created=saved.created,
    )


@router.post("/api/refine/assignments/{lease_id}/submit")
def submit(
    lease_id: Id, body: RefineSubmitIn, user: StaffUser, session: SessionDep
) -> RefineSubmitOut:
    result = service.submit(session, lease_id, user, body.revision_id, body.viewed)
    return RefineSubmitOut(
        revision_id=result.revision.id, phase3_queued=result.phase3_task is not None
    )


# ---- admin: review -----------------------------------------------------------------------


@router.get("/api/videos/{video_id}/review")
def video_review(video_id: Id, _admin: AdminUser, session: SessionDep) -> VideoReviewOut:
    """Every track of the video with its newest revision, for the review overlay."""
    video = media_service.get_video(session, video_id)
    tracks = []
    for t in review.video_review(session, video):
        tracks.append(
            ReviewTrackOut(
                track_id=t.track.id,
                query=_query(t.query),
                status=t.track.status,
                accepted_revision_id=t.track.accepted_revision_id,
                head=_revision_ref(t.head, t.head_author) if t.head is not None else None,
                points=_points(t.points) if t.points is not None else None,
                task_phase=(3 if t.task.kind == "phase3" else 2) if t.task else None,
                task_status=t.task.status if t.task else None,
                refiner=t.refiner,
                phase1_spread=t.phase1_spread,
                phase1_answers=t.phase1_answers,
            )
        )
    return VideoReviewOut(video=_video(video), challenging=video.challenging, tracks=tracks)


@router.get("/api/tracks/{track_id}/history")
def track_history(track_id: Id, _admin: AdminUser, session: SessionDep) -> HistoryOut:
    """The track's revisions (who, when, phase; no points) and review verdicts."""
    revisions, reviews = review.history(session, track_id)
    track = get_track(session, track_id)
    assert track is not None
    return HistoryOut(
        track_id=track_id,
        accepted_revision_id=track.accepted_revision_id,
        head_revision_id=track.head_revision_id,
        revisions=[_revision_ref(h.revision, h.author) for h in revisions],
        reviews=[
            ReviewEventOut(
                id=e.id,
                action=e.action,
                revision_id=e.revision_id,
                reviewer=name,
                comment=e.comment,
                created_at=e.created_at,
            )
            for e, name in reviews
        ],
    )


@router.get("/api/tracks/{track_id}/revisions/{revision_id}")
def revision_points(
    track_id: Id, revision_id: Id, _admin: AdminUser, session: SessionDep
) -> RevisionPointsOut:
    revision, points = review.revision_points(session, track_id, revision_id)
    ref = _revision_ref(revision, None)
    return RevisionPointsOut(**ref.model_dump(), points=_points(points))


@router.get("/api/tracks/{track_id}/compare")
def compare_revisions(
    track_id: Id, a: Id, b: Id, _admin: AdminUser, session: SessionDep
) -> CompareOut:
    """Revision ``b`` against ``a``, frame by frame: pixels moved and visibility flips."""
    c = review.compare_revisions(session, track_id, a, b)
    return CompareOut(a=a, b=b, **vars(c))


@router.post("/api/tracks/{track_id}/review")
def review_track(
    track_id: Id, body: ReviewIn, admin: AdminUser, session: SessionDep
) -> ReviewEventOut:
    """Accept a revision (exports with the "accepted" policy use it), or return the track to
    its refiner with a comment."""
    v = review.review(session, track_id, admin, body.action, body.revision_id, body.comment)
    e = v.event
    return ReviewEventOut(
        id=e.id,
        action=e.action,
        revision_id=e.revision_id,
        reviewer=admin.username or admin.display_name,
        comment=e.comment,
        created_at=e.created_at,
    )
