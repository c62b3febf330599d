"""Importing a video's object masks (DAVIS / MOSE / LVOS layout) and their statistics."""

from __future__ import annotations

import logging
import re
import shutil
import tempfile
import uuid
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from sqlalchemy import insert
from sqlalchemy.orm import Session

from tracklabel.db import on_commit, on_rollback, utcnow
from tracklabel.errors import InvalidInput
from tracklabel.media.decode import DecodeError, read_archive_member
from tracklabel.media.models import ObjectFrameStat, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository
from tracklabel.queries.masks import MaskError, ObjectTrackStats, object_stats, validate_mask_dir

log = logging.getLogger(__name__)

SAFE_PNG_NAME = re.compile(r"^[\w.-]{1,128}\.png$", re.IGNORECASE)
Progress = Callable[[int, int], None]


@dataclass
class MaskImportResult:
    objects: list[VideoObject]
    frames_with_masks: int


def centroid_shift(stats: ObjectTrackStats) -> float:
    """The largest distance of the centroid from where it first appears (px)."""
    first = stats.first_frame
    if first is None:
        return 0.0
    c = stats.centroid[stats.present]
    return float(np.max(np.hypot(*(c - stats.centroid[first]).T))) if len(c) else 0.0


def _write_normalised(mask: np.ndarray, path: Path) -> None:
    dtype = np.uint8 if int(mask.max(initial=0)) <= 255 else np.uint16
    if not cv2.imwrite(str(path), mask.astype(dtype)):
        raise InvalidInput("could not write the masks to the media directory")


@dataclass
class PreparedMasks:
    """Validated masks written to a staging folder next to the frames, with their statistics;
    nothing in the database yet (``apply_masks``)."""

    staging: Path
    stats: dict[int, ObjectTrackStats]
    files: int


def import_mask_dir(
    session: Session,
    store: MediaStore,
    video: Video,
    directory: Path,
    *,
    moving_threshold: float = 0.001,
    progress: Progress | None = None,
) -> MaskImportResult:
    """Validate every PNG first, then store masks and statistics; on any error nothing changes."""
    size = (video.num_frames, video.width, video.height)
    prepared = prepare_masks(session, store, video.storage_key, size, directory, progress=progress)
    return apply_masks(session, store, video, prepared, moving_threshold=moving_threshold)


def prepare_masks(
    session: Session,
    store: MediaStore,
    storage_key: str,
    size: tuple[int, int, int],
    directory: Path,
    *,
    progress: Progress | None = None,
) -> PreparedMasks:
    """Validate and stage the masks of the video stored under ``storage_key`` (``size`` =
    frames, width, height) without writing to the database; the staging folder goes if
    ``session``'s transaction rolls back."""
    num_frames, width, height = size
    try:
        mask_set = validate_mask_dir(directory, num_frames, width, height)
    except MaskError as exc:
        raise InvalidInput(exc.message, code="invalid_masks") from exc

    staging = store.video_dir(storage_key) / f"masks.new-{uuid.uuid4().hex[:8]}"
    staging.mkdir(parents=True)
    try:
        masks = []
        for t in range(num_frames):
            mask = mask_set.mask(t)
            _write_normalised(mask, staging / f"{t}.png")
            masks.append(mask)
            if progress is not None:
                progress(t + 1, num_frames)
        stats = object_stats(masks)
    except MaskError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise InvalidInput(exc.message, code="invalid_masks") from exc
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    session.connection()  # a transaction to roll back, so that the callback below runs
    on_rollback(session, lambda: shutil.rmtree(staging, ignore_errors=True))
    return PreparedMasks(staging, stats, len(mask_set.files))


def apply_masks(
    session: Session,
    store: MediaStore,
    video: Video,
    prepared: PreparedMasks,
    *,
    moving_threshold: float = 0.001,
) -> MaskImportResult:
    """Put prepared masks in place and store their objects and statistics."""
    _swap_in(session, store, video, prepared.staging)
    objects = _store_stats(session, video, prepared.stats, moving_threshold)
    video.masks_imported_at = utcnow()
    session.flush()
    log.info(
        "queries.masks.imported video_id=%s objects=%s moving=%s",
        video.id,
        len(objects),
        sum(o.is_moving for o in objects),
    )
    return MaskImportResult(objects, prepared.files)


def _swap_in(session: Session, store: MediaStore, video: Video, staging: Path) -> None:
    """Put the new masks in place; the old ones come back if the transaction rolls back."""
    final = store.mask_dir(video.storage_key)
    old = final.with_name(f"masks.old-{uuid.uuid4().hex[:8]}")
    if final.exists():
        final.rename(old)
    staging.rename(final)

    def undo() -> None:
        shutil.rmtree(final, ignore_errors=True)
        if old.exists():
            old.rename(final)

    on_rollback(session, undo)
    on_commit(session, lambda: shutil.rmtree(old, ignore_errors=True))


def _store_stats(
    session: Session, video: Video, stats: dict[int, ObjectTrackStats], threshold: float
) -> list[VideoObject]:
    from tracklabel.queries.masks import is_moving

    existing = repository.objects_by_label(session, video.id)
    repository.delete_frame_stats(session, [o.id for o in existing.values()])
    for obj in existing.values():
        if obj.label not in stats:  # gone from the new masks: kept for its queries
            obj.is_moving, obj.frames_present, obj.max_centroid_shift = False, 0, 0.0
            obj.first_frame = obj.last_frame = None
    rows = []
    for label, st in sorted(stats.items()):
        found = existing.get(label)
        obj = found or VideoObject(video_id=video.id, label=label, name=f"object {label}")
        if found is None:
            session.add(obj)
        present = np.flatnonzero(st.present)
        obj.is_moving = is_moving(st, video.width, video.height, threshold)
        obj.max_centroid_shift = centroid_shift(st)
        obj.first_frame = int(present[0]) if present.size else None
        obj.last_frame = int(present[-1]) if present.size else None
        obj.frames_present = int(present.size)
        session.flush()
        for t in present:
            x0, y0, x1, y1 = (int(v) for v in st.bbox[t])
            rows.append(
                {
                    "object_id": obj.id,
                    "frame": int(t),
                    "area": int(st.area[t]),
                    "x0": x0,
                    "y0": y0,
                    "x1": x1,
                    "y1": y1,
                    "cx": float(st.centroid[t, 0]),
                    "cy": float(st.centroid[t, 1]),
                }
            )
    if rows:
        session.execute(insert(ObjectFrameStat), rows)
    return repository.list_objects(session, video.id)


def import_mask_zip(
    session: Session,
    store: MediaStore,
    video: Video,
    archive: Path,
    *,
    progress: Progress | None = None,
) -> MaskImportResult:
    """A zip of ``<frame>.png`` masks (folders inside are ignored: only file names count)."""
    try:
        zf = zipfile.ZipFile(archive)
    except zipfile.BadZipFile as exc:
        raise InvalidInput("the masks must be a .zip of PNG files", code="invalid_masks") from exc
    with zf, tempfile.TemporaryDirectory(dir=store.root) as tmp:
        seen: dict[str, str] = {}
        for info in zf.infolist():
            name = Path(info.filename).name
            if info.is_dir() or name.startswith(".") or not name.lower().endswith(".png"):
                continue
            if not SAFE_PNG_NAME.match(name):
                raise InvalidInput(f"mask file name {name!r} is not allowed", code="invalid_masks")
            if name in seen:
                raise InvalidInput(
                    f"{seen[name]} and {info.filename} have the same name", code="invalid_masks"
                )
            seen[name] = info.filename
            # Written under our own temporary folder by its validated base name only.
            try:
                data = read_archive_member(zf, info, archive.name)
            except DecodeError as exc:
                raise InvalidInput(str(exc), code="invalid_masks") from exc
            (Path(tmp) / name).write_bytes(data)
        if not seen:
            raise InvalidInput("the archive holds no PNG masks", code="invalid_masks")
        return import_mask_dir(session, store, video, Path(tmp), progress=progress)
