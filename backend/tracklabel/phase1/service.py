"""Phase-1 crowd labelling: campaigns, leases, answers that are never lost, consensus."""

from __future__ import annotations

import datetime as dt
import logging
import math
import secrets
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from sqlalchemy import text
from sqlalchemy.exc import IntegrityError, OperationalError
from sqlalchemy.orm import Session

from tracklabel.auth import service as auth_service
from tracklabel.auth import tokens
from tracklabel.auth.models import User
from tracklabel.db import Database, utcnow
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound
from tracklabel.media.models import Video
from tracklabel.phase1 import repository
from tracklabel.phase1.consolidation import Answer, consolidate
from tracklabel.phase1.order import phase1_frame_order, segments
from tracklabel.tasks.models import Campaign, CampaignVideo, Lease, Phase1Answer, Task
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import encode_points

log = logging.getLogger(__name__)

CAMPAIGN_LINK_PURPOSE = "campaign-link"
# Crowd platforms and the query parameter that carries the worker's id there.
PLATFORM_PARAMS = (("mturk", "workerId"), ("prolific", "PROLIFIC_PID"))


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    video_ids: Sequence[int]
    segment_length: int = 0
    redundancy: int = 1
    lease_seconds: int = 1800
    gold_share: float = 0.0
    completion_code: str | None = None
    redirect_url: str | None = None


@dataclass
class CampaignCreated:
    campaign: Campaign
    tasks: int
    tracks: int
    skipped_tracks: int


def create_campaign(session: Session, spec: CampaignSpec, author_id: int | None) -> CampaignCreated:
    name = spec.name.strip()
    if not name or len(name) > 128:
        raise InvalidInput("a campaign needs a name of 1 to 128 characters")
    if repository.get_campaign_by_name(session, name) is not None:
        raise Conflict(f"a campaign named {name!r} already exists")
    if spec.segment_length < 0 or spec.redundancy < 1 or spec.lease_seconds < 30:
        raise InvalidInput("segment length must be >= 0, redundancy >= 1, lease >= 30 s")
    if not 0 <= spec.gold_share <= 1:
        raise InvalidInput("the gold share must be between 0 and 1")
    if spec.redirect_url and not spec.redirect_url.startswith(("https://", "http://")):
        raise InvalidInput("the redirect URL must start with https:// or http://")
    if not spec.video_ids:
        raise InvalidInput("choose at least one video")
    videos = []
    for vid in dict.fromkeys(spec.video_ids):
        video = session.get(Video, vid)
        if video is None:
            raise NotFound(f"video {vid} does not exist")
        videos.append(video)
    campaign = Campaign(
        name=name,
        phase=1,
        segment_length=spec.segment_length,
        redundancy=spec.redundancy,
        lease_seconds=spec.lease_seconds,
        gold_share=spec.gold_share,
        completion_code=spec.completion_code or secrets.token_hex(4).upper(),
        redirect_url=spec.redirect_url,
        created_by=author_id,
    )
    session.add(campaign)
    session.flush()
    n_tasks = n_tracks = skipped = 0
    for video in videos:
        session.add(CampaignVideo(campaign_id=campaign.id, video_id=video.id))
        for track, query in repository.tracks_needing_phase1(session, video.id):
            order = phase1_frame_order(query.frame, video.num_frames)
            if not order:
                skipped += 1
                continue
            n_tracks += 1
            for i, frames in enumerate(segments(order, spec.segment_length)):
                session.add(
                    Task(
                        kind="phase1",
                        campaign_id=campaign.id,
                        track_id=track.id,
                        segment_index=i,
                        frames=frames,
                        slots=spec.redundancy,
                    )
                )
                n_tasks += 1
    if n_tasks == 0:
        raise InvalidInput(
            "these videos have no tracks that need phase 1 (sample query points first)"
        )
    session.flush()
    log.info("phase1.campaign.created campaign_id=%s tasks=%s", campaign.id, n_tasks)
    return CampaignCreated(campaign, n_tasks, n_tracks, skipped)


def get_campaign(session: Session, campaign_id: int) -> Campaign:
    campaign = repository.get_campaign(session, campaign_id)
    if campaign is None:
        raise NotFound(f"campaign {campaign_id} does not exist")
    return campaign


def set_status(session: Session, campaign: Campaign, status: str) -> Campaign:
    if status not in ("active", "paused"):
        raise InvalidInput("status must be active or paused")
    campaign.status = status
    session.flush()
    return campaign


def campaign_token(secret: str, campaign: Campaign) -> str:
    return tokens.sign(secret, CAMPAIGN_LINK_PURPOSE, str(campaign.id))


def campaign_from_token(session: Session, secret: str, token: str) -> Campaign:
    value = tokens.unsign(secret, CAMPAIGN_LINK_PURPOSE, token)
    if value is None or not value.isdigit():
        raise NotFound("this campaign link is not valid", code="invalid_link")
    return get_campaign(session, int(value))


def enter_campaign(
    session: Session, secret: str, token: str, params: Mapping[str, str]
) -> tuple[User, Campaign]:
    """A worker arrives from a crowd platform with its ids in the query string."""
    campaign = campaign_from_token(session, secret, token)
    for platform, key in PLATFORM_PARAMS:
        external = (params.get(key) or "").strip()
        if external:
            if len(external) > 128 or not external.isprintable():
                raise InvalidInput(f"{key} is not a valid worker id")
            user = auth_service.create_worker(
                session,
                display_name=f"{platform}:{external}",
                platform=platform,
                external_id=external,
            )
            return user, campaign
    raise InvalidInput(
        "this link needs the crowd platform's worker id (workerId or PROLIFIC_PID)",
        code="no_worker_id",
    )


# ---- leases -----------------------------------------------------------------------------


def _is_sqlite_busy(exc: OperationalError) -> bool:
    return "locked" in str(exc.orig).lower() or "busy" in str(exc.orig).lower()


def next_assignment(
    db: Database, campaign_id: int, user_id: int, request_session: Session | None = None
) -> int | None:
    """The worker's current assignment, else a new one; None when there is no work left.

    Runs in its own short transaction so the slot check and the claim are atomic: Postgres
    locks the task row; SQLite takes its write lock first (a no-op update), which also makes
    the snapshot fresh. Busy SQLite retries a few times. The request's own transaction (which
    only read the session) is committed first, so a request never holds two pooled
    connections at once: under load that would deadlock the pool.
    """
    if request_session is not None:
        request_session.commit()
    for attempt in range(8):
        try:
            with db.session() as session:
                return _claim(session, campaign_id, user_id)
        except OperationalError as exc:
            if not _is_sqlite_busy(exc) or attempt == 7:
                raise
            time.sleep(0.02 * (attempt + 1))
        except IntegrityError:
            continue  # raced on the one-lease-per-person constraint: look again
    return None


def _claim(session: Session, campaign_id: int, user_id: int) -> int | None:
    if session.get_bind().dialect.name == "sqlite":
        session.execute(text("UPDATE campaigns SET id = id WHERE id = :c"), {"c": campaign_id})
    campaign = get_campaign(session, campaign_id)
    now = utcnow()
    current = repository.active_lease_for(session, user_id, campaign_id, now)
    if current is not None:
        return current.id
    # A worker whose lease ran out while away gets it back if nobody took the slot.
    for lease in repository.expired_unsubmitted_leases(session, user_id, campaign_id, now):
        task = repository.lock_task(session, lease.task_id)
        if task is not None and repository.live_lease_count(session, task.id, now) < task.slots:
            _extend(lease, campaign, now)
            lease.released_at = None
            return lease.id
    if campaign.status != "active":
        raise Conflict("this campaign is paused; please come back later", code="paused")
    # Under contention a batch of candidates can fill up while we wait for their locks:
    # look again past the ones tried until none is left.
    tried: set[int] = set()
    while candidates := repository.candidate_tasks(session, campaign_id, user_id, now, tried):
        for candidate in candidates:
            tried.add(candidate.id)
            task = repository.lock_task(session, candidate.id)
            if task is None or repository.live_lease_count(session, task.id, now) >= task.slots:
                continue
            return _new_lease(session, task, user_id, campaign, now)
    return None


def _new_lease(
    session: Session, task: Task, user_id: int, campaign: Campaign, now: dt.datetime
) -> int:
    lease = Lease(
        task_id=task.id,
        user_id=user_id,
        acquired_at=now,
        heartbeat_at=now,
        expires_at=now + dt.timedelta(seconds=campaign.lease_seconds),
    )
    session.add(lease)
    session.flush()
    log.info("phase1.lease.acquired lease_id=%s task_id=%s", lease.id, task.id)
    return lease.id


def _extend(lease: Lease, campaign: Campaign, now: dt.datetime) -> None:
    lease.heartbeat_at = now
    lease.expires_at = now + dt.timedelta(seconds=campaign.lease_seconds)


@dataclass
class _Parts:
    lease: Lease
    task: Task
    track: Track
    query: Query
    video: Video
    campaign: Campaign


@dataclass
class Assignment(_Parts):
    answers: dict[int, Phase1Answer]
    segment_count: int


def _own(session: Session, lease_id: int, user: User) -> _Parts:
    found = repository.lease_parts(session, lease_id)
    if found is None:
        raise NotFound(f"assignment {lease_id} does not exist")
    parts = _Parts(*found)
    if parts.lease.user_id != user.id:
        raise Forbidden("this assignment belongs to someone else")
    return parts


def get_assignment(session: Session, lease_id: int, user: User) -> Assignment:
    p = _own(session, lease_id, user)
    n = len(repository.track_tasks(session, p.track.id, p.campaign.id))
    answers = repository.latest_answers(session, p.lease.id)
    return Assignment(p.lease, p.task, p.track, p.query, p.video, p.campaign, answers, n)


def _keep_alive(session: Session, lease: Lease, task: Task, campaign: Campaign) -> bool:
    """Extend a live lease; revive an expired one if its slot is still free."""
    now = utcnow()
    if lease.submitted_at is not None:
        return False
    if lease.expires_at > now:
        # Saves come every few seconds: only write when half the lease has gone by.
        if (lease.expires_at - now).total_seconds() < campaign.lease_seconds / 2:
            _extend(lease, campaign, now)
        return True
    locked = repository.lock_task(session, task.id)
    if locked is not None and repository.live_lease_count(session, task.id, now) < task.slots:
        _extend(lease, campaign, now)
        return True
    return False


def heartbeat(session: Session, lease_id: int, user: User) -> Lease:
    p = _own(session, lease_id, user)
    lease = p.lease
    if lease.submitted_at is not None:
        raise Conflict("this segment is submitted", code="submitted")
    if lease.expires_at > utcnow():
        _extend(lease, p.campaign, utcnow())
    elif not _keep_alive(session, lease, p.task, p.campaign):
        raise Conflict(
            "your time for this segment ran out and it was given to someone else",
            code="lease_expired",
        )
    session.flush()
    return lease


@dataclass(frozen=True)
class AnswerIn:
    idempotency_key: str
    frame: int
    visible: bool
    x: float | None = None
    y: float | None = None
    duration_ms: int | None = None


@dataclass(frozen=True)
class SavedAnswer:
    idempotency_key: str
    frame: int


@dataclass
class SaveResult:
    saved: list[SavedAnswer]
    lease_active: bool


def _validate(item: AnswerIn, frames: set[int], video: Video) -> None:
    if not 8 <= len(item.idempotency_key) <= 64 or not item.idempotency_key.isprintable():
        raise InvalidInput("each answer needs an idempotency key of 8 to 64 characters")
    if item.frame not in frames:
        raise InvalidInput(f"frame {item.frame} is not part of this segment")
    if item.visible:
        x, y = item.x, item.y
        if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
            raise InvalidInput(f"frame {item.frame}: a visible point needs x and y")
        if not (0 <= x < video.width and 0 <= y < video.height):
            raise InvalidInput(f"frame {item.frame}: ({x}, {y}) is outside the frame")
    if item.duration_ms is not None and not 0 <= item.duration_ms <= 86_400_000:
        raise InvalidInput("duration_ms must be between 0 and one day")


def save_answers(
    session: Session, lease_id: int, user: User, items: Sequence[AnswerIn]
) -> SaveResult:
    """Store answers idempotently: a key seen before returns the stored answer, unchanged.

    Answers on a lease that ran out are still stored (nothing typed is lost); they count once
    the lease is revived and submitted.
    """
    p = _own(session, lease_id, user)
    lease = p.lease
    if lease.submitted_at is not None:
        raise Conflict("this segment is submitted and can no longer change", code="submitted")
    if not 1 <= len(items) <= 500:
        raise InvalidInput("send between 1 and 500 answers at a time")
    frames = set(p.task.frames)
    for item in items:
        _validate(item, frames, p.video)
    keys = [i.idempotency_key for i in items]
    if len(set(keys)) != len(keys):
        raise InvalidInput("idempotency keys repeat within one request")
    now = utcnow()
    rows: list[dict[str, object]] = [
        {
            "idempotency_key": i.idempotency_key,
            "lease_id": lease.id,
            "task_id": p.task.id,
            "user_id": user.id,
            "frame": i.frame,
            "visible": i.visible,
            "x": i.x if i.visible else None,
            "y": i.y if i.visible else None,
            "duration_ms": i.duration_ms,
            "created_at": now,
        }
        for i in items
    ]
    inserted = repository.insert_answers(session, rows)
    if len(inserted) == len(keys):
        saved = [SavedAnswer(i.idempotency_key, i.frame) for i in items]
    else:  # some were stored before (a retry): report what is stored, if it is ours
        stored = repository.answers_by_keys(session, keys)
        for key in keys:
            if stored[key].lease_id != lease.id:
                raise Conflict(f"idempotency key {key!r} was used for another assignment")
        saved = [SavedAnswer(k, stored[k].frame) for k in keys]
    active = _keep_alive(session, lease, p.task, p.campaign)
    session.flush()
    log.debug("phase1.label.saved lease_id=%s n=%s new=%s", lease.id, len(items), len(inserted))
    return SaveResult(saved, active)


@dataclass
class SubmitResult:
    completion_code: str
    redirect_url: str | None
    revision: TrackRevision | None


def submit(session: Session, lease_id: int, user: User) -> SubmitResult:
    p = _own(session, lease_id, user)
    lease, task, track, query, video, campaign = (
        p.lease,
        p.task,
        p.track,
        p.query,
        p.video,
        p.campaign,
    )
    if lease.submitted_at is not None:
        return SubmitResult(campaign.completion_code, campaign.redirect_url, None)
    answered = repository.latest_answers(session, lease.id)
    missing = [t for t in task.frames if t not in answered]
    if missing:
        raise InvalidInput(
            f"{len(missing)} frames have no answer yet (first: frame {missing[0]})",
            code="incomplete",
        )
    if not _keep_alive(session, lease, task, campaign):
        raise Conflict(
            "your time for this segment ran out and it was given to someone else",
            code="lease_expired",
        )
    lease.submitted_at = utcnow()
    session.flush()
    if len(repository.submitted_leases(session, task.id)) >= task.slots:
        task.status = "done"
    log.info("phase1.segment.submitted lease_id=%s task_id=%s", lease.id, task.id)
    revision = consolidate_track(session, track, query, video, campaign)
    return SubmitResult(campaign.completion_code, campaign.redirect_url, revision)


def consolidate_track(
    session: Session, track: Track, query: Query, video: Video, campaign: Campaign
) -> TrackRevision | None:
    """Write the phase-1 revision once every frame of the track has its k answers."""
    existing = repository.phase1_revision(session, track.id)
    if existing is not None and existing.meta.get("campaign_id") == campaign.id:
        return None
    per_frame: dict[int, list[Answer]] = {}
    workers: set[int] = set()
    for task in repository.track_tasks(session, track.id, campaign.id):
        done = repository.submitted_leases(session, task.id)[: task.slots]
        if len(done) < task.slots:
            return None
        for lease in done:
            workers.add(lease.user_id)
            for frame, a in repository.latest_answers(session, lease.id).items():
                per_frame.setdefault(frame, []).append(Answer(a.id, a.visible, a.x, a.y))
    result = consolidate(per_frame, video.num_frames, query.frame, (query.x, query.y))
    meta = {
        "source": "phase1-consensus",
        "campaign_id": campaign.id,
        "workers": sorted(workers),
        "answer_ids": {str(f.frame): list(f.answer_ids) for f in result.frames if f.answer_ids},
        "spread_px": [f.spread_px for f in result.frames],
        "n_visible": [f.n_visible for f in result.frames],
        "n_hidden": [f.n_hidden for f in result.frames],
    }
    revision = TrackRevision(
        track_id=track.id,
        phase=1,
        author_id=None,
        parent_id=track.head_revision_id,
        num_frames=video.num_frames,
        points=encode_points(result.positions(), result.visibility()),
        meta=meta,
    )
    session.add(revision)
    session.flush()
    track.head_revision_id = revision.id
    track.status = "phase1"
    session.flush()
    log.info("phase1.track.consolidated track_id=%s revision_id=%s", track.id, revision.id)
    return revision
