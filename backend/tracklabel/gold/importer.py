"""Importing gold videos (``tracklabel import-kubric``, the admin upload): frames through the
ordinary ingest, object masks when the source has them, one Query and Track per ground-truth
track, and the ground truth itself in ``gold_tracks``, never in a revision.

Everything is read and checked first (``kubric.read_gold``), then staged (frames decoded, masks
written) and only then written to the database, in the caller's transaction, like the other
importers (``export.import_store``): a failure stores no row and leaves no file.
"""

from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from sqlalchemy.orm import Session

from tracklabel.errors import Conflict, InvalidInput
from tracklabel.export.import_store import (
    ImportProgress,
    ImportResult,
    ImportTrack,
    add_staged_video,
    progress_step,
    stage_video,
    store_queries,
    write_png_frames,
)
from tracklabel.gold import repository
from tracklabel.gold.kubric import CODE, GoldSource, read_gold
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.gold.resample import fit_to_size
from tracklabel.media import repository as media_repository
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset
from tracklabel.media.service import StoredFrames
from tracklabel.media.storage import MediaStore
from tracklabel.queries import mask_import
from tracklabel.queries.mask_import import PreparedMasks
from tracklabel.tracks.points import encode_points

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class GoldOptions:
    name: str | None = None  # the video's name (one video only)
    size: tuple[int, int] | None = None  # fit to width × height (resample.fit_to_size)
    fps: float | None = None


def _rows(src: GoldSource) -> list[ImportTrack]:
    labels = src.object_labels
    rows = []
    for k in range(len(src.rows)):
        label = int(labels[k]) if labels is not None else 0
        rows.append(
            ImportTrack(
                # Kubric's points are drawn at random on surfaces: "random" on an object,
                # "background" on the rest, like the sampler's kinds.
                kind="random" if label > 0 else "background",
                object_label=label if label > 0 else None,
                query_frame=int(src.query_frames[k]),
                query_xy=(float(src.query_xy[k, 0]), float(src.query_xy[k, 1])),
                phase=1,
            )
        )
    return rows


def _target_dataset(session: Session, name: str) -> Dataset | None:
    """The existing dataset to add to (it must hold only gold videos), or None for a new one."""
    existing = media_repository.get_dataset_by_name(session, name.strip())
    if existing is None:
        media_service.check_new_dataset_name(session, name)
        return None
    videos, gold = repository.dataset_video_kinds(session, existing.id)
    if videos != gold:
        raise Conflict(
            f"dataset {existing.name!r} holds real videos; gold videos go in a dataset of "
            "their own",
            code="not_a_gold_dataset",
        )
    return existing


def _stage_masks(
    session: Session,
    store: MediaStore,
    src: GoldSource,
    frames: StoredFrames,
    progress: ImportProgress | None,
) -> PreparedMasks | None:
    if src.masks is None:
        return None
    w, h = src.size
    with tempfile.TemporaryDirectory(prefix="tracklabel-gold-masks-") as tmp:
        for t, m in enumerate(src.masks):
            dtype = np.uint8 if int(m.max(initial=0)) <= 255 else np.uint16
            if not cv2.imwrite(str(Path(tmp) / f"{t}.png"), m.astype(dtype)):
                raise OSError(f"cannot write mask {t} to {tmp}")
        return mask_import.prepare_masks(
            session,
            store,
            frames.key,
            (src.num_frames, w, h),
            Path(tmp),
            progress=progress_step(progress, f"masks {src.name}"),
        )


def import_kubric(
    session: Session,
    store: MediaStore,
    path: Path,
    ingest: media_service.IngestOptions,
    dataset_name: str,
    options: GoldOptions = GoldOptions(),
    *,
    progress: ImportProgress | None = None,
) -> ImportResult:
    if options.fps is not None and not 0 < options.fps <= 1000:
        raise InvalidInput(f"fps must be in (0, 1000], got {options.fps:g}", code=CODE)
    sources = read_gold(path, options.name)
    if options.size is not None:
        sources = [fit_to_size(s, *options.size) for s in sources]
    existing = _target_dataset(session, dataset_name)
    names = [s.name for s in sources]
    if len(set(names)) != len(names):
        raise InvalidInput("two gold videos have the same name", code=CODE)
    if existing is not None:
        for n in names:
            if media_repository.get_video_by_name(session, existing.id, n) is not None:
                raise Conflict(f"dataset {existing.name!r} already has a video named {n!r}")
    # Decode everything first, write to the database after (see import_store).
    staged: list[tuple[GoldSource, StoredFrames, PreparedMasks | None]] = []
    for src in sources:
        with tempfile.TemporaryDirectory(prefix="tracklabel-gold-") as tmp:
            write_png_frames(src.frames, Path(tmp), progress_step(progress, f"unpack {src.name}"))
            frames = stage_video(
                session,
                store,
                Path(tmp),
                ingest,
                name=src.name,
                size=src.size,
                code=CODE,
                fps=options.fps or src.fps,
                source_name=src.source_name,
                progress=progress,
            )
        staged.append((src, frames, _stage_masks(session, store, src, frames, progress)))
    dataset = existing or media_service.create_dataset(session, dataset_name)
    result = ImportResult(dataset)
    for src, frames, masks in staged:
        video = add_staged_video(session, result, frames)
        if masks is not None:
            mask_import.apply_masks(session, store, video, masks)
        tracks = store_queries(session, video, _rows(src))
        session.add(
            GoldVideo(
                video_id=video.id,
                source_format=src.format,
                source_name=src.source_name[:255],
                meta=src.meta,
            )
        )
        session.add_all(
            GoldTrack(
                track_id=track.id,
                video_id=video.id,
                source_row=int(src.rows[k]),
                num_frames=src.num_frames,
                points=encode_points(src.xy[k], src.visible[k]),
            )
            for k, track in enumerate(tracks)
        )
        session.flush()
        result.warnings += src.warnings
        result.videos.append((video, len(tracks)))
    log.info(
        "gold.imported dataset_id=%s videos=%s tracks=%s",
        dataset.id,
        len(result.videos),
        sum(n for _, n in result.videos),
    )
    return result
