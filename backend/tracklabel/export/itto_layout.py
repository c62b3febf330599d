"""The files of an ITTO-layout export (FORMATS.md "ITTO layout"), as a stream of entries.

Entries come one video at a time so that a directory writer and a streamed zip both hold one
frame (and one video's arrays) in memory, never the whole dataset.

Per video: ``frames/<v>/<t>.jpg`` (the stored frames, byte for byte: a JPEG source's own
files; ``<t>.png`` for a video stored losslessly), ``metadata/<v>.json``,
``annotations/<v>/<v>_{gradient,random,background}.npy`` (all three always, an empty
``[0, T, 4]`` array for a kind without tracks, because loaders open all three), the
``<v>_tracks.json`` sidecar, and ``masks/<v>/<t>.png`` when masks were imported. Last comes
``export.json``, a manifest Tracklabel adds at the root (revision policy, skipped tracks); the
public loaders only look inside the folders, so it breaks nothing.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import io
import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tracklabel.errors import NotFound
from tracklabel.evaluation.itto import KINDS
from tracklabel.export.arrays import itto_array
from tracklabel.export.plan import ExportPlan, VideoArrays, VideoPlan
from tracklabel.media.storage import FRAME_SUFFIX, MediaStore
from tracklabel.tracks.provenance import Provenance

Advance = Callable[[int], None]

COLUMN3 = "1.0 at the track's query frame, 0.0 elsewhere"
OCCLUDED_XY = "occluded frames carry the last visible position, or the query point before any"
PROVENANCE_NOTE = (
    "per frame: human, confirmed (an assist's proposal a person confirmed) or unconfirmed (an "
    "assist's proposal nobody confirmed); sidecar machine_frames / confirmed_frames, CSV column "
    "provenance, TAP-Vid key provenance (uint8: 0 human, 1 confirmed, 2 unconfirmed)"
)
KEPT_NOTE = "unconfirmed proposals are exported like every other frame (see provenance)"
OMITTED_NOTE = (
    "unconfirmed proposals are left out: not visible (x, y carried as for occluded frames) in "
    "the ITTO and TAP-Vid arrays, listed per track as unlabelled_frames in the sidecar, and "
    "without a row in the CSV"
)


@dataclass(frozen=True)
class Entry:
    """One file of an export: its path under the root (POSIX) and its content in chunks."""

    name: str
    chunks: Iterable[bytes]
    compress: bool = True


def _json_bytes(doc: Any) -> bytes:
    return (json.dumps(doc, indent=2, allow_nan=False, ensure_ascii=False) + "\n").encode()


def _npy_bytes(array: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(array), allow_pickle=False)
    return buf.getvalue()


def _read(path: Path, what: str) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise NotFound(f"{what} is missing from the media directory ({exc.strerror})") from exc


def _frames(mask: np.ndarray) -> list[int]:
    return [int(t) for t in np.flatnonzero(mask)]


def provenance_entries(arrays: VideoArrays, k: int, omitted: bool) -> dict[str, list[int]]:
    """Track ``k``'s provenance for the sidecar: ``machine_frames`` (unconfirmed proposals) and
    ``confirmed_frames`` when there are any, and with unconfirmed frames left out,
    ``unlabelled_frames``: the frames whose visibility 0 means "not labelled", not occluded."""
    codes = arrays.provenance[k]
    out = {}
    unconfirmed = _frames(codes == Provenance.unconfirmed)
    if unconfirmed:
        out["machine_frames"] = unconfirmed
    confirmed = _frames(codes == Provenance.confirmed)
    if confirmed:
        out["confirmed_frames"] = confirmed
    if omitted:
        out["unlabelled_frames"] = _frames(arrays.omitted[k])
    return out


def sidecar(video: VideoPlan, arrays: VideoArrays, omitted: bool) -> dict[str, Any]:
    rows = {kind: 0 for kind in KINDS}
    tracks = []
    for k, track in enumerate(video.tracks):
        entry: dict[str, Any] = {
            "kind": track.kind,
            "row": rows[track.file_kind],
            "track_id": str(track.track_id),
            "object_id": track.object_label,
            "query_frame": track.query_frame,
            "query_xy": [track.query_xy[0], track.query_xy[1]],
            "revision_id": str(track.revision_id),
            "phase": track.phase,
            "annotators": list(track.annotators),
        }
        entry.update(provenance_entries(arrays, k, omitted))
        rows[track.file_kind] += 1
        tracks.append(entry)
    v = video.video
    return {
        "video": v.name,
        "width": v.width,
        "height": v.height,
        "num_frames": v.num_frames,
        "tracks": tracks,
    }


def annotation_arrays(video: VideoPlan, arrays: VideoArrays) -> dict[str, np.ndarray]:
    """kind → float32 [N_kind, T, 4], every kind (N_kind = 0 when it has no tracks)."""
    data = itto_array(arrays.xy, arrays.visible, [tr.query_frame for tr in video.tracks])
    data = data.reshape(len(video.tracks), video.video.num_frames, 4).astype(np.float32)
    kinds = np.array([tr.file_kind for tr in video.tracks], dtype=object)
    return {kind: data[kinds == kind] for kind in KINDS}


def _video_entries(
    store: MediaStore,
    video: VideoPlan,
    arrays: VideoArrays,
    advance: Advance | None,
    omitted: bool,
) -> Iterator[Entry]:
    v = video.video
    digest = hashlib.sha256()
    for t in range(v.num_frames):
        data = _read(store.frame_path(v.storage_key, t, v.frame_format), f"frame {t} of {v.name}")
        digest.update(data)
        yield Entry(f"frames/{v.name}/{t}{FRAME_SUFFIX[v.frame_format]}", [data], compress=False)
        if advance is not None:
            advance(1)
    metadata = {
        "fps": v.fps,
        "width": v.width,
        "height": v.height,
        "num_frames": v.num_frames,
        "source": v.source_name,
        # Of the exported frame files, concatenated in frame order: verifiable after unpacking.
        "frames_sha256": digest.hexdigest(),
    }
    yield Entry(f"metadata/{v.name}.json", [_json_bytes(metadata)])
    folder = f"annotations/{v.name}"
    for kind, array in annotation_arrays(video, arrays).items():
        yield Entry(f"{folder}/{v.name}_{kind}.npy", [_npy_bytes(array)])
    yield Entry(f"{folder}/{v.name}_tracks.json", [_json_bytes(sidecar(video, arrays, omitted))])
    if v.has_masks:
        for t in range(v.num_frames):
            data = _read(store.mask_path(v.storage_key, t), f"mask {t} of {v.name}")
            yield Entry(f"masks/{v.name}/{t}.png", [data], compress=False)


def manifest(plan: ExportPlan, fmt: str) -> dict[str, Any]:
    return {
        "format": fmt,
        "dataset": plan.dataset_name,
        "revision_policy": plan.policy.value,
        "exported_at": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "videos": [
            {"name": v.video.name, "num_frames": v.video.num_frames, "tracks": len(v.tracks)}
            for v in plan.videos
        ],
        "tracks": plan.num_tracks,
        "skipped_tracks": [
            {"video": s.video, "track_id": str(s.track_id), "reason": s.reason}
            for s in plan.skipped
        ],
        "unconfirmed": "omitted" if plan.omit_unconfirmed else "kept",
        "notes": {
            "column_3": COLUMN3,
            "occluded_xy": OCCLUDED_XY,
            "provenance": PROVENANCE_NOTE,
            "unconfirmed": OMITTED_NOTE if plan.omit_unconfirmed else KEPT_NOTE,
        },
    }


def itto_entries(
    plan: ExportPlan,
    arrays: Iterable[tuple[VideoPlan, VideoArrays]],
    store: MediaStore,
    advance: Advance | None = None,
) -> Iterator[Entry]:
    for video, video_arrays in arrays:
        yield from _video_entries(store, video, video_arrays, advance, plan.omit_unconfirmed)
    yield manifest_entry(plan, "itto")


def manifest_entry(plan: ExportPlan, fmt: str) -> Entry:
    return Entry("export.json", [_json_bytes(manifest(plan, fmt))])
