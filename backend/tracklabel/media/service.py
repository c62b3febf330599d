"""Datasets, video ingest and frame lookup."""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.orm import Session

from tracklabel.auth.models import Role, User
from tracklabel.db import on_rollback
from tracklabel.errors import Conflict, Forbidden, NotFound
from tracklabel.media import repository, staging
from tracklabel.media.decode import Progress
from tracklabel.media.models import Dataset, Video
from tracklabel.media.staging import IngestOptions as IngestOptions
from tracklabel.media.staging import StoredFrames as StoredFrames
from tracklabel.media.staging import check_name as check_name
from tracklabel.media.staging import default_video_name
from tracklabel.media.storage import MediaStore

log = logging.getLogger(__name__)


@dataclass
class IngestResult:
    video: Video
    warnings: list[str]


def check_new_dataset_name(session: Session, name: str) -> str:
    """The name, stripped, if a new dataset may take it (importers check before decoding)."""
    name = check_name(name, "dataset")
    if repository.get_dataset_by_name(session, name) is not None:
        raise Conflict(f"a dataset named {name!r} already exists")
    return name


def create_dataset(session: Session, name: str) -> Dataset:
    name = check_new_dataset_name(session, name)
    dataset = Dataset(name=name)
    session.add(dataset)
    session.flush()
    log.info("media.dataset.created dataset_id=%s", dataset.id)
    return dataset


def get_or_create_dataset(session: Session, name: str) -> Dataset:
    existing = repository.get_dataset_by_name(session, name.strip())
    return existing if existing is not None else create_dataset(session, name)


def get_dataset(session: Session, dataset_id: int) -> Dataset:
    dataset = repository.get_dataset(session, dataset_id)
    if dataset is None:
        raise NotFound(f"dataset {dataset_id} does not exist")
    return dataset


def get_video(session: Session, video_id: int) -> Video:
    video = repository.get_video(session, video_id)
    if video is None:
        raise NotFound(f"video {video_id} does not exist")
    return video


def ingest(
    session: Session,
    store: MediaStore,
    dataset: Dataset,
    source: Path,
    options: IngestOptions,
    *,
    name: str | None = None,
    source_name: str | None = None,
    fps: float | None = None,
    progress: Progress | None = None,
) -> IngestResult:
    """Decode ``source`` into frames and add its video row; on any failure nothing remains."""
    video_name = check_name(name or default_video_name(source_name or source.name), "video")
    _check_video_name_free(session, dataset, video_name)
    frames = store_frames(
        session,
        store,
        source,
        options,
        name=video_name,
        source_name=source_name,
        fps=fps,
        progress=progress,
    )
    return add_video(session, dataset, frames)


def check_ingest_target(session: Session, dataset_name: str, video_name: str) -> Dataset | None:
    """The dataset called ``dataset_name`` when it exists and has no video called
    ``video_name``; None when it is new and may take that name (``add_into_named`` creates it).
    Importers check this before decoding."""
    video_name = check_name(video_name, "video")
    existing = repository.get_dataset_by_name(session, dataset_name.strip())
    if existing is None:
        check_new_dataset_name(session, dataset_name)
        return None
    _check_video_name_free(session, existing, video_name)
    return existing


def add_into_named(
    session: Session, store: MediaStore, dataset_name: str, frames: StoredFrames
) -> IngestResult:
    """Publish staged ``frames`` and add their video to the dataset called ``dataset_name``,
    created if new. Everything is written to the database only now, once the video is decoded
    (the CLI: on SQLite, nobody waits for its decoding)."""
    dataset = check_ingest_target(session, dataset_name, frames.name)
    publish(session, store, frames)
    return add_video(session, dataset or create_dataset(session, dataset_name), frames)


def _check_video_name_free(session: Session, dataset: Dataset, video_name: str) -> None:
    if repository.get_video_by_name(session, dataset.id, video_name) is not None:
        raise Conflict(f"dataset {dataset.name!r} already has a video named {video_name!r}")


def store_frames(
    session: Session,
    store: MediaStore,
    source: Path,
    options: IngestOptions,
    *,
    name: str | None = None,
    source_name: str | None = None,
    fps: float | None = None,
    progress: Progress | None = None,
) -> StoredFrames:
    """Decode ``source`` into the media store, writing nothing to the database (importers
    decode every video before their first write, so that on SQLite no writer waits for them).

    Files are written to a staging directory and published only once decoding succeeded; if
    ``session``'s transaction rolls back, the published frames are removed again.
    """
    frames = staging.stage(
        store, source, options, name=name, source_name=source_name, fps=fps, progress=progress
    )
    return publish(session, store, frames)


def publish(session: Session, store: MediaStore, frames: StoredFrames) -> StoredFrames:
    """Move staged frames to their video's place, to be removed again if ``session``'s
    transaction rolls back."""
    session.connection()  # a transaction to roll back, so that the callback below runs
    store.publish(frames.key, store.staging_dir(frames.key))
    on_rollback(session, lambda: store.remove_video(frames.key))
    return frames


def add_video(session: Session, dataset: Dataset, frames: StoredFrames) -> IngestResult:
    """The row of a video whose frames ``store_frames`` stored."""
    decoded = frames.decoded
    video = Video(
        dataset_id=dataset.id,
        name=frames.name,
        source_kind=decoded.source_kind,
        source_name=frames.source_name[:255],
        width=decoded.width,
        height=decoded.height,
        fps=decoded.fps,
        num_frames=decoded.num_frames,
        header_frames=decoded.header_frames,
        sha256=decoded.sha256,
        storage_key=frames.key,
        frame_format=decoded.frame_format,
    )
    session.add(video)
    session.flush()
    for warning in decoded.warnings:
        log.warning("media.ingest.warning video_id=%s %s", video.id, warning)
    log.info(
        "media.video.ingested video_id=%s frames=%s size=%sx%s",
        video.id,
        video.num_frames,
        video.width,
        video.height,
    )
    return IngestResult(video, decoded.warnings)


def frame_path(store: MediaStore, video: Video, t: int) -> Path:
    if not 0 <= t < video.num_frames:
        raise NotFound(
            f"frame {t} is out of range: video {video.id} has frames 0 to {video.num_frames - 1}",
            code="frame_out_of_range",
        )
    return store.frame_path(video.storage_key, t, video.frame_format)


def thumbnail_path(store: MediaStore, video: Video) -> Path:
    path = store.thumbnail_path(video.storage_key)
    return path if path.exists() else store.frame_path(video.storage_key, 0, video.frame_format)


def ensure_can_view(
    session: Session, user: User, video: Video, *, leased: bool | None = None
) -> None:
    """Staff see every video; a crowd worker only the videos of their own tasks (``leased``:
    whether they held a lease on one, when the caller looked it up already)."""
    if user.role in (Role.admin, Role.refiner):
        return
    if leased is None:
        leased = repository.worker_has_video(session, user.id, video.id)
    if not leased:
        raise Forbidden("this video is not part of your tasks")
