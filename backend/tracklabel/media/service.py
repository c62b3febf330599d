"""Datasets, video ingest and frame lookup."""

from __future__ import annotations

import logging
import re
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sqlalchemy.orm import Session

from tracklabel.auth.models import Role, User
from tracklabel.db import on_rollback
from tracklabel.errors import Conflict, Forbidden, InvalidInput, NotFound, PayloadTooLarge
from tracklabel.media import repository
from tracklabel.media.decode import (
    Decoded,
    DecodeError,
    FrameOptions,
    Progress,
    decode_any,
)
from tracklabel.media.images import DEFAULT_MAX_FRAME_PIXELS, DEFAULT_MAX_FRAMES
from tracklabel.media.models import Dataset, Video
from tracklabel.media.storage import MediaStore

if TYPE_CHECKING:
    from tracklabel.settings import Settings

log = logging.getLogger(__name__)

NAME_RE = re.compile(r"^[^\x00-\x1f/\\]{1,128}$")


@dataclass(frozen=True)
class IngestOptions:
    jpeg_quality: int
    max_bytes: int
    max_frame_pixels: int = DEFAULT_MAX_FRAME_PIXELS
    max_frames: int = DEFAULT_MAX_FRAMES
    frame_format: str = "jpeg"  # of frames Tracklabel encodes (see decode.FrameOptions)

    @classmethod
    def from_settings(cls, settings: Settings) -> IngestOptions:
        return cls(
            settings.jpeg_quality,
            settings.max_upload_bytes,
            settings.max_frame_pixels,
            settings.max_frames,
            settings.frame_format,
        )

    @property
    def frames(self) -> FrameOptions:
        return FrameOptions(
            self.jpeg_quality, self.max_frame_pixels, self.max_frames, self.frame_format
        )


@dataclass
class IngestResult:
    video: Video
    warnings: list[str]


def check_name(name: str, what: str) -> str:
    name = name.strip()
    if not NAME_RE.match(name):
        raise InvalidInput(f"{what} {name!r} is not a valid name (1–128 characters, no slashes)")
    return name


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


def _source_size(source: Path) -> int:
    if source.is_dir():
        return sum(p.stat().st_size for p in source.iterdir() if p.is_file())
    return source.stat().st_size


def default_video_name(source_name: str) -> str:
    stem = Path(source_name).stem if not source_name.endswith("/") else source_name.rstrip("/")
    return stem or "video"


@dataclass
class StoredFrames:
    """A decoded video whose frames are in the media store, not yet a row (``add_video``)."""

    key: str
    name: str
    source_name: str
    decoded: Decoded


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


def ingest_into_named(
    session: Session,
    store: MediaStore,
    dataset_name: str,
    source: Path,
    options: IngestOptions,
    *,
    name: str | None = None,
    fps: float | None = None,
    progress: Progress | None = None,
) -> IngestResult:
    """``ingest`` into the dataset called ``dataset_name``, created if new, writing to the
    database only once the video is decoded (the CLI: on SQLite, nobody waits for its decoding)."""
    existing = repository.get_dataset_by_name(session, dataset_name.strip())
    if existing is not None:  # ingest writes only after decoding already
        return ingest(
            session, store, existing, source, options, name=name, fps=fps, progress=progress
        )
    check_new_dataset_name(session, dataset_name)
    frames = store_frames(session, store, source, options, name=name, fps=fps, progress=progress)
    return add_video(session, create_dataset(session, dataset_name), frames)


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
    source_name = source_name or source.name
    try:
        exists = source.exists()
        size = _source_size(source) if exists else 0
    except OSError as exc:
        raise InvalidInput(f"{source_name}: cannot read ({exc.strerror or exc})") from exc
    if not exists:
        raise InvalidInput(f"{source_name}: no such file or folder")
    if size > options.max_bytes:
        raise PayloadTooLarge(
            f"{source_name} is {size / 1e6:.1f} MB, over the upload limit of "
            f"{options.max_bytes / 1e6:.1f} MB"
        )
    if fps is not None and not (0 < fps <= 1000):
        raise InvalidInput("fps must be between 0 and 1000")
    video_name = check_name(name or default_video_name(source_name), "video")

    key, staging = store.new_staging_dir()
    try:
        decoded = decode_any(
            source, staging, options.frames, fps=fps, progress=progress, origin=source_name
        )
    except DecodeError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise InvalidInput(str(exc), code="not_decodable") from exc
    except OSError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise InvalidInput(f"{source_name}: cannot read ({exc.strerror or exc})") from exc
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    session.connection()  # a transaction to roll back, so that the callback below runs
    store.publish(key, staging)
    on_rollback(session, lambda: store.remove_video(key))
    return StoredFrames(key, video_name, source_name, decoded)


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
