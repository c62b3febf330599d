"""Reading tracks and their revision history (admins only: revisions hold others' labels, and
what a gold track's revisions say would tell a refiner it is gold)."""

from __future__ import annotations

import datetime as dt
from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel

from tracklabel.api.deps import AdminUser, SessionDep
from tracklabel.api.params import Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.errors import NotFound
from tracklabel.media import service as media_service
from tracklabel.tracks import repository
from tracklabel.tracks.points import decode_points

router = APIRouter(tags=["tracks"], route_class=TransactionalRoute)


class TrackOut(BaseModel):
    id: int
    video_id: int
    query_id: int
    kind: str
    frame: int
    x: float
    y: float
    status: str
    head_revision_id: int | None
    accepted_revision_id: int | None


class RevisionOut(BaseModel):
    id: int
    track_id: int
    phase: int
    author: str | None
    parent_id: int | None
    created_at: dt.datetime
    points: list[tuple[float, float, bool]]
    meta: dict[str, Any]


@router.get("/api/videos/{video_id}/tracks")
def list_tracks(video_id: Id, _admin: AdminUser, session: SessionDep) -> list[TrackOut]:
    media_service.get_video(session, video_id)
    return [
        TrackOut(
            id=t.id,
            video_id=t.video_id,
            query_id=q.id,
            kind=q.kind,
            frame=q.frame,
            x=q.x,
            y=q.y,
            status=t.status,
            head_revision_id=t.head_revision_id,
            accepted_revision_id=t.accepted_revision_id,
        )
        for t, q in repository.video_tracks(session, video_id)
    ]


@router.get("/api/tracks/{track_id}/revisions")
def list_revisions(track_id: Id, _admin: AdminUser, session: SessionDep) -> list[RevisionOut]:
    """Every revision of the track, oldest first, with its points (x, y, visible) per frame."""
    if repository.get_track(session, track_id) is None:
        raise NotFound(f"track {track_id} does not exist")
    out = []
    for rev, author in repository.revisions(session, track_id):
        pts = decode_points(rev.points, rev.num_frames)
        out.append(
            RevisionOut(
                id=rev.id,
                track_id=rev.track_id,
                phase=rev.phase,
                author=(author.username or author.display_name) if author else None,
                parent_id=rev.parent_id,
                created_at=rev.created_at,
                points=[(float(x), float(y), bool(v > 0.5)) for x, y, v in pts],
                meta=rev.meta,
            )
        )
    return out
