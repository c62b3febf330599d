"""Importing an ITTO-layout tree as a dataset, so the public release can be viewed, refined and
exported again (FORMATS.md "ITTO layout").

Each ``annotations/<video>/`` becomes a video ingested through the ordinary ingest from
``frames/<video>/`` (its JPEG frames are kept byte for byte), with one Query, Track and
TrackRevision per track row, in file order (gradient, random, background). From the sidecar,
when there is one: kind, object (a mask label), query frame and point, phase, annotators and
machine-proposed frames. Without it: the kind of the file, no object, the query frame from
column 3 (else the first visible frame) and the track's position there, and phase 2 — the
public files are expert-refined tracks, which is what phase 2 produces. ``masks/<video>/`` is
imported as the video's masks when present.

Everything is checked before anything is written, and it all happens in the caller's
transaction: a failure stores no row, and the ingest's rollback hooks remove the frames. The
ingest and the rows are written by ``import_store``, which the TAP-Vid importer shares.
"""

from __future__ import annotations

import json
import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.evaluation.itto import (
    KINDS,
    GroundTruthVideo,
    IttoFormatError,
    list_itto_videos,
    load_itto_video,
    sorted_frame_files,
)
from tracklabel.export.import_store import (
    DEFAULT_PHASE,
    ImportProgress,
    ImportResult,
    ImportTrack,
    add_staged_video,
    progress_step,
    stage_video,
    store_tracks,
)
from tracklabel.export.plan import file_kind
from tracklabel.media import service as media_service
from tracklabel.media.decode import FRAME_NAME_RE
from tracklabel.media.service import StoredFrames
from tracklabel.media.storage import MediaStore
from tracklabel.queries import mask_import
from tracklabel.queries.mask_import import PreparedMasks
from tracklabel.tracks.provenance import (
    CONFIRMED_KEY,
    UNCONFIRMED_KEY,
    provenance_array,
    provenance_meta,
)

log = logging.getLogger(__name__)

QUERY_KINDS = (*KINDS, "manual")
CODE = "invalid_itto"


@dataclass(frozen=True)
class VideoSource:
    name: str
    frames_dir: Path
    masks_dir: Path | None
    fps: float | None
    gt: GroundTruthVideo
    tracks: list[ImportTrack]


def _bad(video: str, message: str) -> InvalidInput:
    return InvalidInput(f"{video}: {message}", code=CODE)


def _read_json(path: Path, video: str) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise _bad(video, f"cannot read {path.name}: {exc}") from exc
    if not isinstance(data, dict):
        raise _bad(video, f"{path.name} must hold a JSON object")
    return data


def _is_int(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _sidecar_track(
    entry: dict[str, Any], k: int, gt: GroundTruthVideo, origin: str, video: str
) -> ImportTrack:
    """Fields the evaluation loader does not check (it has checked kind, object and frame)."""
    where = f"sidecar track {k}"
    kind, qf = gt.kinds[k], int(gt.query_frames[k])
    if kind not in QUERY_KINDS:
        raise _bad(video, f"{where} has kind {kind!r}, not one of {', '.join(QUERY_KINDS)}")
    if file_kind(kind) != origin:
        raise _bad(video, f"{where} is {kind} but sits in the {origin} file")
    xy = entry.get("query_xy")
    if xy is None:
        query_xy = (float(gt.tracks[k, qf, 0]), float(gt.tracks[k, qf, 1]))
    elif (
        isinstance(xy, list)
        and len(xy) == 2
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in xy)
        and all(math.isfinite(v) for v in xy)
    ):
        query_xy = (float(xy[0]), float(xy[1]))
    else:
        raise _bad(video, f"{where} query_xy must be [x, y] finite numbers, got {xy!r}")
    phase = entry.get("phase", DEFAULT_PHASE)
    if not _is_int(phase) or not 1 <= phase <= 3:
        raise _bad(video, f"{where} phase must be 1, 2 or 3, got {phase!r}")
    annotators = entry.get("annotators", [])
    if not isinstance(annotators, list) or not all(isinstance(a, str) for a in annotators):
        raise _bad(video, f"{where} annotators must be a list of names")
    lists = {key: entry.get(key, []) for key in (UNCONFIRMED_KEY, CONFIRMED_KEY)}
    for key, value in lists.items():
        if not isinstance(value, list):
            raise _bad(video, f"{where} {key} must be a list of frame indices")
    try:
        codes = provenance_array(gt.num_frames, lists[UNCONFIRMED_KEY], lists[CONFIRMED_KEY])
    except ValueError as exc:
        raise _bad(video, f"{where}: {exc}") from None
    ids = {key: str(entry[key]) for key in ("track_id", "revision_id") if entry.get(key)}
    label = int(gt.object_ids[k])
    return ImportTrack(
        kind=kind,
        object_label=None if label < 0 else label,
        query_frame=qf,
        query_xy=query_xy,
        phase=int(phase),
        annotators=tuple(annotators),
        provenance=provenance_meta(codes),
        source_ids=ids,
    )


def _origins(root: Path, video: str) -> list[str]:
    """The file kind of each concatenated row (the loader does not return it)."""
    out: list[str] = []
    for kind in KINDS:
        path = root / "annotations" / video / f"{video}_{kind}.npy"
        if path.is_file():
            out += [kind] * int(np.load(path, mmap_mode="r", allow_pickle=False).shape[0])
    return out


def _tracks(root: Path, video: str, gt: GroundTruthVideo) -> list[ImportTrack]:
    origins = _origins(root, video)
    if not gt.has_sidecar:
        return [
            ImportTrack(
                kind=origins[k],
                object_label=None,
                query_frame=int(qf),
                query_xy=(float(gt.tracks[k, qf, 0]), float(gt.tracks[k, qf, 1])),
                phase=DEFAULT_PHASE,
            )
            for k, qf in enumerate(gt.query_frames)
        ]
    doc = _read_json(root / "annotations" / video / f"{video}_tracks.json", video)
    return [_sidecar_track(e, k, gt, origins[k], video) for k, e in enumerate(doc["tracks"])]


def _fps(root: Path, video: str, num_frames: int) -> float | None:
    path = root / "metadata" / f"{video}.json"
    if not path.is_file():
        return None
    meta = _read_json(path, video)
    if "num_frames" in meta and meta["num_frames"] != num_frames:
        raise _bad(video, f"metadata says {meta['num_frames']} frames, the .npy files {num_frames}")
    fps = meta.get("fps")
    if fps is None:
        return None
    if not isinstance(fps, int | float) or isinstance(fps, bool) or not 0 < fps <= 1000:
        raise _bad(video, f"metadata fps must be a number in (0, 1000], got {fps!r}")
    return float(fps)


def read_tree(root: Path) -> list[VideoSource]:
    """Validate the whole tree without writing anything; raises InvalidInput naming the problem."""
    if not root.is_dir():
        raise InvalidInput(f"{root} is not a folder", code=CODE)
    try:
        names = list_itto_videos(root)
    except IttoFormatError as exc:
        raise InvalidInput(str(exc), code=CODE) from exc
    if not names:
        raise InvalidInput(f"{root}/annotations holds no video folders", code=CODE)
    sources = []
    for name in names:
        frames_dir = root / "frames" / name
        if not frames_dir.is_dir():
            raise _bad(name, f"no frames folder frames/{name}/")
        try:
            gt = load_itto_video(root, name)
        except IttoFormatError as exc:
            raise InvalidInput(str(exc), code=CODE) from exc
        count = sum(1 for p in frames_dir.iterdir() if FRAME_NAME_RE.match(p.name))
        if count != gt.num_frames:
            raise _bad(name, f"the .npy files have {gt.num_frames} frames, frames/{name}/ {count}")
        masks_dir = root / "masks" / name
        has_masks = bool(sorted_frame_files(masks_dir, (".png",)))
        fps = _fps(root, name, gt.num_frames)
        tracks = _tracks(root, name, gt)
        sources.append(
            VideoSource(name, frames_dir, masks_dir if has_masks else None, fps, gt, tracks)
        )
    return sources


def import_itto(
    session: Session,
    store: MediaStore,
    root: Path,
    options: media_service.IngestOptions,
    *,
    dataset_name: str | None = None,
    progress: ImportProgress | None = None,
) -> ImportResult:
    sources = read_tree(root)
    name = media_service.check_new_dataset_name(session, dataset_name or root.resolve().name)
    # Decode everything first, write to the database after (see import_store).
    staged: list[tuple[VideoSource, StoredFrames, PreparedMasks | None]] = []
    for source in sources:
        gt = source.gt
        frames = stage_video(
            session,
            store,
            source.frames_dir,
            options,
            name=source.name,
            size=(gt.width, gt.height),
            code=CODE,
            fps=source.fps,
            progress=progress,
        )
        masks = None
        if source.masks_dir is not None:
            masks = mask_import.prepare_masks(
                session,
                store,
                frames.key,
                (frames.decoded.num_frames, gt.width, gt.height),
                source.masks_dir,
                progress=progress_step(progress, f"masks {source.name}"),
            )
        staged.append((source, frames, masks))
    dataset = media_service.create_dataset(session, name)
    result = ImportResult(dataset)
    for source, frames, masks in staged:
        gt = source.gt
        video = add_staged_video(session, result, frames)
        if masks is not None:
            mask_import.apply_masks(session, store, video, masks)
        store_tracks(
            session,
            video,
            source.tracks,
            gt.tracks,
            gt.visible,
            source="import-itto",
            source_video=source.name,
        )
        result.videos.append((video, len(source.tracks)))
    log.info(
        "export.itto.imported dataset_id=%s videos=%s tracks=%s",
        dataset.id,
        len(result.videos),
        sum(n for _, n in result.videos),
    )
    return result
