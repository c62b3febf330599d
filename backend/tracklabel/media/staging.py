"""Decoding a source into the media store's staging area, before anything touches the database.

Nothing here imports SQLAlchemy, so the CLI can start decoding while the database layer is
still being imported and opened (``StagingQueue``); ``service.store_frames`` publishes what is
staged here and adds its row.
"""

from __future__ import annotations

import re
import shutil
import threading
from collections.abc import Sequence
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from tracklabel.errors import InvalidInput, PayloadTooLarge
from tracklabel.media.decode import Decoded, DecodeError, FrameOptions, Progress, decode_any
from tracklabel.media.images import DEFAULT_MAX_FRAME_PIXELS, DEFAULT_MAX_FRAMES
from tracklabel.media.storage import MediaStore

if TYPE_CHECKING:
    from tracklabel.settings import Settings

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
class StoredFrames:
    """A decoded video's frames in the media store: in the staging area (``stage``) until
    ``service.store_frames`` publishes them under ``key``, then not yet a row (``add_video``)."""

    key: str
    name: str
    source_name: str
    decoded: Decoded


def check_name(name: str, what: str) -> str:
    name = name.strip()
    if not NAME_RE.match(name):
        raise InvalidInput(f"{what} {name!r} is not a valid name (1–128 characters, no slashes)")
    return name


def default_video_name(source_name: str) -> str:
    stem = Path(source_name).stem if not source_name.endswith("/") else source_name.rstrip("/")
    return stem or "video"


def _source_size(source: Path) -> int:
    if source.is_dir():
        return sum(p.stat().st_size for p in source.iterdir() if p.is_file())
    return source.stat().st_size


def stage(
    store: MediaStore,
    source: Path,
    options: IngestOptions,
    *,
    name: str | None = None,
    source_name: str | None = None,
    fps: float | None = None,
    progress: Progress | None = None,
) -> StoredFrames:
    """Decode ``source`` into a new staging directory of ``store``. On any failure (an
    exception ``progress`` raises included) the staging directory is gone again."""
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
    return StoredFrames(key, video_name, source_name, decoded)


def discard(store: MediaStore, frames: StoredFrames) -> None:
    """Remove staged frames that were not published (published ones are not touched)."""
    shutil.rmtree(store.staging_dir(frames.key), ignore_errors=True)


@dataclass(frozen=True)
class StageJob:
    source: Path
    name: str | None = None
    fps: float | None = None
    progress: Progress | None = None


class Cancelled(Exception):
    """A queued decoding was stopped because its caller gave up on it."""


class StagingQueue:
    """Stages ``jobs`` one after another on a worker thread, starting at once, while the
    caller does something else (the CLI: imports and opens the database); ``take(i)`` waits
    for job ``i`` and hands its frames over (or raises its error).

    Use it as a context manager: leaving the block stops the decoding still under way
    (through its progress callback) and removes every staged directory nobody published, so
    a command that fails half way leaves nothing in the staging area.
    """

    THREAD_NAME = "ingest-decode"

    def __init__(self, store: MediaStore, options: IngestOptions, jobs: Sequence[StageJob]):
        self.store = store
        self.options = options
        self.jobs = list(jobs)
        self._stop = threading.Event()
        self._pool = ThreadPoolExecutor(1, thread_name_prefix=self.THREAD_NAME)
        self._futures: list[Future[StoredFrames]] = []

    def __enter__(self) -> StagingQueue:
        self._futures = [self._pool.submit(self._run, job) for job in self.jobs]
        return self

    def _run(self, job: StageJob) -> StoredFrames:
        if self._stop.is_set():
            raise Cancelled(str(job.source))

        def progress(done: int, total: int | None) -> None:
            if self._stop.is_set():
                raise Cancelled(str(job.source))
            if job.progress is not None:
                job.progress(done, total)

        return stage(
            self.store, job.source, self.options, name=job.name, fps=job.fps, progress=progress
        )

    def take(self, index: int) -> StoredFrames:
        return self._futures[index].result()

    def __exit__(self, *_: object) -> None:
        self._stop.set()
        for future in self._futures:
            future.cancel()
        self._pool.shutdown(wait=True)
        for future in self._futures:
            if future.cancelled() or future.exception() is not None:
                continue
            discard(self.store, future.result())
