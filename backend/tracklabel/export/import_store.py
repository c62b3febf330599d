"""What the importers (ITTO tree in ``importer``, TAP-Vid pickle in ``tapvid_import``) share:
staging a video's frames, adding its row to the new dataset, and storing one Query, Track and
TrackRevision per track in the given order.

Everything happens in the caller's transaction: a later failure stores no row, and the
staging's rollback hooks remove the frames. The importers stage (decode) everything first and
write to the database only after: the write transaction is short, so on SQLite, whose single
writer would otherwise be held for the whole import, phase-1 saves do not wait for it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.export import repository
from tracklabel.media import service as media_service
from tracklabel.media.models import Dataset, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository as query_repository
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import encode_points

# Imported annotations are taken as expert-refined tracks, which is what phase 2 produces.
DEFAULT_PHASE = 2
# (what, done, total): "frames <video>" or "masks <video>".
ImportProgress = Callable[[str, int, int | None], None]


@dataclass(frozen=True)
class ImportTrack:
    kind: str
    object_label: int | None
    query_frame: int
    query_xy: tuple[float, float]
    phase: int
    annotators: tuple[str, ...] = ()
    # The revision's provenance entries (tracks/provenance.py provenance_meta).
    provenance: Mapping[str, list[int]] = field(default_factory=dict)
    # Where the track came from, kept in the revision's meta["imported_from"].
    source_ids: Mapping[str, str | int] = field(default_factory=dict)


@dataclass
class ImportResult:
    dataset: Dataset
    videos: list[tuple[Video, int]] = field(default_factory=list)  # (video, tracks)
    warnings: list[str] = field(default_factory=list)


def progress_step(
    progress: ImportProgress | None, what: str
) -> Callable[[int, int | None], None] | None:
    if progress is None:
        return None
    report = progress
    return lambda done, total: report(what, done, total)


def write_png_frames(
    frames: NDArray[np.uint8], folder: Path, advance: Callable[[int, int | None], None] | None
) -> None:
    """RGB frames [T, H, W, 3] as ``<t>.png`` in ``folder``, for ``stage_video`` to ingest."""
    total = len(frames)
    for t, rgb in enumerate(frames):
        bgr = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR)
        # Uncompressed: the PNG is temporary and read back once (compressing cost 40 % of it).
        if not cv2.imwrite(str(folder / f"{t}.png"), bgr, [cv2.IMWRITE_PNG_COMPRESSION, 0]):
            raise OSError(f"cannot write frame {t} to {folder}")
        if advance is not None:
            advance(t + 1, total)


def stage_video(
    session: Session,
    store: MediaStore,
    frames_dir: Path,
    options: media_service.IngestOptions,
    *,
    name: str,
    size: tuple[int, int],
    code: str,
    fps: float | None = None,
    source_name: str | None = None,
    progress: ImportProgress | None = None,
) -> media_service.StoredFrames:
    """Decode ``frames_dir`` into the media store as the video ``name``, without writing to the
    database: an importer stages every video before its first write, so on SQLite no other
    writer waits while it decodes. The frames must be ``size`` (width, height), the size the
    annotations are for."""
    frames = media_service.store_frames(
        session,
        store,
        frames_dir,
        options,
        name=name,
        source_name=source_name,
        fps=fps,
        progress=progress_step(progress, f"frames {name}"),
    )
    d = frames.decoded
    if (d.width, d.height) != size:
        raise InvalidInput(
            f"{name}: the annotations are for {size[0]}×{size[1]}, the frames are "
            f"{d.width}×{d.height}",
            code=code,
        )
    return frames


def add_staged_video(
    session: Session, result: ImportResult, frames: media_service.StoredFrames
) -> Video:
    """The row of a staged video, in ``result.dataset``; its warnings join the result's."""
    ingested = media_service.add_video(session, result.dataset, frames)
    result.warnings += [f"{frames.name}: {w}" for w in ingested.warnings]
    return ingested.video


def _objects(session: Session, video: Video, labels: set[int]) -> dict[int, VideoObject]:
    """Objects by label; labels the masks do not have (or no masks) get a row of their own."""
    objects = query_repository.objects_by_label(session, video.id)
    for label in sorted(labels - objects.keys()):
        obj = VideoObject(video_id=video.id, label=label, name=f"object {label}")
        session.add(obj)
        objects[label] = obj
    session.flush()
    return objects


def store_queries(session: Session, video: Video, rows: list[ImportTrack]) -> list[Track]:
    """One Query and Track per row of ``rows`` (no revision), in order; objects the masks do
    not have get a row of their own, and a query on an object gets the object's mask box at
    its frame."""
    labels = {t.object_label for t in rows if t.object_label is not None}
    objects = _objects(session, video, labels)
    boxes = repository.object_boxes(session, [o.id for o in objects.values()])
    queries = []
    for row in rows:
        obj = objects.get(row.object_label) if row.object_label is not None else None
        queries.append(
            Query(
                video_id=video.id,
                object_id=obj.id if obj else None,
                kind=row.kind,
                frame=row.query_frame,
                x=row.query_xy[0],
                y=row.query_xy[1],
                bbox=boxes.get((obj.id, row.query_frame)) if obj else None,
                origin="imported",
            )
        )
    session.add_all(queries)
    session.flush()
    tracks = [Track(query_id=q.id, video_id=video.id) for q in queries]
    session.add_all(tracks)
    session.flush()
    return tracks


def store_tracks(
    session: Session,
    video: Video,
    rows: list[ImportTrack],
    xy: NDArray[np.floating],
    visible: NDArray[np.bool_],
    *,
    source: str,
    source_video: str,
) -> None:
    """One Query, Track and head TrackRevision per row of ``rows``, whose points are ``xy``
    [N, T, 2] (pixels) and ``visible`` [N, T]. The revisions' meta names the importer
    (``source``) and the video in the imported file (``source_video``)."""
    tracks = store_queries(session, video, rows)
    revisions = []
    for k, (track, row) in enumerate(zip(tracks, rows, strict=True)):
        meta: dict[str, Any] = {
            "source": source,
            "imported_from": {"video": source_video, **row.source_ids},
            "annotators": list(row.annotators),
        }
        meta.update(row.provenance)
        revisions.append(
            TrackRevision(
                track_id=track.id,
                phase=row.phase,
                num_frames=int(visible.shape[1]),
                points=encode_points(xy[k], visible[k]),
                meta=meta,
            )
        )
    session.add_all(revisions)
    session.flush()
    for track, revision in zip(tracks, revisions, strict=True):
        track.head_revision_id = revision.id
    session.flush()
