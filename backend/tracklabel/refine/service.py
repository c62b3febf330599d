"""Phase 2 and 3: expert refinement of tracks under leases, with autosaved immutable revisions.

A refiner takes a track from a queue ("next": the tracks of one video one after another, one
refiner per track at a time). Every save is a new revision whose parent is the head the
refiner's editor last saw; a save on a stale parent is a conflict (409 with the current
head), unless every revision since that parent came from the same editor (its own save whose
answer was lost), so nothing is ever overwritten. A track is submitted only once every frame
was viewed; a submitted track is read-only to its refiner. Videos flagged challenging get a
second refinement (phase 3) by a different refiner.
"""

from __future__ import annotations

import datetime as dt
import logging
import time
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.exc import IntegrityError, OperationalError
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.db import Database, utcnow
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound
from tracklabel.gold import refine as gold_refine
from tracklabel.gold import repository as gold_repository
from tracklabel.gold.campaigns import check_choice
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore
from tracklabel.phase1.repository import live_lease_count, lock_task
from tracklabel.refine import repository, viewed
from tracklabel.refine.models import RefineQueue, RefineView
from tracklabel.tasks.models import Lease, Task
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points, encode_points, validate_points
from tracklabel.tracks.provenance import frame_provenance, provenance_array, provenance_meta

log = logging.getLogger(__name__)

QUERY_TOLERANCE_PX = 1e-3


# ---- queues ------------------------------------------------------------------------------


@dataclass(frozen=True)
class QueueSpec:
    name: str
    lease_seconds: int = 1800
    gold_share: float = 0.0
    assist_enabled: bool = False
    # Imported gold videos mixed in at the gold share (each gets a copy for this queue).
    gold_video_ids: Sequence[int] = ()


def create_queue(
    session: Session, spec: QueueSpec, author_id: int | None, store: MediaStore | None = None
) -> RefineQueue:
    """A refinement queue; with gold videos (``store`` needed to copy them), their copies'
    tracks are queued between the real ones as those are queued (gold.refine)."""
    name = spec.name.strip()
    if not name or len(name) > 128:
        raise InvalidInput("a refinement queue needs a name of 1 to 128 characters")
    if repository.get_queue_by_name(session, name) is not None:
        raise Conflict(f"a refinement queue named {name!r} already exists")
    if not 60 <= spec.lease_seconds <= 7 * 86400:
        raise InvalidInput("the lease must be between 60 s and 7 days")
    if not 0 <= spec.gold_share <= 1:
        raise InvalidInput("the gold share must be between 0 and 1")
    gold_chosen = check_choice(session, [], spec.gold_video_ids, spec.gold_share)
    if gold_chosen and store is None:
        raise ValueError("create_queue needs the media store to copy gold videos")
    queue = RefineQueue(
        name=name,
        lease_seconds=spec.lease_seconds,
        gold_share=spec.gold_share,
        assist_enabled=spec.assist_enabled,
        created_by=author_id,
    )
    session.add(queue)
    session.flush()
    if gold_chosen:
        assert store is not None
        gold_refine.add_copies(session, store, queue, gold_chosen)
    log.info("refine.queue.created queue_id=%s gold_videos=%s", queue.id, len(gold_chosen))
    return queue


def get_queue(session: Session, queue_id: int) -> RefineQueue:
    queue = repository.get_queue(session, queue_id)
    if queue is None:
        raise NotFound(f"refinement queue {queue_id} does not exist")
    return queue


def update_queue(
    session: Session,
    queue: RefineQueue,
    status: str | None = None,
    assist_enabled: bool | None = None,
    gold_share: float | None = None,
    gold_video_ids: Sequence[int] | None = None,
    store: MediaStore | None = None,
) -> RefineQueue:
    """Change the queue's rules; ``gold_video_ids`` adds gold videos (those it has already
    stay; their copies' tracks are queued at the next enqueue)."""
    screening = gold_refine.is_screening_queue(session, queue.id)
    if screening and (gold_share is not None or gold_video_ids):
        raise InvalidInput("a screening queue's gold is set when the screening is made")
    if gold_share is not None or gold_video_ids:
        share = queue.gold_share if gold_share is None else gold_share
        has = gold_repository.queue_has_gold(session, queue.id)
        if not 0 <= share <= 1:
            raise InvalidInput("the gold share must be between 0 and 1")
        if share > 0 and not (has or gold_video_ids):
            raise InvalidInput("a gold share above 0 needs gold videos (gold_video_ids)")
        if share <= 0 and gold_video_ids:
            raise InvalidInput("gold videos need a gold share above 0")
        chosen = gold_refine.choose(session, queue, gold_video_ids, share) if gold_video_ids else []
        if chosen:
            if store is None:
                raise ValueError("update_queue needs the media store to copy gold videos")
            gold_refine.add_copies(session, store, queue, chosen)
    if status is not None:
        if status not in ("active", "paused"):
            raise InvalidInput("status must be active or paused")
        queue.status = status
    if assist_enabled is not None:
        queue.assist_enabled = assist_enabled
    if gold_share is not None:
        if not 0 <= gold_share <= 1:
            raise InvalidInput("the gold share must be between 0 and 1")
        queue.gold_share = gold_share
    session.flush()
    return queue


@dataclass
class EnqueueResult:
    queued: int
    skipped: dict[str, int] = field(default_factory=dict)


def enqueue(
    session: Session,
    queue: RefineQueue,
    track_ids: Collection[int] = (),
    video_ids: Collection[int] = (),
    dataset_ids: Collection[int] = (),
) -> EnqueueResult:
    """Queue tracks (given one by one, or all of some videos or datasets) for phase 2.

    A track needs a revision to start from (phase 1's consensus, or an imported one); one
    already waiting in a queue, held by a refiner, or refined before is skipped, with the
    reason counted."""
    if not (track_ids or video_ids or dataset_ids):
        raise InvalidInput("choose tracks, videos or datasets to queue")
    for model, ids, what in (
        (Track, track_ids, "track"),
        (Video, video_ids, "video"),
        (Dataset, dataset_ids, "dataset"),
    ):
        missing = sorted(set(ids) - repository.existing_ids(session, model, ids))
        if missing:
            raise NotFound(f"{what} {missing[0]} does not exist")
    if gold_refine.is_screening_queue(session, queue.id):
        raise InvalidInput("a screening queue holds its gold videos only, no other tracks")
    rows = repository.tracks_of(session, track_ids, video_ids, dataset_ids)
    gold = gold_repository.gold_videos_by_id(session, {v.id for _t, _q, v in rows})
    named_tracks, named_videos = set(track_ids), set(video_ids)
    for track, _q, video in rows:
        if video.id in gold and (track.id in named_tracks or video.id in named_videos):
            raise InvalidInput(
                f"video {video.id} is a gold video: add it as the queue's gold "
                "(gold_video_ids), not as work",
                code="gold_video",
            )
    tasks = repository.refine_tasks_of_tracks(session, [t.id for t, _q, _v in rows])
    by_track: dict[int, list[Task]] = {}
    for task in tasks:
        by_track.setdefault(task.track_id, []).append(task)
    result = EnqueueResult(0)
    new: list[tuple[int, Task]] = []
    for track, _query, video in rows:
        reason = (
            "gold video (add it as the queue's gold)"
            if video.id in gold
            else _not_queueable(track, by_track.get(track.id, []))
        )
        if reason:
            result.skipped[reason] = result.skipped.get(reason, 0) + 1
            continue
        new.append(
            (
                video.id,
                Task.refinement("phase2", queue.id, track.id, track.head_revision_id),
            )
        )
        result.queued += 1
    # Added in this order, the tasks get their ids in this order (gold among the real).
    session.add_all(gold_refine.place(session, queue, new))
    session.flush()
    log.info("refine.queue.enqueued queue_id=%s queued=%s", queue.id, result.queued)
    return result


def _not_queueable(track: Track, tasks: Sequence[Task]) -> str | None:
    if track.head_revision_id is None:
        return "no revision to start from (run phase 1 or import tracks first)"
    if any(t.status == "open" for t in tasks):
        return "already queued or being refined"
    if any(t.status == "done" for t in tasks):
        return "already refined"
    return None


# ---- leases ------------------------------------------------------------------------------


def _is_sqlite_busy(exc: OperationalError) -> bool:
    return "locked" in str(exc.orig).lower() or "busy" in str(exc.orig).lower()


def next_task(
    db: Database, queue_id: int, user: User, request_session: Session | None = None
) -> int | None:
    """The refiner's current track in this queue, else the next one under a new lease; None
    when the queue has nothing left for them. Runs in its own short transaction, like
    phase 1's claim (see phase1.service.next_assignment)."""
    if request_session is not None:
        request_session.commit()
    for attempt in range(8):
        try:
            with db.session() as session:
                return _claim(session, queue_id, user.id)
        except OperationalError as exc:
            if not _is_sqlite_busy(exc) or attempt == 7:
                raise
            time.sleep(0.02 * (attempt + 1))
        except IntegrityError:
            continue
    return None


def _claim(session: Session, queue_id: int, user_id: int) -> int | None:
    if repository.get_queue(session, queue_id) is None:
        raise NotFound(f"refinement queue {queue_id} does not exist")
    user = session.get(User, user_id)
    if user is None:
        raise NotFound(f"user {user_id} does not exist")
    screening = gold_refine.may_claim(session, queue_id, user)
    repository.lock_queue(session, queue_id)
    queue = get_queue(session, queue_id)
    now = utcnow()
    current = repository.active_lease_for(session, user_id, queue_id, now)
    if current is not None:
        return current.id
    for lease in repository.expired_unsubmitted_leases(session, user_id, queue_id, now):
        task = lock_task(session, lease.task_id)
        if task is not None and live_lease_count(session, task.id, now) < task.slots:
            _extend(lease, queue.lease_seconds, now)
            lease.released_at = None
            return lease.id
    if queue.status != "active":
        raise Conflict("this refinement queue is paused", code="paused")
    prefer = repository.last_video_of(session, user_id, queue_id)
    tried: set[int] = set()
    gold = gold_refine.draw(queue)  # drawn once per new lease; counts when a video starts
    while cands := gold_refine.candidates(
        session, queue, user_id, now, prefer, tried, gold, screening=screening
    ):
        for cand in cands:
            tried.add(cand.id)
            task = lock_task(session, cand.id)
            if task is None or live_lease_count(session, task.id, now) >= task.slots:
                continue
            track = session.get(Track, task.track_id)
            if track is not None and track.head_revision_id is not None:
                # Start from the newest state of the track (an import may have come since).
                task.base_revision_id = track.head_revision_id
            lease = Lease(
                task_id=task.id,
                user_id=user_id,
                acquired_at=now,
                heartbeat_at=now,
                expires_at=now + dt.timedelta(seconds=queue.lease_seconds),
            )
            session.add(lease)
            session.flush()
            log.info("refine.lease.acquired lease_id=%s task_id=%s", lease.id, task.id)
            return lease.id
    return None


def _extend(lease: Lease, lease_seconds: int, now: dt.datetime) -> None:
    lease.heartbeat_at = now
    lease.expires_at = now + dt.timedelta(seconds=lease_seconds)


def _keep_alive(session: Session, lease: Lease, queue: RefineQueue) -> bool:
    """Extend a live lease; revive an expired one if nobody else took the track meanwhile."""
    now = utcnow()
    if lease.expires_at > now and lease.released_at is None:
        _extend(lease, queue.lease_seconds, now)
        return True
    locked = lock_task(session, lease.task_id)
    if locked is not None and live_lease_count(session, lease.task_id, now) < locked.slots:
        _extend(lease, queue.lease_seconds, now)
        lease.released_at = None
        return True
    return False


# ---- assignments -------------------------------------------------------------------------


@dataclass
class Parts:
    lease: Lease
    task: Task
    track: Track
    query: Query
    video: Video
    queue: RefineQueue


@dataclass
class ReviewNote:
    comment: str
    reviewer: str | None
    created_at: dt.datetime


@dataclass
class RefineAssignment(Parts):
    base: TrackRevision
    head: TrackRevision
    points: NDArray[np.float32]
    viewed: NDArray[np.bool_]
    phase1_spread: list[float | None] | None
    phase1_answers: list[int] | None
    review: ReviewNote | None

    @property
    def phase(self) -> int:
        return 3 if self.task.kind == "phase3" else 2

    @property
    def submitted(self) -> bool:
        return self.lease.submitted_at is not None


def _own(session: Session, lease_id: int, user: User) -> Parts:
    found = repository.lease_parts(session, lease_id)
    if found is None:
        raise NotFound(f"refinement task {lease_id} does not exist")
    parts = Parts(*found)
    if parts.lease.user_id != user.id:
        raise Forbidden("this track is being refined by someone else")
    return parts


def _review_note(session: Session, task: Task) -> ReviewNote | None:
    if task.review_event_id is None:
        return None
    found = repository.review_event(session, task.review_event_id)
    if found is None:
        return None
    event, reviewer = found
    name = (reviewer.username or reviewer.display_name) if reviewer else None
    return ReviewNote(event.comment, name, event.created_at)


def get_assignment(session: Session, lease_id: int, user: User) -> RefineAssignment:
    p = _own(session, lease_id, user)
    head_id = p.track.head_revision_id
    if p.lease.submitted_at is not None and p.task.result_revision_id is not None:
        head_id = p.task.result_revision_id  # what they submitted, read-only
    base = repository.get_revision(session, p.task.base_revision_id or head_id or -1)
    head = repository.get_revision(session, head_id or -1)
    if base is None or head is None:
        raise NotFound(f"track {p.track.id} has no revision to refine")
    view = repository.get_view(session, p.lease.id)
    spread, answers = repository.phase1_consensus(session, p.track.id)
    return RefineAssignment(
        p.lease,
        p.task,
        p.track,
        p.query,
        p.video,
        p.queue,
        base=base,
        head=head,
        points=decode_points(head.points, head.num_frames),
        viewed=viewed.unpack(view.viewed if view else None, p.video.num_frames),
        phase1_spread=spread,
        phase1_answers=answers,
        review=_review_note(session, p.task),
    )


def _record_views(
    session: Session, lease: Lease, num_frames: int, ranges: Sequence[Sequence[int]]
) -> NDArray[np.bool_]:
    try:
        seen = viewed.ranges_to_mask(ranges, num_frames)
    except ValueError as exc:
        raise InvalidInput(str(exc)) from exc
    if len(ranges) > 10_000:
        raise InvalidInput("send at most 10000 viewed ranges")
    view = repository.get_view(session, lease.id)
    if view is None:
        view = RefineView(lease_id=lease.id, num_frames=num_frames, viewed=viewed.pack(seen))
        session.add(view)
        return seen
    merged = viewed.unpack(view.viewed, num_frames) | seen
    if not seen.any():
        return merged
    view.viewed = viewed.pack(merged)
    view.updated_at = utcnow()
    return merged


@dataclass
class HeartbeatResult:
    expires_at: dt.datetime
    viewed_frames: int


def heartbeat(
    session: Session, lease_id: int, user: User, ranges: Sequence[Sequence[int]] = ()
) -> HeartbeatResult:
    p = _own(session, lease_id, user)
    if p.lease.submitted_at is not None:
        raise Conflict("this track is submitted", code="submitted")
    if not _keep_alive(session, p.lease, p.queue):
        raise Conflict(
            "your time for this track ran out and it was given to someone else",
            code="lease_expired",
        )
    seen = _record_views(session, p.lease, p.video.num_frames, ranges)
    session.flush()
    return HeartbeatResult(p.lease.expires_at, int(seen.sum()))


# ---- saving ------------------------------------------------------------------------------


@dataclass(frozen=True)
class RevisionIn:
    idempotency_key: str
    parent_id: int
    editor_id: str
    points: list[tuple[float | None, float | None, bool]]
    viewed: Sequence[Sequence[int]] = ()
    edited_frames: Sequence[int] = ()
    # Provenance (tracks/provenance.py) of the saved state: assist proposals not (yet)
    # confirmed, and proposals a person confirmed; every other frame is human.
    machine_frames: Sequence[int] = ()
    confirmed_frames: Sequence[int] = ()


@dataclass
class SavedRevision:
    revision: TrackRevision
    viewed_frames: int
    created: bool


def head_summary(session: Session, track: Track) -> dict[str, object]:
    """What a client shown a conflict needs to know of the current head."""
    head = repository.get_revision(session, track.head_revision_id or -1)
    if head is None:
        return {"head": None}
    author = session.get(User, head.author_id) if head.author_id is not None else None
    return {
        "head": {
            "id": head.id,
            "phase": head.phase,
            "author": (author.username or author.display_name) if author else None,
            "created_at": head.created_at,
        }
    }


def _check_key(key: str) -> None:
    if not 8 <= len(key) <= 64 or not key.isascii() or not key.isprintable():
        raise InvalidInput("a save needs an idempotency key of 8 to 64 printable ASCII characters")


def _check_query_frame(xy: NDArray[np.float64], vis: NDArray[np.bool_], query: Query) -> None:
    t = query.frame
    if (
        not vis[t]
        or abs(xy[t, 0] - query.x) > QUERY_TOLERANCE_PX
        or abs(xy[t, 1] - query.y) > QUERY_TOLERANCE_PX
    ):
        raise InvalidInput(
            f"frame {t} is the query frame: its point is fixed, visible, at "
            f"({query.x:g}, {query.y:g})"
        )


def _parent_for(session: Session, track: Track, parent_id: int, editor_id: str) -> int:
    """The parent of the new revision: the head, if the client's parent is the head or every
    revision since it came from this same editor (a save whose answer never arrived)."""
    head = track.head_revision_id
    if head is None or parent_id == head:
        return parent_id if head is None else head
    newer = repository.revisions_after(session, track.id, parent_id)
    chain_ok = bool(newer) and all(r.meta.get("editor_id") == editor_id for r in newer)
    parent = repository.get_revision(session, parent_id)
    if chain_ok and parent is not None and parent.track_id == track.id:
        return head
    raise Conflict(
        "this track changed since you opened it: another revision was saved on top of yours",
        code="stale_parent",
        extra=head_summary(session, track),
    )


def save_revision(session: Session, lease_id: int, user: User, body: RevisionIn) -> SavedRevision:
    """Store the refiner's track as a new revision (idempotent by key)."""
    _check_key(body.idempotency_key)
    if not 1 <= len(body.editor_id) <= 64 or not body.editor_id.isascii():
        raise InvalidInput("editor_id must be 1 to 64 ASCII characters")
    p = _own(session, lease_id, user)
    known = repository.revision_by_key(session, body.idempotency_key)
    if known is not None:
        if known.track_id != p.track.id or known.meta.get("lease_id") != p.lease.id:
            raise Conflict("this idempotency key was used for another save")
        seen = _record_views(session, p.lease, p.video.num_frames, body.viewed)
        return SavedRevision(known, int(seen.sum()), created=False)
    if p.lease.submitted_at is not None:
        raise Conflict("this track is submitted and can no longer change", code="submitted")
    try:
        xy, vis = validate_points(body.points, p.video.num_frames, p.video.width, p.video.height)
    except ValueError as exc:
        raise InvalidInput(str(exc), code="invalid_points") from exc
    _check_query_frame(xy, vis, p.query)
    try:
        codes = provenance_array(p.video.num_frames, body.machine_frames, body.confirmed_frames)
    except ValueError as exc:
        raise InvalidInput(str(exc), code="invalid_provenance") from exc
    edited = sorted({int(t) for t in body.edited_frames})
    if edited and not (edited[0] >= 0 and edited[-1] < p.video.num_frames):
        raise InvalidInput("edited frames must be frames of the video")
    if not _keep_alive(session, p.lease, p.queue):
        raise Conflict(
            "your time for this track ran out and it was given to someone else",
            code="lease_expired",
        )
    repository.lock_track(session, p.track.id)
    session.refresh(p.track)
    parent = _parent_for(session, p.track, body.parent_id, body.editor_id)
    revision = TrackRevision(
        track_id=p.track.id,
        phase=3 if p.task.kind == "phase3" else 2,
        author_id=user.id,
        parent_id=parent,
        num_frames=p.video.num_frames,
        points=encode_points(xy, vis),
        meta={
            "source": "refine",
            "lease_id": p.lease.id,
            "task_id": p.task.id,
            "editor_id": body.editor_id,
            "edited_frames": edited,
            **provenance_meta(codes),
        },
        idempotency_key=body.idempotency_key,
    )
    session.add(revision)
    session.flush()
    p.track.head_revision_id = revision.id
    p.track.status = "refining"
    seen = _record_views(session, p.lease, p.video.num_frames, body.viewed)
    session.flush()
    log.info("refine.revision.saved track_id=%s revision_id=%s", p.track.id, revision.id)
    return SavedRevision(revision, int(seen.sum()), created=True)


# ---- submitting --------------------------------------------------------------------------


@dataclass
class SubmitResult:
    revision: TrackRevision
    phase3_task: Task | None


def submit(
    session: Session,
    lease_id: int,
    user: User,
    revision_id: int,
    ranges: Sequence[Sequence[int]] = (),
) -> SubmitResult:
    """Hand the track in: its revision ``revision_id`` (which must be the head) is the result.

    Refused until every frame was viewed. Idempotent: submitting again answers the same."""
    p = _own(session, lease_id, user)
    if p.lease.submitted_at is not None:
        done = repository.get_revision(session, p.task.result_revision_id or -1)
        if done is None or done.id != revision_id:
            raise Conflict("this track is already submitted", code="submitted")
        return SubmitResult(done, None)
    seen = _record_views(session, p.lease, p.video.num_frames, ranges)
    if not seen.all():
        missing = np.flatnonzero(~seen)
        raise InvalidInput(
            f"{len(missing)} of {p.video.num_frames} frames have not been viewed yet "
            f"(first: frame {int(missing[0])}); play or step through the whole track",
            code="not_viewed",
            extra={"unviewed_frames": len(missing), "first_unviewed": int(missing[0])},
        )
    if not _keep_alive(session, p.lease, p.queue):
        raise Conflict(
            "your time for this track ran out and it was given to someone else",
            code="lease_expired",
        )
    repository.lock_track(session, p.track.id)
    session.refresh(p.track)
    if p.track.head_revision_id != revision_id:
        raise Conflict(
            "this is not the newest revision of the track: save first, or reload",
            code="stale_parent",
            extra=head_summary(session, p.track),
        )
    revision = repository.get_revision(session, revision_id)
    assert revision is not None
    if revision.phase < (3 if p.task.kind == "phase3" else 2):
        # Nothing changed: the result is still a revision of this phase, by this refiner.
        revision = _copy_as_refined(session, p, revision, user)
    now = utcnow()
    p.lease.submitted_at = now
    p.task.status = "done"
    p.task.result_revision_id = revision.id
    p.track.status = "submitted"
    phase3 = None
    if p.task.kind == "phase2" and p.video.challenging:
        phase3 = _queue_phase3(session, p.task, revision, user.id)
    session.flush()
    log.info("refine.track.submitted lease_id=%s revision_id=%s", p.lease.id, revision.id)
    return SubmitResult(revision, phase3)


def _copy_as_refined(
    session: Session, p: Parts, source: TrackRevision, user: User
) -> TrackRevision:
    revision = TrackRevision(
        track_id=p.track.id,
        phase=3 if p.task.kind == "phase3" else 2,
        author_id=user.id,
        parent_id=source.id,
        num_frames=source.num_frames,
        points=source.points,
        meta={
            "source": "refine",
            "lease_id": p.lease.id,
            "task_id": p.task.id,
            "unchanged": True,
            **provenance_meta(frame_provenance(source.meta, source.num_frames)),
        },
    )
    session.add(revision)
    session.flush()
    p.track.head_revision_id = revision.id
    return revision


def _queue_phase3(
    session: Session, task: Task, result: TrackRevision, refiner_id: int | None
) -> Task:
    phase3 = Task.refinement(
        "phase3", task.queue_id, task.track_id, result.id, excluded_user_id=refiner_id
    )
    session.add(phase3)
    session.flush()
    return phase3


def set_challenging(session: Session, video: Video, challenging: bool) -> int:
    """Flag (or unflag) a video as challenging. Flagging queues every track whose phase 2 is
    done for phase 3, to a different refiner; returns how many were queued."""
    video.challenging = challenging
    session.flush()
    if not challenging:
        return 0
    rows = repository.tracks_of(session, video_ids=[video.id])
    tasks = repository.refine_tasks_of_tracks(session, [t.id for t, _q, _v in rows])
    queued = 0
    for track, _q, _v in rows:
        mine = [t for t in tasks if t.track_id == track.id]
        if any(t.kind == "phase3" for t in mine) or any(t.status == "open" for t in mine):
            continue
        done = [t for t in mine if t.kind == "phase2" and t.status == "done"]
        if not done:
            continue
        last = done[-1]
        result = repository.get_revision(session, last.result_revision_id or -1)
        if result is None:
            continue
        refiner = next(
            (
                lease.user_id
                for lease, _u in repository.leases_of_tasks(session, [last.id])
                if lease.submitted_at
            ),
            None,
        )
        _queue_phase3(session, last, result, refiner)
        queued += 1
    log.info("refine.video.challenging video_id=%s phase3_tasks=%s", video.id, queued)
    return queued
