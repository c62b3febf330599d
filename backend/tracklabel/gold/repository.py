"""Queries for gold videos and their ground truth (admin services only)."""

from __future__ import annotations

from collections.abc import Collection

from sqlalchemy import ColumnElement, func, select
from sqlalchemy.orm import InstrumentedAttribute, Session

from tracklabel.auth.models import User
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media.models import Dataset, Video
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
        .where(GoldVideo.campaign_id.is_(None))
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


def campaign_has_gold(session: Session, campaign_id: int) -> bool:
    stmt = select(GoldVideo.video_id).where(GoldVideo.campaign_id == campaign_id).limit(1)
    return session.scalar(stmt) is not None


def scope_tracks(
    session: Session, *, campaign_id: int | None = None, dataset_id: int | None = None
) -> list[tuple[GoldTrack, Query, GoldVideo, Video]]:
    """Ground truth of the gold tracks annotators worked on: the campaign copies of one
    campaign, or of every campaign that used a gold video of one dataset (with the copy)."""
    stmt = (
        select(GoldTrack, Query, GoldVideo, Video)
        .join(Track, Track.id == GoldTrack.track_id)
        .join(Query, Query.id == Track.query_id)
        .join(GoldVideo, GoldVideo.video_id == GoldTrack.video_id)
        .join(Video, Video.id == GoldVideo.video_id)
        .where(GoldVideo.campaign_id.is_not(None))
        .order_by(GoldTrack.track_id)
    )
    if campaign_id is not None:
        stmt = stmt.where(GoldVideo.campaign_id == campaign_id)
    if dataset_id is not None:
        stmt = stmt.where(Video.dataset_id == dataset_id)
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
