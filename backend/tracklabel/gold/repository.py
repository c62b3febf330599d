"""Queries for gold videos and their ground truth (admin services only)."""

from __future__ import annotations

from collections.abc import Collection

from sqlalchemy import ColumnElement, func, or_, select
from sqlalchemy.orm import InstrumentedAttribute, Session, aliased

from tracklabel.auth.models import User
from tracklabel.gold.models import GoldTrack, GoldVideo, Screening
from tracklabel.media.models import Dataset, Video
from tracklabel.refine.models import RefineQueue
from tracklabel.tasks.models import Lease, Phase1Answer, Task
from tracklabel.tracks.models import Query, Track, TrackRevision


def is_gold_video(video_id: InstrumentedAttribute[int]) -> ColumnElement[bool]:
    """A condition: ``video_id`` is a gold video (for other domains' queries)."""
    return select(GoldVideo.video_id).where(GoldVideo.video_id == video_id).exists()


def get_gold_video(session: Session, video_id: int) -> GoldVideo | None:
    return session.get(GoldVideo, video_id)


def gold_videos_by_id(session: Session, video_ids: Collection[int]) -> dict[int, GoldVideo]:
    if not video_ids:
        return {}
    rows = session.scalars(select(GoldVideo).where(GoldVideo.video_id.in_(list(video_ids))))
    return {g.video_id: g for g in rows}


def imported_gold_videos(session: Session) -> list[tuple[GoldVideo, Video, Dataset, int]]:
    """Imported gold videos (not the campaign copies) with their dataset and track count."""
    counts = (
        select(GoldTrack.video_id, func.count(GoldTrack.track_id).label("n"))
        .group_by(GoldTrack.video_id)
        .subquery()
    )
    rows = session.execute(
        select(GoldVideo, Video, Dataset, func.coalesce(counts.c.n, 0))
        .join(Video, Video.id == GoldVideo.video_id)
        .join(Dataset, Dataset.id == Video.dataset_id)
        .outerjoin(counts, counts.c.video_id == GoldVideo.video_id)
        .where(GoldVideo.campaign_id.is_(None), GoldVideo.queue_id.is_(None))
        .order_by(Dataset.name, Video.name)
    )
    return [(g, v, d, int(n)) for g, v, d, n in rows]


def dataset_video_kinds(session: Session, dataset_id: int) -> tuple[int, int]:
    """(videos, of which gold) in a dataset."""
    row = session.execute(
        select(func.count(Video.id), func.count(GoldVideo.video_id))
        .select_from(Video)
        .outerjoin(GoldVideo, GoldVideo.video_id == Video.id)
        .where(Video.dataset_id == dataset_id)
    ).one()
    return int(row[0]), int(row[1])


def gold_tracks_of_video(session: Session, video_id: int) -> list[tuple[GoldTrack, Track, Query]]:
    rows = session.execute(
        select(GoldTrack, Track, Query)
        .join(Track, Track.id == GoldTrack.track_id)
        .join(Query, Query.id == Track.query_id)
        .where(GoldTrack.video_id == video_id)
        .order_by(Track.id)
    )
    return [(g, t, q) for g, t, q in rows]


def gold_tracks(session: Session, track_ids: Collection[int]) -> dict[int, GoldTrack]:
    if not track_ids:
        return {}
    rows = session.scalars(select(GoldTrack).where(GoldTrack.track_id.in_(list(track_ids))))
    return {g.track_id: g for g in rows}


def campaign_copies(session: Session, campaign_id: int) -> list[GoldVideo]:
    return list(
        session.scalars(
            select(GoldVideo)
            .where(GoldVideo.campaign_id == campaign_id)
            .order_by(GoldVideo.video_id)
        )
    )


def queue_copies(session: Session, queue_id: int) -> list[GoldVideo]:
    return list(
        session.scalars(
            select(GoldVideo).where(GoldVideo.queue_id == queue_id).order_by(GoldVideo.video_id)
        )
    )


def queue_has_gold(session: Session, queue_id: int) -> bool:
    stmt = select(GoldVideo.video_id).where(GoldVideo.queue_id == queue_id).limit(1)
    return session.scalar(stmt) is not None


def unplaced_queue_copies(session: Session, queue_id: int) -> list[tuple[GoldVideo, Video]]:
    """The queue's gold copies none of whose tracks has a task yet (placed at the next
    enqueue, between the real work: gold.refine)."""
    placed = (
        select(Task.id)
        .join(Track, Track.id == Task.track_id)
        .where(Track.video_id == GoldVideo.video_id, Task.queue_id == queue_id)
    )
    rows = session.execute(
        select(GoldVideo, Video)
        .join(Video, Video.id == GoldVideo.video_id)
        .where(GoldVideo.queue_id == queue_id, ~placed.exists())
        .order_by(GoldVideo.video_id)
    )
    return [(g, v) for g, v in rows]


def campaign_consensus(session: Session, original_id: int) -> dict[int, TrackRevision]:
    """The newest phase-1 consensus a campaign's crowd made of each track of the gold video
    ``original_id`` (on any campaign copy), by the track's row in the imported file."""
    rows = session.execute(
        select(GoldTrack.source_row, TrackRevision)
        .join(TrackRevision, TrackRevision.track_id == GoldTrack.track_id)
        .join(GoldVideo, GoldVideo.video_id == GoldTrack.video_id)
        .where(
            GoldVideo.source_video_id == original_id,
            GoldVideo.campaign_id.is_not(None),
            TrackRevision.phase == 1,
        )
        .order_by(TrackRevision.id)
    )
    out: dict[int, TrackRevision] = {}
    for row, revision in rows:
        if (revision.meta or {}).get("source") == "phase1-consensus":
            out[int(row)] = revision
    return out


def video_name_taken(session: Session, dataset_id: int, name: str) -> bool:
    stmt = select(Video.id).where(Video.dataset_id == dataset_id, Video.name == name).limit(1)
    return session.scalar(stmt) is not None


def get_screening(session: Session, screening_id: int) -> Screening | None:
    return session.get(Screening, screening_id)


def screening_of_queue(session: Session, queue_id: int) -> Screening | None:
    return session.scalar(select(Screening).where(Screening.queue_id == queue_id))


def screening_queue_ids(session: Session) -> dict[int, int]:
    """Screening queue id → its candidate's user id."""
    rows = session.execute(select(Screening.queue_id, Screening.candidate_id))
    return {int(q): int(u) for q, u in rows}


def screenings(session: Session) -> list[tuple[Screening, User, RefineQueue]]:
    rows = session.execute(
        select(Screening, User, RefineQueue)
        .join(User, User.id == Screening.candidate_id)
        .join(RefineQueue, RefineQueue.id == Screening.queue_id)
        .order_by(Screening.id.desc())
    )
    return [(s, u, q) for s, u, q in rows]


def screenings_of(session: Session, candidate_id: int) -> list[Screening]:
    return list(
        session.scalars(
            select(Screening).where(Screening.candidate_id == candidate_id).order_by(Screening.id)
        )
    )


def has_refined_outside_screening(session: Session, user_id: int) -> bool:
    """Whether this person ever held a lease in a refinement queue that is no screening."""
    screening = select(Screening.queue_id)
    stmt = (
        select(Lease.id)
        .join(Task, Task.id == Lease.task_id)
        .where(
            Lease.user_id == user_id,
            Task.queue_id.is_not(None),
            Task.queue_id.not_in(screening),
        )
        .limit(1)
    )
    return session.scalar(stmt) is not None


def campaign_has_gold(session: Session, campaign_id: int) -> bool:
    stmt = select(GoldVideo.video_id).where(GoldVideo.campaign_id == campaign_id).limit(1)
    return session.scalar(stmt) is not None


def scope_tracks(
    session: Session,
    *,
    campaign_id: int | None = None,
    dataset_id: int | None = None,
    queue_id: int | None = None,
) -> list[tuple[GoldTrack, Query, GoldVideo, Video]]:
    """Ground truth of the gold tracks annotators worked on: the copies of one campaign, of one
    refinement queue, or of every campaign and queue that used a gold video of one dataset
    (with the copy)."""
    stmt = (
        select(GoldTrack, Query, GoldVideo, Video)
        .join(Track, Track.id == GoldTrack.track_id)
        .join(Query, Query.id == Track.query_id)
        .join(GoldVideo, GoldVideo.video_id == GoldTrack.video_id)
        .join(Video, Video.id == GoldVideo.video_id)
        .where(or_(GoldVideo.campaign_id.is_not(None), GoldVideo.queue_id.is_not(None)))
        .order_by(GoldTrack.track_id)
    )
    if campaign_id is not None:
        stmt = stmt.where(GoldVideo.campaign_id == campaign_id)
    if queue_id is not None:
        stmt = stmt.where(GoldVideo.queue_id == queue_id)
    if dataset_id is not None:
        # A queue's copies live in a dataset of their own: their original's dataset counts.
        original = aliased(Video)
        of_dataset = select(original.id).where(original.dataset_id == dataset_id)
        stmt = stmt.where(
            or_(Video.dataset_id == dataset_id, GoldVideo.source_video_id.in_(of_dataset))
        )
    return [(g, q, gv, v) for g, q, gv, v in session.execute(stmt)]


def submitted_phase1_answers(
    session: Session, track_ids: Collection[int]
) -> list[tuple[int, int, int, list[int], dict[int, Phase1Answer]]]:
    """Per submitted phase-1 lease on these tracks: (lease id, user id, track id, the frames
    asked, the newest answer per frame)."""
    if not track_ids:
        return []
    rows = session.execute(
        select(Phase1Answer, Lease.user_id, Task.track_id, Task.frames)
        .join(Lease, Lease.id == Phase1Answer.lease_id)
        .join(Task, Task.id == Lease.task_id)
        .where(
            Task.track_id.in_(list(track_ids)),
            Task.kind == "phase1",
            Lease.submitted_at.is_not(None),
        )
        .order_by(Phase1Answer.id)
    )
    leases: dict[int, tuple[int, int, int, list[int], dict[int, Phase1Answer]]] = {}
    for answer, user_id, track_id, frames in rows:
        entry = leases.setdefault(
            answer.lease_id, (answer.lease_id, int(user_id), int(track_id), list(frames), {})
        )
        entry[4][answer.frame] = answer
    return list(leases.values())


def revisions_of(
    session: Session, track_ids: Collection[int], phases: Collection[int]
) -> list[TrackRevision]:
    """Revisions of these phases on these tracks, oldest first."""
    if not track_ids:
        return []
    return list(
        session.scalars(
            select(TrackRevision)
            .where(TrackRevision.track_id.in_(list(track_ids)), TrackRevision.phase.in_(phases))
            .order_by(TrackRevision.id)
        )
    )


def user_names(session: Session, user_ids: Collection[int]) -> dict[int, str]:
    if not user_ids:
        return {}
    rows = session.execute(
        select(User.id, User.username, User.display_name).where(User.id.in_(list(user_ids)))
    )
    return {int(i): (u or d) for i, u, d in rows}


def video_names(session: Session, video_ids: Collection[int]) -> dict[int, str]:
    if not video_ids:
        return {}
    rows = session.execute(select(Video.id, Video.name).where(Video.id.in_(list(video_ids))))
    return {int(i): n for i, n in rows}
