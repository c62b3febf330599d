"""Phase-1 crowd labelling: leases, answers that are never lost, submitting a segment."""

from __future__ import annotations

import datetime as dt
import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

from sqlalchemy.exc import IntegrityError, OperationalError
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.db import Database, utcnow
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound
from tracklabel.gold import assign
from tracklabel.media.models import Video
from tracklabel.phase1 import campaigns, entries, repository, revisions
from tracklabel.tasks.models import Campaign, CampaignEntry, Lease, Phase1Answer, Task
from tracklabel.tracks.models import Query, Track, TrackRevision

log = logging.getLogger(__name__)

# ---- leases -----------------------------------------------------------------------------


def _is_sqlite_busy(exc: OperationalError) -> bool:
    return "locked" in str(exc.orig).lower() or "busy" in str(exc.orig).lower()


def next_assignment(
    db: Database,
    campaign_id: int,
    user_id: int,
    request_session: Session | None = None,
    *,
    max_active_leases: int = 2,
) -> int | None:
    """The worker's current assignment, else a new one; None when there is no work left.

    Runs in its own short transaction so the slot check and the claim are atomic: the
    person's row, then the task's, are held (db.lock_row: row locks on Postgres,
    the write lock on SQLite, which also makes the snapshot fresh). Busy SQLite retries a
    few times. The request's own transaction (which only read the session) is committed
    first, so a request never holds two pooled connections at once: under load that would
    deadlock the pool.
    """
    if request_session is not None:
        request_session.commit()
    for attempt in range(8):
        try:
            with db.session() as session:
                return _claim(session, campaign_id, user_id, max_active_leases)
        except OperationalError as exc:
            if not _is_sqlite_busy(exc) or attempt == 7:
                raise
            time.sleep(0.02 * (attempt + 1))
        except IntegrityError:
            continue  # raced on the one-lease-per-person constraint: look again
    return None


def _claim(session: Session, campaign_id: int, user_id: int, max_active_leases: int) -> int | None:
    repository.lock_claimant(session, user_id)
    campaign = campaigns.get_campaign(session, campaign_id)
    user = session.get(User, user_id)
    if user is None:
        raise NotFound(f"user {user_id} does not exist")
    entry = entries.require_entry(session, campaign_id, user)
    now = utcnow()
    current = repository.active_lease_for(session, user_id, campaign_id, now)
    if current is not None:
        return current.id
    # A worker whose lease ran out while away gets it back if nobody took the slot.
    for lease in repository.expired_unsubmitted_leases(session, user_id, campaign_id, now):
        task = repository.lock_task(session, lease.task_id)
        if task is not None and repository.live_lease_count(session, task.id, now) < task.slots:
            _extend(lease, _term(lease, campaign), now)
            lease.released_at = None
            return lease.id
    if campaign.status == "closed":
        raise Conflict(
            "this campaign has ended: there is no more work in it. Thank you!", code="closed"
        )
    if campaign.status != "active":
        raise Conflict("this campaign is paused; please come back later", code="paused")
    held = repository.open_lease_count(session, user_id, now)
    if held >= max_active_leases:
        raise Conflict(
            f"you already hold {held} unfinished segments in other campaigns: "
            "submit one of them first",
            code="too_many_leases",
        )
    # Many workers ask at once, and all see the same first candidates: a task another claim
    # holds right now is passed over, not waited for (else every claim would queue behind
    # the one before, on each candidate in turn, holding a database connection all along).
    # Look again past the ones tried until none is left; then wait for those passed over.
    tried: set[int] = set()
    busy: list[int] = []
    gold = assign.wants_gold(campaign.gold_share)  # drawn once per new assignment
    while candidates := assign.candidates(session, campaign, user_id, now, tried, gold):
        for candidate in candidates:
            tried.add(candidate.id)
            task = repository.lock_task(session, candidate.id, skip_locked=True)
            if task is None:
                busy.append(candidate.id)
            elif repository.live_lease_count(session, task.id, now) < task.slots:
                return _new_lease(session, task, user_id, campaign, now, entry)
    for task_id in busy:
        task = repository.lock_task(session, task_id)
        if task is not None and repository.live_lease_count(session, task.id, now) < task.slots:
            return _new_lease(session, task, user_id, campaign, now, entry)
    return None


def _new_lease(
    session: Session,
    task: Task,
    user_id: int,
    campaign: Campaign,
    now: dt.datetime,
    entry: CampaignEntry,
) -> int:
    lease = Lease(
        task_id=task.id,
        user_id=user_id,
        entry_id=entry.id,
        acquired_at=now,
        heartbeat_at=now,
        expires_at=now + dt.timedelta(seconds=_term(None, campaign)),
    )
    session.add(lease)
    session.flush()
    log.info("phase1.lease.acquired lease_id=%s task_id=%s", lease.id, task.id)
    return lease.id


def _term(lease: Lease | None, campaign: Campaign) -> int:
    """How long a (new, if None) lease lasts from now: the lease time once it has an answer,
    before that the first-answer deadline (a claim that never answers returns its task soon:
    squatting costs the squatter a new claim every few minutes, not the campaign its work)."""
    if lease is not None and lease.first_answer_at is not None:
        return campaign.lease_seconds
    return min(campaign.first_answer_seconds, campaign.lease_seconds)


def _extend(lease: Lease, lease_seconds: int, now: dt.datetime) -> None:
    lease.heartbeat_at = now
    lease.expires_at = now + dt.timedelta(seconds=lease_seconds)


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


def _keep_alive(session: Session, lease: Lease, slots: int, lease_seconds: int) -> bool:
    """Extend a live lease; revive an expired one if its task (with ``slots`` places) still
    has a free place."""
    now = utcnow()
    if lease.submitted_at is not None:
        return False
    if lease.expires_at > now:
        # Saves come every few seconds: only write when half the lease has gone by.
        if (lease.expires_at - now).total_seconds() < lease_seconds / 2:
            _extend(lease, lease_seconds, now)
        return True
    locked = repository.lock_task(session, lease.task_id)
    if locked is not None and repository.live_lease_count(session, lease.task_id, now) < slots:
        _extend(lease, lease_seconds, now)
        return True
    return False


def heartbeat(session: Session, lease_id: int, user: User) -> Lease:
    p = _own(session, lease_id, user)
    lease = p.lease
    if lease.submitted_at is not None:
        raise Conflict("this segment is submitted", code="submitted")
    if lease.expires_at > utcnow():
        if lease.first_answer_at is not None:  # before the first answer: the deadline stands
            _extend(lease, p.campaign.lease_seconds, utcnow())
    elif not _keep_alive(session, lease, p.task.slots, _term(lease, p.campaign)):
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


def _validate(item: AnswerIn, frames: set[int], width: int, height: int) -> None:
    if not 8 <= len(item.idempotency_key) <= 64 or not item.idempotency_key.isprintable():
        raise InvalidInput("each answer needs an idempotency key of 8 to 64 characters")
    if item.frame not in frames:
        raise InvalidInput(f"frame {item.frame} is not part of this segment")
    if item.visible:
        x, y = item.x, item.y
        if x is None or y is None or not (math.isfinite(x) and math.isfinite(y)):
            raise InvalidInput(f"frame {item.frame}: a visible point needs x and y")
        if not (0 <= x < width and 0 <= y < height):
            raise InvalidInput(f"frame {item.frame}: ({x}, {y}) is outside the frame")
    if item.duration_ms is not None and not 0 <= item.duration_ms <= 86_400_000:
        raise InvalidInput("duration_ms must be between 0 and one day")


def save_answers(
    session: Session,
    lease_id: int,
    user: User,
    items: Sequence[AnswerIn],
    target: repository.SaveTarget | None,
) -> SaveResult:
    """Store answers idempotently: a key seen before returns the stored answer, unchanged.

    Answers on a lease that ran out are still stored (nothing typed is lost); they count once
    the lease is revived and submitted.
    """
    # Not _own(): saves are the hottest request. ``target`` comes with the session lookup
    # (repository.save_context): the lease and the few columns a save checks.
    if target is None:
        raise NotFound(f"assignment {lease_id} does not exist")
    lease = target.lease
    if lease.user_id != user.id:
        raise Forbidden("this assignment belongs to someone else")
    if lease.submitted_at is not None:
        raise Conflict("this segment is submitted and can no longer change", code="submitted")
    if not 1 <= len(items) <= 500:
        raise InvalidInput("send between 1 and 500 answers at a time")
    frames = set(target.frames)
    for item in items:
        _validate(item, frames, target.width, target.height)
    keys = [i.idempotency_key for i in items]
    if len(set(keys)) != len(keys):
        raise InvalidInput("idempotency keys repeat within one request")
    now = utcnow()
    rows: list[dict[str, object]] = [
        {
            "idempotency_key": i.idempotency_key,
            "lease_id": lease.id,
            "task_id": lease.task_id,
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
    if lease.first_answer_at is None:  # the first answer: the lease runs its full time now
        lease.first_answer_at = now
        if lease.expires_at > now:
            _extend(lease, target.lease_seconds, now)
    active = _keep_alive(session, lease, target.slots, target.lease_seconds)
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
    # Before anything is written: the track's submissions queue here, and what was read
    # before the wait is read again, so whoever
    # submits last sees every other submission (committed meanwhile, maybe by another app
    # process) and consolidates the track; nobody double-submits.
    repository.lock_track(session, p.track.id)
    session.refresh(p.lease)
    session.refresh(p.track)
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
    if not _keep_alive(session, lease, task.slots, campaign.lease_seconds):
        raise Conflict(
            "your time for this segment ran out and it was given to someone else",
            code="lease_expired",
        )
    lease.submitted_at = utcnow()
    session.flush()
    if len(repository.submitted_leases(session, task.id)) >= task.slots:
        task.status = "done"
    log.info("phase1.segment.submitted lease_id=%s task_id=%s", lease.id, task.id)
    revision = revisions.consolidate_track(session, track, query, video, campaign)
    return SubmitResult(campaign.completion_code, campaign.redirect_url, revision)
