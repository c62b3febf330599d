"""Queries for tracks and their revisions."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.tracks.models import Query, Track, TrackRevision


def get_track(session: Session, track_id: int) -> Track | None:
    return session.get(Track, track_id)


def video_tracks(session: Session, video_id: int) -> list[tuple[Track, Query]]:
    rows = session.execute(
        select(Track, Query)
        .join(Query, Query.id == Track.query_id)
        .where(Track.video_id == video_id)
        .order_by(Query.frame, Query.id)
    )
    return [(t, q) for t, q in rows]


def revisions(session: Session, track_id: int) -> list[tuple[TrackRevision, User | None]]:
    rows = session.execute(
        select(TrackRevision, User)
        .outerjoin(User, User.id == TrackRevision.author_id)
        .where(TrackRevision.track_id == track_id)
        .order_by(TrackRevision.id)
    )
    return [(r, u) for r, u in rows]
