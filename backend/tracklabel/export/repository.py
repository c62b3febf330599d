"""Queries of the export domain: what a dataset's tracks are and which revisions they have."""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

from sqlalchemy import select
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.export.policy import RevisionInfo
from tracklabel.media.models import ObjectFrameStat, Video, VideoObject
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.provenance import CONFIRMED_KEY, UNCONFIRMED_KEY


@dataclass(frozen=True)
class TrackRow:
    track_id: int
    accepted_revision_id: int | None
    query_id: int
    kind: str
    frame: int
    x: float
    y: float
    object_label: int | None


def list_tracks(session: Session, video_id: int) -> list[TrackRow]:
    """The video's tracks with their query and object label, in query creation order."""
    rows = session.execute(
        select(
            Track.id,
            Track.accepted_revision_id,
            Query.id,
            Query.kind,
            Query.frame,
            Query.x,
            Query.y,
            VideoObject.label,
        )
        .join(Query, Query.id == Track.query_id)
        .outerjoin(VideoObject, VideoObject.id == Query.object_id)
        .where(Track.video_id == video_id)
        .order_by(Query.id)
    )
    return [TrackRow(*row) for row in rows]


def _tuple_of_str(value: object) -> tuple[str, ...]:
    return tuple(v for v in value if isinstance(v, str)) if isinstance(value, list) else ()


def _frames(value: object) -> tuple[int, ...] | None:
    if not isinstance(value, list):
        return None
    return tuple(int(v) for v in value if isinstance(v, int) and not isinstance(v, bool))


def list_revision_infos(session: Session, video_id: int) -> list[RevisionInfo]:
    """Every revision of the video's tracks, without the points."""
    rows = session.execute(
        select(
            TrackRevision.id,
            TrackRevision.track_id,
            TrackRevision.phase,
            TrackRevision.created_at,
            TrackRevision.parent_id,
            TrackRevision.author_id,
            TrackRevision.meta,
        )
        .join(Track, Track.id == TrackRevision.track_id)
        .where(Track.video_id == video_id)
    )
    out = []
    for rid, tid, phase, created, parent, author, meta in rows:
        meta = meta if isinstance(meta, dict) else {}
        out.append(
            RevisionInfo(
                id=rid,
                track_id=tid,
                phase=phase,
                created_at=created,
                parent_id=parent,
                author_id=author,
                recorded_annotators=_tuple_of_str(meta.get("annotators")),
                machine_frames=_frames(meta.get(UNCONFIRMED_KEY)),
                confirmed_frames=_frames(meta.get(CONFIRMED_KEY)),
            )
        )
    return out


def revision_points(
    session: Session, revision_ids: Collection[int]
) -> dict[int, tuple[int, bytes]]:
    """revision id → (num_frames, points blob)."""
    if not revision_ids:
        return {}
    rows = session.execute(
        select(TrackRevision.id, TrackRevision.num_frames, TrackRevision.points).where(
            TrackRevision.id.in_(list(revision_ids))
        )
    )
    return {rid: (n, bytes(points)) for rid, n, points in rows}


def user_names(session: Session, user_ids: Collection[int]) -> dict[int, str]:
    """The name an export shows: the username of staff, the display name of crowd workers."""
    if not user_ids:
        return {}
    rows = session.execute(
        select(User.id, User.username, User.display_name).where(User.id.in_(list(user_ids)))
    )
    return {uid: username or display for uid, username, display in rows}


def list_videos(session: Session, dataset_id: int) -> list[Video]:
    """The dataset's videos, gold videos left out: their tracks (and the consensus revisions
    workers made of them) are quality control, never part of an export or its statistics."""
    from tracklabel.gold.repository import is_gold_video

    stmt = select(Video).where(Video.dataset_id == dataset_id, ~is_gold_video(Video.id))
    return list(session.scalars(stmt.order_by(Video.name)))


def object_boxes(
    session: Session, object_ids: Collection[int]
) -> dict[tuple[int, int], list[float]]:
    """(object id, frame) → the object's mask box (x0, y0, x1, y1), as queries keep it."""
    if not object_ids:
        return {}
    rows = session.execute(
        select(
            ObjectFrameStat.object_id,
            ObjectFrameStat.frame,
            ObjectFrameStat.x0,
            ObjectFrameStat.y0,
            ObjectFrameStat.x1,
            ObjectFrameStat.y1,
        ).where(ObjectFrameStat.object_id.in_(list(object_ids)))
    )
    return {
        (oid, f): [float(x0), float(y0), float(x1), float(y1)] for oid, f, x0, y0, x1, y1 in rows
    }
