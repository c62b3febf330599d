"""What the importers (ITTO tree in ``importer``, TAP-Vid pickle in ``tapvid_import``) share:
ingesting one video's frames into the new dataset, and storing one Query, Track and
TrackRevision per track in the given order.

Everything happens in the caller's transaction: a later failure stores no row, and the
ingest's rollback hooks remove the frames.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
    machine_frames: tuple[int, ...] | None = None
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


def ingest_video(
    session: Session,
    store: MediaStore,
    result: ImportResult,
    frames_dir: Path,
    options: media_service.IngestOptions,
    *,
    name: str,
    size: tuple[int, int],
    code: str,
    fps: float | None = None,
    source_name: str | None = None,
    progress: ImportProgress | None = None,
) -> Video:
    """Ingest ``frames_dir`` as the video ``name`` of ``result.dataset``; the frames must be
    ``size`` (width, height), the size the annotations are for."""
    ingested = media_service.ingest(
        session,
        store,
        result.dataset,
        frames_dir,
        options,
        name=name,
        source_name=source_name,
        fps=fps,
        progress=progress_step(progress, f"frames {name}"),
    )
    video = ingested.video
    result.warnings += [f"{name}: {w}" for w in ingested.warnings]
    if (video.width, video.height) != size:
        raise InvalidInput(
            f"{name}: the annotations are for {size[0]}×{size[1]}, the frames are "
            f"{video.width}×{video.height}",
            code=code,
        )
    return video


def _objects(session: Session, video: Video, labels: set[int]) -> dict[int, VideoObject]:
    """Objects by label; labels the masks do not have (or no masks) get a row of their own."""
    objects = query_repository.objects_by_label(session, video.id)
    for label in sorted(labels - objects.keys()):
        obj = VideoObject(video_id=video.id, label=label, name=f"object {label}")
        session.add(obj)
        objects[label] = obj
    session.flush()
    return objects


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
    revisions = []
    for k, (track, row) in enumerate(zip(tracks, rows, strict=True)):
        meta: dict[str, Any] = {
            "source": source,
            "imported_from": {"video": source_video, **row.source_ids},
            "annotators": list(row.annotators),
        }
        if row.machine_frames is not None:
            meta["machine_frames"] = list(row.machine_frames)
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
