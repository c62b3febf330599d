"""Queries for campaigns, phase-1 tasks, leases and answers."""

from __future__ import annotations

import datetime as dt
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any, cast

from sqlalchemy import Table, and_, bindparam, func, or_, select, true
from sqlalchemy.orm import Session
from sqlalchemy.sql.dml import ReturningInsert

from tracklabel.auth.models import User
from tracklabel.auth.repository import LIVE_SESSION
from tracklabel.db import lock_row
from tracklabel.media.models import Video
from tracklabel.tasks.models import (
    Campaign,
    CampaignEntry,
    CampaignVideo,
    Lease,
    Phase1Answer,
    Task,
)
from tracklabel.tracks.models import Query, Track, TrackRevision


def get_campaign(session: Session, campaign_id: int) -> Campaign | None:
    return session.get(Campaign, campaign_id)


def get_campaign_by_name(session: Session, name: str) -> Campaign | None:
    return session.scalar(select(Campaign).where(Campaign.name == name))


def list_campaigns(session: Session, status: str | None = None) -> list[Campaign]:
    stmt = select(Campaign).order_by(Campaign.id)
    if status is not None:
        stmt = stmt.where(Campaign.status == status)
    return list(session.scalars(stmt))


def campaign_videos(session: Session, campaign_id: int) -> list[Video]:
    return list(
        session.scalars(
            select(Video)
            .join(CampaignVideo, CampaignVideo.video_id == Video.id)
            .where(CampaignVideo.campaign_id == campaign_id)
            .order_by(Video.id)
        )
    )


def tracks_needing_phase1(session: Session, video_id: int) -> list[tuple[Track, Query]]:
    """Tracks with no phase-1 revision and no phase-1 task yet."""
    has_rev = select(TrackRevision.id).where(
        TrackRevision.track_id == Track.id, TrackRevision.phase == 1
    )
    has_task = select(Task.id).where(Task.track_id == Track.id, Task.kind == "phase1")
    rows = session.execute(
        select(Track, Query)
        .join(Query, Query.id == Track.query_id)
        .where(Track.video_id == video_id, ~has_rev.exists(), ~has_task.exists())
        .order_by(Track.id)
    )
    return [(t, q) for t, q in rows]


def live_condition(now: dt.datetime):  # type: ignore[no-untyped-def]
    """A lease that holds a slot: submitted, or not yet expired (and not released)."""
    return or_(
        Lease.submitted_at.is_not(None),
        and_(Lease.expires_at > now, Lease.released_at.is_(None)),
    )


def active_lease_for(
    session: Session, user_id: int, campaign_id: int, now: dt.datetime
) -> Lease | None:
    return session.scalar(
        select(Lease)
        .join(Task, Task.id == Lease.task_id)
        .where(
            Lease.user_id == user_id,
            Task.campaign_id == campaign_id,
            Lease.submitted_at.is_(None),
            Lease.released_at.is_(None),
            Lease.expires_at > now,
        )
        .order_by(Lease.id)
        .limit(1)
    )


def open_lease_count(session: Session, user_id: int, now: dt.datetime) -> int:
    """Live, unsubmitted phase-1 leases the person holds, in every campaign."""
    return int(
        session.scalar(
            select(func.count(Lease.id))
            .join(Task, Task.id == Lease.task_id)
            .where(
                Lease.user_id == user_id,
                Task.kind == "phase1",
                Lease.submitted_at.is_(None),
                Lease.released_at.is_(None),
                Lease.expires_at > now,
            )
        )
        or 0
    )


def expired_unsubmitted_leases(
    session: Session, user_id: int, campaign_id: int, now: dt.datetime
) -> list[Lease]:
    return list(
        session.scalars(
            select(Lease)
            .join(Task, Task.id == Lease.task_id)
            .where(
                Lease.user_id == user_id,
                Task.campaign_id == campaign_id,
                Lease.submitted_at.is_(None),
                Lease.expires_at <= now,
            )
            .order_by(Lease.id)
        )
    )


def live_lease_count(session: Session, task_id: int, now: dt.datetime) -> int:
    return int(
        session.scalar(
            select(func.count(Lease.id)).where(Lease.task_id == task_id, live_condition(now))
        )
        or 0
    )


def candidate_tasks(
    session: Session,
    campaign_id: int,
    user_id: int,
    now: dt.datetime,
    exclude: Collection[int] = (),
    limit: int = 20,
    *,
    gold: bool | None = None,
    from_id: int | None = None,
    newest_first: bool = False,
) -> list[Task]:
    """Open tasks with a free slot that this person has never held, oldest first.

    ``gold`` keeps only gold tasks (True) or only real ones (False); ``from_id`` only tasks
    with an id from there on (or up to it, ``newest_first``). See gold.assign.
    """
    from tracklabel.gold.repository import is_gold_video

    live = (
        select(func.count(Lease.id))
        .where(Lease.task_id == Task.id, live_condition(now))
        .scalar_subquery()
    )
    mine = select(Lease.id).where(Lease.task_id == Task.id, Lease.user_id == user_id)
    stmt = select(Task).where(
        Task.campaign_id == campaign_id,
        Task.kind == "phase1",
        Task.status == "open",
        live < Task.slots,
        ~mine.exists(),
        Task.id.not_in(list(exclude)) if exclude else true(),
    )
    if gold is not None:
        is_gold = is_gold_video(Track.video_id)
        stmt = stmt.join(Track, Track.id == Task.track_id).where(is_gold if gold else ~is_gold)
    if from_id is not None:
        stmt = stmt.where(Task.id <= from_id if newest_first else Task.id >= from_id)
    order = Task.id.desc() if newest_first else Task.id
    return list(session.scalars(stmt.order_by(order).limit(limit)))


def lock_claimant(session: Session, user_id: int) -> None:
    """One claim at a time per person: two tabs asking for work at once get the same lease."""
    lock_row(session, "users", user_id)


def lock_track(session: Session, track_id: int) -> None:
    """Submissions of one track's segments go one at a time, so the last of them sees all the
    others and writes the consensus (see service.submit)."""
    lock_row(session, "tracks", track_id)


def lock_task(session: Session, task_id: int, *, skip_locked: bool = False) -> Task | None:
    """The task, held for slot checks: live leases are counted and added one at a time.
    With ``skip_locked``, None when another claim holds it right now (Postgres)."""
    if not lock_row(session, "tasks", task_id, skip_locked=skip_locked):
        return None
    return session.get(Task, task_id, populate_existing=True)


def get_lease(session: Session, lease_id: int) -> Lease | None:
    return session.get(Lease, lease_id)


# Built once (every answer save runs it): see auth.repository._LIVE_SESSION.
_LEASE_PARTS = (
    select(Lease, Task, Track, Query, Video, Campaign)
    .join(Task, Task.id == Lease.task_id)
    .join(Track, Track.id == Task.track_id)
    .join(Query, Query.id == Track.query_id)
    .join(Video, Video.id == Track.video_id)
    .join(Campaign, Campaign.id == Task.campaign_id)
    .where(Lease.id == bindparam("lease_id"))
)


def lease_parts(
    session: Session, lease_id: int
) -> tuple[Lease, Task, Track, Query, Video, Campaign] | None:
    """An assignment with everything it needs, in one round trip (every save does this)."""
    row = session.execute(_LEASE_PARTS, {"lease_id": lease_id}).first()
    return None if row is None else (row[0], row[1], row[2], row[3], row[4], row[5])


@dataclass(frozen=True)
class SaveTarget:
    """What an answer save needs of its assignment."""

    lease: Lease
    frames: list[int]
    slots: int
    width: int
    height: int
    lease_seconds: int


# The live session (auth.repository.LIVE_SESSION) and, outer-joined, the assignment: a save
# costs one query before its insert.
_SAVE_CONTEXT = (
    LIVE_SESSION.add_columns(
        Lease, Task.frames, Task.slots, Video.width, Video.height, Campaign.lease_seconds
    )
    .outerjoin(Lease, Lease.id == bindparam("lease_id"))
    .outerjoin(Task, Task.id == Lease.task_id)
    .outerjoin(Track, Track.id == Task.track_id)
    .outerjoin(Video, Video.id == Track.video_id)
    .outerjoin(Campaign, Campaign.id == Task.campaign_id)
)


def save_context(
    session: Session, session_id: str, now: dt.datetime, lease_id: int
) -> tuple[User, str, SaveTarget | None] | None:
    """The session's user and CSRF token, and the assignment a save goes to (None when it does
    not exist), in one round trip loading two entities; None when the session is not live."""
    row = session.execute(
        _SAVE_CONTEXT, {"sid": session_id, "now": now, "lease_id": lease_id}
    ).first()
    if row is None:
        return None
    user, csrf_token, lease = row[0], row[1], row[2]
    target = None if lease is None else SaveTarget(lease, *row[3:])
    return user, csrf_token, target


def _insert_ignoring_known_keys(dialect: str) -> ReturningInsert[Any]:
    # On the table, not the mapped class: the ORM's bulk-insert path cost more than the insert.
    table = cast(Table, Phase1Answer.__table__)
    if dialect == "postgresql":
        from sqlalchemy.dialects.postgresql import insert as pg_insert

        pg = pg_insert(table).on_conflict_do_nothing(index_elements=["idempotency_key"])
        return pg.returning(table.c.idempotency_key)
    from sqlalchemy.dialects.sqlite import insert as sqlite_insert

    lite = sqlite_insert(table).on_conflict_do_nothing(index_elements=["idempotency_key"])
    return lite.returning(table.c.idempotency_key)


_INSERTS: dict[str, ReturningInsert[Any]] = {}


def insert_answers(session: Session, rows: list[dict[str, object]]) -> set[str]:
    """Insert, skipping keys stored before: retries and races become no-ops, not errors.

    Returns the keys actually inserted now.
    """
    dialect = session.get_bind().dialect.name
    stmt = _INSERTS.get(dialect)
    if stmt is None:
        stmt = _INSERTS[dialect] = _insert_ignoring_known_keys(dialect)
    return {str(key) for key in session.execute(stmt, rows).scalars()}


def latest_answers(session: Session, lease_id: int) -> dict[int, Phase1Answer]:
    """The newest answer per frame of one assignment."""
    rows = session.scalars(
        select(Phase1Answer).where(Phase1Answer.lease_id == lease_id).order_by(Phase1Answer.id)
    )
    latest: dict[int, Phase1Answer] = {}
    for a in rows:
        latest[a.frame] = a
    return latest


def answer_by_key(session: Session, key: str) -> Phase1Answer | None:
    return session.scalar(select(Phase1Answer).where(Phase1Answer.idempotency_key == key))


def answers_by_keys(session: Session, keys: Sequence[str]) -> dict[str, Phase1Answer]:
    if not keys:
        return {}
    rows = session.scalars(select(Phase1Answer).where(Phase1Answer.idempotency_key.in_(list(keys))))
    return {a.idempotency_key: a for a in rows}


def track_tasks(session: Session, track_id: int, campaign_id: int) -> list[Task]:
    return list(
        session.scalars(
            select(Task)
            .where(Task.track_id == track_id, Task.campaign_id == campaign_id)
            .order_by(Task.segment_index)
        )
    )


def submitted_leases(session: Session, task_id: int) -> list[Lease]:
    return list(
        session.scalars(
            select(Lease)
            .where(Lease.task_id == task_id, Lease.submitted_at.is_not(None))
            .order_by(Lease.submitted_at, Lease.id)
        )
    )


def campaign_tasks(session: Session, campaign_id: int) -> list[tuple[Task, int]]:
    """(task, video id) of every task in the campaign."""
    rows = session.execute(
        select(Task, Track.video_id)
        .join(Track, Track.id == Task.track_id)
        .where(Task.campaign_id == campaign_id)
        .order_by(Task.id)
    )
    return [(t, int(v)) for t, v in rows]


def campaign_leases(session: Session, campaign_id: int) -> list[tuple[Lease, User]]:
    rows = session.execute(
        select(Lease, User)
        .join(Task, Task.id == Lease.task_id)
        .join(User, User.id == Lease.user_id)
        .where(Task.campaign_id == campaign_id)
        .order_by(Lease.id)
    )
    return [(lease, user) for lease, user in rows]


def phase1_revision(session: Session, track_id: int) -> TrackRevision | None:
    return session.scalar(
        select(TrackRevision)
        .where(TrackRevision.track_id == track_id, TrackRevision.phase == 1)
        .order_by(TrackRevision.id.desc())
        .limit(1)
    )


def campaign_answers_with_tracks(
    session: Session, campaign_id: int, track_id: int | None = None
) -> list[tuple[Phase1Answer, int]]:
    stmt = (
        select(Phase1Answer, Task.track_id)
        .join(Task, Task.id == Phase1Answer.task_id)
        .where(Task.campaign_id == campaign_id)
        .order_by(Phase1Answer.id)
    )
    if track_id is not None:
        stmt = stmt.where(Task.track_id == track_id)
    return [(a, int(t)) for a, t in session.execute(stmt)]


# ---- campaign entries (phase1.entries) --------------------------------------------------


def find_entry(
    session: Session, campaign_id: int, user_id: int, assignment_id: str | None
) -> CampaignEntry | None:
    cond = (
        CampaignEntry.assignment_id.is_(None)
        if assignment_id is None
        else CampaignEntry.assignment_id == assignment_id
    )
    return session.scalar(
        select(CampaignEntry)
        .where(CampaignEntry.campaign_id == campaign_id, CampaignEntry.user_id == user_id, cond)
        .order_by(CampaignEntry.id)
        .limit(1)
    )


def latest_entry(session: Session, campaign_id: int, user_id: int) -> CampaignEntry | None:
    """The entry the person came in by last (their current platform assignment)."""
    return session.scalar(
        select(CampaignEntry)
        .where(CampaignEntry.campaign_id == campaign_id, CampaignEntry.user_id == user_id)
        .order_by(CampaignEntry.last_entered_at.desc(), CampaignEntry.id.desc())
        .limit(1)
    )


def user_by_assignment(
    session: Session, platform: str, worker_id: str, assignment_id: str
) -> User | None:
    """Who entered with this platform assignment (or session) id before, in any campaign."""
    return session.scalar(
        select(User)
        .join(CampaignEntry, CampaignEntry.user_id == User.id)
        .where(
            CampaignEntry.platform == platform,
            CampaignEntry.worker_id == worker_id,
            CampaignEntry.assignment_id == assignment_id,
        )
        .order_by(CampaignEntry.id)
        .limit(1)
    )


def has_entries_or_leases(session: Session, user_id: int) -> bool:
    entry = select(CampaignEntry.id).where(CampaignEntry.user_id == user_id)
    lease = select(Lease.id).where(Lease.user_id == user_id)
    return bool(session.scalar(select(or_(entry.exists(), lease.exists()))))


def nth_newest_entry_from(
    session: Session, campaign_id: int, address: str, since: dt.datetime, n: int
) -> dt.datetime | None:
    """When the ``n``-th newest entry into the campaign from ``address`` since ``since`` was
    made; None when there are fewer."""
    return session.scalar(
        select(CampaignEntry.created_at)
        .where(
            CampaignEntry.campaign_id == campaign_id,
            CampaignEntry.address == address,
            CampaignEntry.created_at > since,
        )
        .order_by(CampaignEntry.created_at.desc())
        .offset(n - 1)
        .limit(1)
    )


def campaign_entries(session: Session, campaign_id: int) -> list[tuple[CampaignEntry, User]]:
    """Every entry into the campaign with its person, oldest first (the payment sheet)."""
    rows = session.execute(
        select(CampaignEntry, User)
        .join(User, User.id == CampaignEntry.user_id)
        .where(CampaignEntry.campaign_id == campaign_id)
        .order_by(CampaignEntry.id)
    )
    return [(entry, user) for entry, user in rows]
