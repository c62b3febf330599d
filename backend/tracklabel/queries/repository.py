"""Queries (the SQL kind) for objects, query points and sampling runs."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy import ColumnElement, delete, exists, or_, select
from sqlalchemy.orm import Session

from tracklabel.media.models import ObjectFrameStat, VideoObject
from tracklabel.tasks.models import Task
from tracklabel.tracks.models import Query, Track, TrackRevision


def list_objects(session: Session, video_id: int) -> list[VideoObject]:
    return list(
        session.scalars(
            select(VideoObject).where(VideoObject.video_id == video_id).order_by(VideoObject.label)
        )
    )


def objects_by_label(session: Session, video_id: int) -> dict[int, VideoObject]:
    return {o.label: o for o in list_objects(session, video_id)}


def delete_frame_stats(session: Session, object_ids: Sequence[int]) -> None:
    if object_ids:
        session.execute(delete(ObjectFrameStat).where(ObjectFrameStat.object_id.in_(object_ids)))


def frames_with_objects(session: Session, video_id: int) -> list[int]:
    """The frames where the video's current masks show at least one object, ascending."""
    rows = session.scalars(
        select(ObjectFrameStat.frame)
        .join(VideoObject, VideoObject.id == ObjectFrameStat.object_id)
        .where(VideoObject.video_id == video_id)
        .distinct()
        .order_by(ObjectFrameStat.frame)
    )
    return list(rows)


def frame_stat(session: Session, object_id: int, frame: int) -> ObjectFrameStat | None:
    return session.scalar(
        select(ObjectFrameStat).where(
            ObjectFrameStat.object_id == object_id, ObjectFrameStat.frame == frame
        )
    )


def object_frame_stats(session: Session, object_id: int) -> list[ObjectFrameStat]:
    return list(
        session.scalars(
            select(ObjectFrameStat)
            .where(ObjectFrameStat.object_id == object_id)
            .order_by(ObjectFrameStat.frame)
        )
    )


def video_boxes(session: Session, video_id: int) -> list[tuple[int, int, int, int, int, int]]:
    """Every object's box in every frame of a video, as (frame, label, x0, y0, x1, y1) with x1,
    y1 end-exclusive, ordered by frame then label (what the statistics' BOR needs)."""
    rows = session.execute(
        select(
            ObjectFrameStat.frame,
            VideoObject.label,
            ObjectFrameStat.x0,
            ObjectFrameStat.y0,
            ObjectFrameStat.x1,
            ObjectFrameStat.y1,
        )
        .join(VideoObject, VideoObject.id == ObjectFrameStat.object_id)
        .where(VideoObject.video_id == video_id)
        .order_by(ObjectFrameStat.frame, VideoObject.label)
    )
    return [(f, label, x0, y0, x1, y1) for f, label, x0, y0, x1, y1 in rows]


def _labelled() -> ColumnElement[bool]:
    """A query is labelled once its track has any revision or any task (Track is joined)."""
    return or_(
        exists().where(TrackRevision.track_id == Track.id),
        exists().where(Task.track_id == Track.id),
    )


def list_queries_with_state(session: Session, video_id: int) -> list[tuple[Query, int, bool]]:
    """(query, track id, labelled) for every query of the video, by frame then id."""
    rows = session.execute(
        select(Query, Track.id, _labelled())
        .join(Track, Track.query_id == Query.id)
        .where(Query.video_id == video_id)
        .order_by(Query.frame, Query.id)
    )
    return [(q, int(tid), bool(lab)) for q, tid, lab in rows]


def get_query(session: Session, query_id: int) -> Query | None:
    return session.get(Query, query_id)


def query_state(session: Session, query_id: int) -> tuple[int, bool]:
    row = session.execute(select(Track.id, _labelled()).where(Track.query_id == query_id)).one()
    return int(row[0]), bool(row[1])


def replaceable_queries(session: Session, video_id: int) -> list[Query]:
    """Algorithmic queries that nobody has labelled: a new sampling run may replace them."""
    return list(
        session.scalars(
            select(Query)
            .join(Track, Track.query_id == Query.id)
            .where(Query.video_id == video_id, Query.origin == "algorithmic", ~_labelled())
        )
    )


def delete_queries(session: Session, query_ids: Sequence[int]) -> None:
    if query_ids:
        session.execute(delete(Track).where(Track.query_id.in_(query_ids)))
        session.execute(delete(Query).where(Query.id.in_(query_ids)))
