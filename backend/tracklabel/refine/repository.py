"""Queries for refinement queues, their tasks and leases, views and reviews."""

from __future__ import annotations

import datetime as dt
from collections.abc import Collection, Sequence

from sqlalchemy import case, literal, or_, select, true
from sqlalchemy.orm import Session, defer

from tracklabel.auth.models import User
from tracklabel.db import lock_row
from tracklabel.media.models import Dataset, Video
from tracklabel.phase1.repository import live_condition
from tracklabel.refine.models import RefineQueue, RefineView, ReviewEvent
from tracklabel.tasks.models import Lease, Task
from tracklabel.tracks.models import Query, Track, TrackRevision

REFINE_KINDS = ("phase2", "phase3")


def get_queue(session: Session, queue_id: int) -> RefineQueue | None:
    return session.get(RefineQueue, queue_id)


def get_queue_by_name(session: Session, name: str) -> RefineQueue | None:
    return session.scalar(select(RefineQueue).where(RefineQueue.name == name))


def list_queues(session: Session) -> list[RefineQueue]:
    return list(session.scalars(select(RefineQueue).order_by(RefineQueue.id)))


def lock_track(session: Session, track_id: int) -> None:
    """Serialise writers of one track (the head read after it is fresh): see db.lock_row."""
    lock_row(session, "tracks", track_id)


def lock_queue(session: Session, queue_id: int) -> None:
    lock_row(session, "refine_queues", queue_id)


def tracks_of(
    session: Session,
    track_ids: Collection[int] = (),
    video_ids: Collection[int] = (),
    dataset_ids: Collection[int] = (),
) -> list[tuple[Track, Query, Video]]:
    conds = []
    if track_ids:
        conds.append(Track.id.in_(list(track_ids)))
    if video_ids:
        conds.append(Track.video_id.in_(list(video_ids)))
    if dataset_ids:
        conds.append(Video.dataset_id.in_(list(dataset_ids)))
    if not conds:
        return []
    rows = session.execute(
        select(Track, Query, Video)
        .join(Query, Query.id == Track.query_id)
        .join(Video, Video.id == Track.video_id)
        .where(or_(*conds))
        .order_by(Video.id, Query.frame, Track.id)
    )
    return [(t, q, v) for t, q, v in rows]


def existing_ids(
    session: Session, model: type[Track | Video | Dataset], ids: Collection[int]
) -> set[int]:
    if not ids:
        return set()
    return set(session.scalars(select(model.id).where(model.id.in_(list(ids)))))


def refine_tasks_of_tracks(session: Session, track_ids: Collection[int]) -> list[Task]:
    if not track_ids:
        return []
    return list(
        session.scalars(
            select(Task)
            .where(Task.track_id.in_(list(track_ids)), Task.kind.in_(REFINE_KINDS))
            .order_by(Task.id)
        )
    )


def active_lease_for(
    session: Session, user_id: int, queue_id: int, now: dt.datetime
) -> Lease | None:
    return session.scalar(
        select(Lease)
        .join(Task, Task.id == Lease.task_id)
        .where(
            Lease.user_id == user_id,
            Task.queue_id == queue_id,
            Lease.submitted_at.is_(None),
            Lease.released_at.is_(None),
            Lease.expires_at > now,
        )
        .order_by(Lease.id)
        .limit(1)
    )


def expired_unsubmitted_leases(
    session: Session, user_id: int, queue_id: int, now: dt.datetime
) -> list[Lease]:
    return list(
        session.scalars(
            select(Lease)
            .join(Task, Task.id == Lease.task_id)
            .where(
                Lease.user_id == user_id,
                Task.queue_id == queue_id,
                Task.status == "open",
                Lease.submitted_at.is_(None),
                Lease.expires_at <= now,
            )
            .order_by(Lease.id)
        )
    )


def last_video_of(session: Session, user_id: int, queue_id: int) -> int | None:
    """The video of this person's newest lease in the queue (its tracks come next)."""
    return session.scalar(
        select(Track.video_id)
        .join(Task, Task.track_id == Track.id)
        .join(Lease, Lease.task_id == Task.id)
        .where(Lease.user_id == user_id, Task.queue_id == queue_id)
        .order_by(Lease.id.desc())
        .limit(1)
    )


def candidate_rows(
    session: Session,
    queue_id: int,
    user_id: int,
    now: dt.datetime,
    prefer_video: int | None,
    exclude: Collection[int] = (),
    limit: int = 20,
    gold: bool | None = None,
) -> list[tuple[Task, int]]:
    """Open tasks nobody holds that this person may take, with their video's id: theirs
    first (returned to them), then the tracks of the video they worked on last, then in queue
    order. ``gold`` keeps only tasks of gold videos (True) or only the others (False)."""
    from tracklabel.gold.repository import is_gold_video

    live = select(Lease.id).where(Lease.task_id == Task.id, live_condition(now))
    mine = select(Lease.id).where(Lease.task_id == Task.id, Lease.user_id == user_id)
    first = case((Task.assignee_id == user_id, 0), else_=1)
    same_video = case((Track.video_id == prefer_video, 0), else_=1) if prefer_video else literal(0)
    stmt = (
        select(Task, Track.video_id)
        .join(Track, Track.id == Task.track_id)
        .join(Query, Query.id == Track.query_id)
        .where(
            Task.queue_id == queue_id,
            Task.status == "open",
            ~live.exists(),
            ~mine.exists(),
            or_(Task.assignee_id.is_(None), Task.assignee_id == user_id),
            or_(Task.excluded_user_id.is_(None), Task.excluded_user_id != user_id),
            Task.id.not_in(list(exclude)) if exclude else true(),
        )
        .order_by(first, same_video, Track.video_id, Query.frame, Track.id, Task.id)
        .limit(limit)
    )
    if gold is not None:
        is_gold = is_gold_video(Track.video_id)
        stmt = stmt.where(is_gold if gold else ~is_gold)
    return [(t, int(v)) for t, v in session.execute(stmt)]


def lease_parts(
    session: Session, lease_id: int
) -> tuple[Lease, Task, Track, Query, Video, RefineQueue] | None:
    row = session.execute(
        select(Lease, Task, Track, Query, Video, RefineQueue)
        .join(Task, Task.id == Lease.task_id)
        .join(Track, Track.id == Task.track_id)
        .join(Query, Query.id == Track.query_id)
        .join(Video, Video.id == Track.video_id)
        .join(RefineQueue, RefineQueue.id == Task.queue_id)
        .where(Lease.id == lease_id)
    ).first()
    return None if row is None else (row[0], row[1], row[2], row[3], row[4], row[5])


def get_revision(session: Session, revision_id: int) -> TrackRevision | None:
    return session.get(TrackRevision, revision_id)


def revision_by_key(session: Session, key: str) -> TrackRevision | None:
    return session.scalar(select(TrackRevision).where(TrackRevision.idempotency_key == key))


def revisions_after(session: Session, track_id: int, after_id: int) -> list[TrackRevision]:
    """Revisions of the track newer than ``after_id``, newest first."""
    return list(
        session.scalars(
            select(TrackRevision)
            .where(TrackRevision.track_id == track_id, TrackRevision.id > after_id)
            .order_by(TrackRevision.id.desc())
        )
    )


def _consensus_of(meta: dict[str, object]) -> tuple[list[float | None] | None, list[int] | None]:
    spread = meta.get("spread_px")
    vis, hid = meta.get("n_visible"), meta.get("n_hidden")
    answers = (
        [int(a) + int(b) for a, b in zip(vis, hid, strict=False)]
        if isinstance(vis, list) and isinstance(hid, list)
        else None
    )
    return (list(spread) if isinstance(spread, list) else None), answers


def phase1_consensus(
    session: Session, track_id: int
) -> tuple[list[float | None] | None, list[int] | None]:
    """The phase-1 consensus's spread (px) and number of answers per frame, from its meta
    (None for each without a consensus revision)."""
    meta = (
        session.scalar(
            select(TrackRevision.meta)
            .where(TrackRevision.track_id == track_id, TrackRevision.phase == 1)
            .order_by(TrackRevision.id.desc())
            .limit(1)
        )
        or {}
    )
    return _consensus_of(meta)


def phase1_consensus_of_tracks(
    session: Session, track_ids: Collection[int]
) -> dict[int, tuple[list[float | None] | None, list[int] | None]]:
    """phase1_consensus for many tracks in one query (tracks without one are left out)."""
    if not track_ids:
        return {}
    rows = session.execute(
        select(TrackRevision.track_id, TrackRevision.meta)
        .where(TrackRevision.track_id.in_(list(track_ids)), TrackRevision.phase == 1)
        .order_by(TrackRevision.id)
    )
    newest: dict[int, dict[str, object]] = {}
    for track_id, meta in rows:
        newest[track_id] = meta or {}
    return {t: _consensus_of(m) for t, m in newest.items()}


def get_view(session: Session, lease_id: int) -> RefineView | None:
    return session.get(RefineView, lease_id)


def review_event(session: Session, event_id: int) -> tuple[ReviewEvent, User | None] | None:
    row = session.execute(
        select(ReviewEvent, User)
        .outerjoin(User, User.id == ReviewEvent.reviewer_id)
        .where(ReviewEvent.id == event_id)
    ).first()
    return None if row is None else (row[0], row[1])


def track_reviews(session: Session, track_id: int) -> list[tuple[ReviewEvent, User | None]]:
    rows = session.execute(
        select(ReviewEvent, User)
        .outerjoin(User, User.id == ReviewEvent.reviewer_id)
        .where(ReviewEvent.track_id == track_id)
        .order_by(ReviewEvent.id)
    )
    return [(e, u) for e, u in rows]


def user_leases(
    session: Session, user_id: int, limit: int = 200
) -> list[tuple[Lease, Task, Track, Query, Video, RefineQueue]]:
    """This person's refinement leases, newest first."""
    rows = session.execute(
        select(Lease, Task, Track, Query, Video, RefineQueue)
        .join(Task, Task.id == Lease.task_id)
        .join(Track, Track.id == Task.track_id)
        .join(Query, Query.id == Track.query_id)
        .join(Video, Video.id == Track.video_id)
        .join(RefineQueue, RefineQueue.id == Task.queue_id)
        .where(Lease.user_id == user_id)
        .order_by(Lease.id.desc())
        .limit(limit)
    )
    return [(r[0], r[1], r[2], r[3], r[4], r[5]) for r in rows]


def assigned_open_tasks(
    session: Session, user_id: int
) -> list[tuple[Task, Track, Query, Video, RefineQueue]]:
    """Tasks returned to this person by review that they have not opened yet."""
    held = select(Lease.id).where(Lease.task_id == Task.id, Lease.user_id == user_id)
    rows = session.execute(
        select(Task, Track, Query, Video, RefineQueue)
        .join(Track, Track.id == Task.track_id)
        .join(Query, Query.id == Track.query_id)
        .join(Video, Video.id == Track.video_id)
        .join(RefineQueue, RefineQueue.id == Task.queue_id)
        .where(Task.assignee_id == user_id, Task.status == "open", ~held.exists())
        .order_by(Task.id)
    )
    return [(r[0], r[1], r[2], r[3], r[4]) for r in rows]


def queue_tasks(session: Session, queue_id: int) -> list[tuple[Task, Track, Video]]:
    rows = session.execute(
        select(Task, Track, Video)
        .join(Track, Track.id == Task.track_id)
        .join(Video, Video.id == Track.video_id)
        .where(Task.queue_id == queue_id)
        .order_by(Task.id)
    )
    return [(t, tr, v) for t, tr, v in rows]


def queue_leases(session: Session, queue_id: int) -> list[tuple[Lease, User]]:
    rows = session.execute(
        select(Lease, User)
        .join(Task, Task.id == Lease.task_id)
        .join(User, User.id == Lease.user_id)
        .where(Task.queue_id == queue_id)
        .order_by(Lease.id)
    )
    return [(lease, user) for lease, user in rows]


def leases_of_tasks(session: Session, task_ids: Sequence[int]) -> list[tuple[Lease, User]]:
    if not task_ids:
        return []
    rows = session.execute(
        select(Lease, User)
        .join(User, User.id == Lease.user_id)
        .where(Lease.task_id.in_(list(task_ids)))
        .order_by(Lease.id)
    )
    return [(lease, user) for lease, user in rows]


def video_tracks_with_heads(
    session: Session, video_id: int
) -> list[tuple[Track, Query, TrackRevision | None]]:
    rows = session.execute(
        select(Track, Query, TrackRevision)
        .join(Query, Query.id == Track.query_id)
        .outerjoin(TrackRevision, TrackRevision.id == Track.head_revision_id)
        .where(Track.video_id == video_id)
        .order_by(Query.frame, Query.id)
    )
    return [(t, q, r) for t, q, r in rows]


def revision_summaries(session: Session, track_id: int) -> list[tuple[TrackRevision, User | None]]:
    """Every revision of the track without loading its points, oldest first."""
    rows = session.execute(
        select(TrackRevision, User)
        .options(defer(TrackRevision.points))
        .outerjoin(User, User.id == TrackRevision.author_id)
        .where(TrackRevision.track_id == track_id)
        .order_by(TrackRevision.id)
    )
    return [(r, u) for r, u in rows]


def user_names(session: Session, user_ids: Collection[int]) -> dict[int, str]:
    if not user_ids:
        return {}
    rows = session.execute(
        select(User.id, User.username, User.display_name).where(User.id.in_(list(user_ids)))
    )
    return {int(i): (u or d) for i, u, d in rows}
