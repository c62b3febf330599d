"""Queries for datasets and videos."""

from __future__ import annotations

import datetime as dt
import functools
from typing import Any

from sqlalchemy import bindparam, exists, func, select
from sqlalchemy.orm import Session

from tracklabel.auth.models import User
from tracklabel.media.models import Dataset, Video


def get_dataset(session: Session, dataset_id: int) -> Dataset | None:
    return session.get(Dataset, dataset_id)


def get_dataset_by_name(session: Session, name: str) -> Dataset | None:
    return session.scalar(select(Dataset).where(Dataset.name == name))


def list_datasets_with_counts(session: Session) -> list[tuple[Dataset, int]]:
    counts = (
        select(Video.dataset_id, func.count(Video.id).label("n"))
        .group_by(Video.dataset_id)
        .subquery()
    )
    rows = session.execute(
        select(Dataset, func.coalesce(counts.c.n, 0))
        .outerjoin(counts, counts.c.dataset_id == Dataset.id)
        .order_by(Dataset.name)
    )
    return [(d, int(n)) for d, n in rows]


def count_videos(session: Session, dataset_id: int) -> int:
    return int(
        session.scalar(select(func.count(Video.id)).where(Video.dataset_id == dataset_id)) or 0
    )


def get_video(session: Session, video_id: int) -> Video | None:
    return session.get(Video, video_id)


def get_video_by_name(session: Session, dataset_id: int, name: str) -> Video | None:
    return session.scalar(select(Video).where(Video.dataset_id == dataset_id, Video.name == name))


def list_videos(session: Session, dataset_id: int) -> list[Video]:
    return list(
        session.scalars(select(Video).where(Video.dataset_id == dataset_id).order_by(Video.name))
    )


def worker_has_video(session: Session, user_id: int, video_id: int) -> bool:
    """Whether the worker holds (or held) a lease on a task of this video."""
    from tracklabel.tasks.models import Lease, Task
    from tracklabel.tracks.models import Track

    stmt = (
        select(Lease.id)
        .join(Task, Task.id == Lease.task_id)
        .join(Track, Track.id == Task.track_id)
        .where(Lease.user_id == user_id, Track.video_id == video_id)
        .limit(1)
    )
    return session.scalar(stmt) is not None


@functools.cache
def _frame_context() -> Any:
    # Built once (every frame request runs it), on first use: the task models import this
    # module's neighbours.
    from tracklabel.auth.repository import LIVE_SESSION
    from tracklabel.tasks.models import Lease, Task
    from tracklabel.tracks.models import Track

    leased = exists(
        select(Lease.id)
        .join(Task, Task.id == Lease.task_id)
        .join(Track, Track.id == Task.track_id)
        .where(Lease.user_id == User.id, Track.video_id == bindparam("video_id"))
    )
    return LIVE_SESSION.add_columns(Video, leased.label("leased")).outerjoin(
        Video, Video.id == bindparam("video_id")
    )


def frame_context(
    session: Session, session_id: str, now: dt.datetime, video_id: int
) -> tuple[User, str, tuple[Video, bool] | None] | None:
    """For a frame request, in one round trip: the session's user and CSRF token (see
    auth.repository.LIVE_SESSION), and the video with whether the user ever held a lease on
    it (None when there is no such video). None when the session is not live."""
    row = session.execute(
        _frame_context(), {"sid": session_id, "now": now, "video_id": video_id}
    ).first()
    if row is None:
        return None
    video = row[2]
    return row[0], row[1], None if video is None else (video, bool(row[3]))
