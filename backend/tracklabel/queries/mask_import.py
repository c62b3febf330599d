"""Importing a video's object masks (DAVIS / MOSE / LVOS layout) and their statistics.

A re-import replaces the video's masks. When it has no file for a frame whose current mask
shows an object, it would silently empty that frame (one stray PNG once replaced every mask of
a video), so it is refused unless the caller says what to do with those frames: keep their
current masks (``MissingFrames.keep``: the import updates the frames it has) or clear them
(``MissingFrames.clear``: the import is the whole new set).
"""

from __future__ import annotations

import logging
import re
import shutil
import tempfile
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from sqlalchemy import insert
from sqlalchemy.orm import Session

from tracklabel.db import on_commit, on_rollback, utcnow
from tracklabel.errors import Conflict, InvalidInput
from tracklabel.media import archives
from tracklabel.media.decode import describe_runs, runs_of
from tracklabel.media.models import ObjectFrameStat, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository
from tracklabel.queries.coverage import NOT_COVERING, MissingFrames
from tracklabel.queries.masks import (
    LabelMask,
    MaskError,
    MaskSet,
    ObjectTrackStats,
    load_mask_png,
    object_stats,
    validate_mask_dir,
)

log = logging.getLogger(__name__)

SAFE_PNG_NAME = re.compile(r"^[\w.-]{1,128}\.png$", re.IGNORECASE)
Progress = Callable[[int, int], None]


@dataclass
class MaskImportResult:
    objects: list[VideoObject]
    frames_with_masks: int  # files in the import
    frames_kept: int = 0  # frames whose current masks were kept (MissingFrames.keep)
    frames_cleared: int = 0  # frames with objects that the import emptied (MissingFrames.clear)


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
    kept: int = 0
    cleared: int = 0


def import_mask_dir(
    session: Session,
    store: MediaStore,
    video: Video,
    directory: Path,
    *,
    missing: MissingFrames = MissingFrames.refuse,
    moving_threshold: float = 0.001,
    progress: Progress | None = None,
    origin: str | None = None,
) -> MaskImportResult:
    """Validate every PNG first, then store masks and statistics; on any error nothing changes.
    Frames with objects now that the import has no file for are handled as ``missing`` says.
    ``origin`` names the masks in messages (default: the folder)."""
    mask_set = _validate(directory, (video.num_frames, video.width, video.height), origin)
    uncovered = [
        t for t in repository.frames_with_objects(session, video.id) if t not in mask_set.files
    ]
    if uncovered and missing == MissingFrames.refuse:
        raise Conflict(_not_covering_message(mask_set, uncovered), code=NOT_COVERING)
    kept = (
        {t: store.mask_path(video.storage_key, t) for t in uncovered}
        if missing == MissingFrames.keep
        else {}
    )
    prepared = _stage(session, store, video.storage_key, mask_set, kept, progress)
    prepared.cleared = len(uncovered) if missing == MissingFrames.clear else 0
    return apply_masks(session, store, video, prepared, moving_threshold=moving_threshold)


def _not_covering_message(mask_set: MaskSet, uncovered: list[int]) -> str:
    files = len(mask_set.files)
    return (
        f"the import has masks for {files} frame{'s' if files != 1 else ''}, but "
        f"{len(uncovered)} other frame{'s' if len(uncovered) != 1 else ''} with objects in the "
        f"current masks would lose them: {describe_runs(runs_of(uncovered))}. Choose whether "
        "they keep their current masks or are cleared (missing_frames: keep or clear)"
    )


def _validate(directory: Path, size: tuple[int, int, int], origin: str | None = None) -> MaskSet:
    num_frames, width, height = size
    try:
        return validate_mask_dir(directory, num_frames, width, height, origin)
    except MaskError as exc:
        raise InvalidInput(exc.message, code="invalid_masks") from exc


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
    return _stage(session, store, storage_key, _validate(directory, size), {}, progress)


def _stage(
    session: Session,
    store: MediaStore,
    storage_key: str,
    mask_set: MaskSet,
    kept: dict[int, Path],
    progress: Progress | None,
) -> PreparedMasks:
    """Write the normalised masks (``kept``: frame → current mask file, used where the import
    has none) next to the frames, with their statistics."""
    num_frames = mask_set.num_frames
    staging = store.video_dir(storage_key) / f"masks.new-{uuid.uuid4().hex[:8]}"
    staging.mkdir(parents=True)
    try:
        masks = []
        for t in range(num_frames):
            mask: LabelMask
            if t in kept:
                mask = load_mask_png(kept[t], (mask_set.width, mask_set.height))
            else:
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
    return PreparedMasks(staging, stats, len(mask_set.files), kept=len(kept))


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
    return MaskImportResult(objects, prepared.files, prepared.kept, prepared.cleared)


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
    missing: MissingFrames = MissingFrames.refuse,
    progress: Progress | None = None,
) -> MaskImportResult:
    """A zip of ``<frame>.png`` masks in one folder (see ``media.archives`` for the names it
    refuses)."""
    origin = "the masks archive"
    try:
        with (
            archives.open_zip(archive, origin) as zf,
            tempfile.TemporaryDirectory(dir=store.root) as tmp,
        ):
            members = archives.list_members(
                zf, origin, lambda n: n.lower().endswith((".png", ".jpg", ".jpeg"))
            )
            lossy = sorted(n for n in members if not n.lower().endswith(".png"))
            if lossy:
                raise InvalidInput(
                    f"{lossy[0]}: JPEG masks are lossy (object ids change); use PNG",
                    code="invalid_masks",
                )
            if not members:
                raise InvalidInput("the archive holds no PNG masks", code="invalid_masks")
            for name, member in members.items():
                if not SAFE_PNG_NAME.match(name):
                    raise InvalidInput(
                        f"mask file name {name!r} is not allowed", code="invalid_masks"
                    )
                # Written under our own temporary folder by its validated base name only.
                (Path(tmp) / name).write_bytes(archives.read_member(zf, member, origin))
            return import_mask_dir(
                session, store, video, Path(tmp), missing=missing, progress=progress, origin=origin
            )
    except archives.ArchiveError as exc:
        raise InvalidInput(str(exc), code="invalid_masks") from exc
