"""Renaming and deleting datasets and videos, with their frames on disk.

Rows and files go together: the rows are deleted in the request's transaction and the frame
directories only once it has committed (``db.on_commit``), so a failed or refused deletion
leaves every frame in place, and a committed one leaves no orphan files behind (unless the
process dies between the commit and the removal: then files remain, never missing frames).
"""

from __future__ import annotations

import logging
from collections.abc import Sequence

from sqlalchemy import delete
from sqlalchemy.orm import Session

from tracklabel.db import on_commit, utcnow
from tracklabel.errors import Conflict
from tracklabel.media import repository
from tracklabel.media.models import Dataset, Video
from tracklabel.media.service import check_name
from tracklabel.media.storage import MediaStore
from tracklabel.tasks import repository as tasks_repository

log = logging.getLogger(__name__)


def refuse_while_active(work: list[tasks_repository.ActiveWork], what: str) -> None:
    """The 409 for deleting something people are working on right now (unless forced)."""
    if not work:
        return
    total = sum(w.leases for w in work)
    who = "; ".join(f"{w.owner}: {w.leases}" for w in work)
    detail = "" if len(work) == 1 and work[0].owner == what else f" ({who})"
    raise Conflict(
        f"{total} {'person is' if total == 1 else 'people are'} working on {what} right now"
        f"{detail}. Wait until they are done, pause or close the campaign first, or delete "
        "anyway (force), which ends their work",
        code="active_leases",
    )


def rename_dataset(session: Session, dataset: Dataset, name: str) -> Dataset:
    name = check_name(name, "dataset")
    other = repository.get_dataset_by_name(session, name)
    if other is not None and other.id != dataset.id:
        raise Conflict(f"a dataset named {name!r} already exists")
    dataset.name = name
    session.flush()
    return dataset


def rename_video(session: Session, video: Video, name: str) -> Video:
    name = check_name(name, "video")
    other = repository.get_video_by_name(session, video.dataset_id, name)
    if other is not None and other.id != video.id:
        raise Conflict(f"this dataset already has a video named {name!r}")
    video.name = name
    session.flush()
    return video


def delete_videos(
    session: Session, store: MediaStore, videos: Sequence[Video], *, force: bool, what: str
) -> int:
    """Delete the videos with everything that hangs off them (objects, queries, tracks and
    their revisions, tasks, leases, answers), and their frames once committed. Refused while
    somebody holds a live lease on one of their tracks, unless ``force``."""
    if not videos:
        return 0
    ids = [v.id for v in videos]
    if not force:
        work = tasks_repository.active_leases(session, utcnow(), video_ids=ids)
        refuse_while_active(work, what)
    keys = [v.storage_key for v in videos]
    session.execute(delete(Video).where(Video.id.in_(ids)))
    session.flush()

    def remove_files() -> None:
        for key in keys:
            store.remove_video(key)

    on_commit(session, remove_files)
    log.info("media.videos.deleted video_ids=%s force=%s", ids, force)
    return len(ids)


def delete_video(session: Session, store: MediaStore, video: Video, *, force: bool) -> None:
    delete_videos(session, store, [video], force=force, what=f"video {video.name!r}")


def delete_dataset(session: Session, store: MediaStore, dataset: Dataset, *, force: bool) -> int:
    """Delete the dataset and all its videos; returns how many videos went."""
    videos = repository.list_videos(session, dataset.id)
    n = delete_videos(session, store, videos, force=force, what=f"dataset {dataset.name!r}")
    session.execute(delete(Dataset).where(Dataset.id == dataset.id))
    session.flush()
    log.info("media.dataset.deleted dataset_id=%s videos=%s", dataset.id, n)
    return n
