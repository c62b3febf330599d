"""Importing a TAP-Vid pickle as a dataset: the counterpart of the TAP-Vid export (FORMATS.md
"TAP-Vid pickle").

The file is ``{video_name: {'video': uint8[T, H, W, 3] RGB, 'points': float32[N, T, 2] in
[0, 1], 'occluded': bool[N, T]}}``, as TAP-Vid-DAVIS ships it and ``tapvid.py`` writes it. Each
entry becomes a video with one Query, Track and TrackRevision per row of ``points``, in row
order. TAP-Vid holds less than Tracklabel stores, so:

- query: TAP-Vid has none. The query frame is the track's first visible frame and the query
  point its position there; a track that is never visible is refused (naming video and row).
  TAP-Vid's own "query first" evaluation queries the same frame;
- kind ``manual`` (TAP-Vid's points were chosen by annotators), no object, phase 2 (the
  annotations are taken as expert-refined). A pickle that Tracklabel exported has lost its
  kinds, objects, query frames and phases, and nothing in the file tells it apart: import the
  ITTO export instead to keep them;
- points: multiplied by (W, H) back to pixels in float32, so an exported pickle comes back
  within float32 rounding. Frames not visible hold the last visible position (the query point
  before any), as the exports write them: TAP-Vid's positions there are not annotations;
- frames: written as PNG (lossless) into a temporary folder and ingested like any frame
  folder, so they are stored as TRACKLABEL_FRAME_FORMAT says (JPEG by default, PNG keeps the
  pixels exactly). The fps is ``fps`` if given, else
  the ingest's default for frame folders;
- provenance: an optional ``provenance`` key per video (uint8 [N, T]: 0 human, 1 confirmed,
  2 unconfirmed proposal), which Tracklabel's export adds, is kept in the revisions' meta;
- only uint8 frames are accepted (the official ``tapvid_davis.pkl`` has uint8 videos); float
  frames are refused rather than guessed to be in [0, 1] or [-1, 1]. Visible points must be
  finite and in [0, 1], which catches a pickle written in pixels.

The pickle is read by the arrays-only unpickler of ``tracklabel.safe_pickle``: a pickle
naming anything but numpy's array globals, e.g. ``os.system``, is refused before it can be
called. The whole file is loaded in memory, as the TAP-Vid reference code does.

Everything is checked before anything is written, in the caller's transaction (see
``import_store``): a failure stores no row and leaves no frame.
"""

from __future__ import annotations

import logging
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.export.arrays import BoolArray, Float32Array, carry_occluded
from tracklabel.export.import_store import (
    DEFAULT_PHASE,
    ImportProgress,
    ImportResult,
    ImportTrack,
    add_staged_video,
    progress_step,
    stage_video,
    store_tracks,
    write_png_frames,
)
from tracklabel.media import service as media_service
from tracklabel.media import staging
from tracklabel.media.images import size_problem
from tracklabel.media.service import StoredFrames
from tracklabel.media.storage import MediaStore
from tracklabel.safe_pickle import load_arrays_only
from tracklabel.tracks.provenance import Provenance, provenance_meta

log = logging.getLogger(__name__)

CODE = "invalid_tapvid"
KEYS = ("video", "points", "occluded")
PROVENANCE_KEY = "provenance"
KIND = "manual"
SOURCE = "import-tapvid"


@dataclass(frozen=True)
class TapVidVideo:
    name: str
    frames: NDArray[np.uint8]  # [T, H, W, 3] RGB
    xy: Float32Array  # [N, T, 2] pixels, non-visible frames carried
    visible: BoolArray  # [N, T]
    tracks: list[ImportTrack]

    @property
    def size(self) -> tuple[int, int]:
        return int(self.frames.shape[2]), int(self.frames.shape[1])


def _bad(message: str) -> InvalidInput:
    return InvalidInput(message, code=CODE)


def _load(path: Path) -> object:
    try:
        with path.open("rb") as f:
            return load_arrays_only(f)
    except OSError as exc:
        raise _bad(f"cannot read {path}: {exc.strerror or exc}") from exc
    except Exception as exc:  # a damaged or foreign file fails in many ways inside the unpickler
        raise _bad(f"{path.name} is not a TAP-Vid pickle: {exc}") from exc


def _check_name(name: object) -> str:
    # Names become folder and file names of later exports (as ITTO folder names are).
    if not isinstance(name, str):
        raise _bad(f"video name {name!r} is not a string but {type(name).__name__}")
    ok = staging.NAME_RE.match(name) and name not in {".", ".."} and name == name.strip()
    if not ok:
        raise _bad(
            f"video name {name!r} cannot be used (1–128 characters, no slashes or control "
            "characters, not '.' or '..', no leading or trailing spaces)"
        )
    return name


def _is(array: np.ndarray, kind: str, itemsize: int) -> bool:
    return array.dtype.kind == kind and array.dtype.itemsize == itemsize  # any byte order


def _arrays(name: str, entry: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    expected = ", ".join(repr(k) for k in KEYS)
    if not isinstance(entry, dict):
        raise _bad(f"{name}: holds a {type(entry).__name__}, not a dict with {expected}")
    if not set(KEYS) <= set(entry) <= {*KEYS, PROVENANCE_KEY}:
        got = ", ".join(sorted(repr(k) for k in entry))
        raise _bad(
            f"{name}: has the keys {got or 'none'}, expected {expected} "
            f"(and optionally {PROVENANCE_KEY!r})"
        )
    for key in KEYS:
        if not isinstance(entry[key], np.ndarray):
            raise _bad(f"{name}: {key!r} is a {type(entry[key]).__name__}, not a numpy array")
    video, points, occluded = (entry[k] for k in KEYS)
    if not _is(video, "u", 1):
        raise _bad(
            f"{name}: 'video' is {video.dtype}; only uint8 RGB frames are accepted "
            "(as TAP-Vid-DAVIS ships them)"
        )
    if video.ndim != 4 or video.shape[3] != 3 or 0 in video.shape:
        raise _bad(f"{name}: 'video' has shape {video.shape}, expected [T, H, W, 3] (RGB)")
    t = video.shape[0]
    if not _is(points, "f", 4):
        raise _bad(f"{name}: 'points' is {points.dtype}, expected float32")
    if points.ndim != 3 or points.shape[1:] != (t, 2):
        raise _bad(
            f"{name}: 'points' has shape {points.shape}, expected [N, {t}, 2] "
            f"(the video has {t} frames)"
        )
    if not _is(occluded, "b", 1):
        raise _bad(f"{name}: 'occluded' is {occluded.dtype}, expected bool")
    if occluded.shape != points.shape[:2]:
        raise _bad(
            f"{name}: 'occluded' has shape {occluded.shape}, expected {points.shape[:2]} "
            "like 'points'"
        )
    return video, points.astype(np.float32), occluded.astype(bool)


def _video(name: object, entry: object) -> TapVidVideo:
    name = _check_name(name)
    frames, points, occluded = _arrays(name, entry)
    visible = ~occluded
    not_finite = visible & ~np.isfinite(points).all(axis=-1)
    if not_finite.any():
        k, t = (int(v) for v in np.argwhere(not_finite)[0])
        raise _bad(f"{name}: row {k} is visible at frame {t} but its point is not finite")
    with np.errstate(invalid="ignore"):  # NaN at occluded frames compares False: fine
        outside = visible & ((points < 0) | (points > 1)).any(axis=-1)
    if outside.any():
        k, t = (int(v) for v in np.argwhere(outside)[0])
        x, y = (float(v) for v in points[k, t])
        raise _bad(
            f"{name}: row {k} at frame {t} is visible at ({x:g}, {y:g}), outside [0, 1]; "
            "TAP-Vid points are normalised by (W, H)"
        )
    never = np.flatnonzero(~visible.any(axis=1))
    if never.size:
        raise _bad(
            f"{name}: row {int(never[0])} is never visible; TAP-Vid has no query point, and "
            "an imported track is queried at its first visible frame"
        )
    h, w = frames.shape[1:3]
    pixels = points * np.array([w, h], dtype=np.float32)
    n = points.shape[0]
    first = np.argmax(visible, axis=1)
    query_xy = pixels[np.arange(n), first]
    xy, _ = carry_occluded(pixels, visible, query_xy)
    codes = _provenance(name, entry, visible.shape)
    tracks = [
        ImportTrack(
            kind=KIND,
            object_label=None,
            query_frame=int(first[k]),
            query_xy=(float(query_xy[k, 0]), float(query_xy[k, 1])),
            phase=DEFAULT_PHASE,
            provenance=provenance_meta(codes[k]),
            source_ids={"row": k},
        )
        for k in range(n)
    ]
    return TapVidVideo(name, frames, xy, visible, tracks)


def _provenance(name: str, entry: object, shape: tuple[int, int]) -> NDArray[np.uint8]:
    """The optional per-frame provenance of the tracks (all human without the key)."""
    assert isinstance(entry, dict)
    if PROVENANCE_KEY not in entry:
        return np.zeros(shape, np.uint8)
    codes = entry[PROVENANCE_KEY]
    if not isinstance(codes, np.ndarray) or codes.dtype.kind not in "ui" or codes.shape != shape:
        raise _bad(f"{name}: 'provenance' must be integers of shape {list(shape)} like 'occluded'")
    if codes.size and not np.isin(codes, list(Provenance)).all():
        raise _bad(f"{name}: 'provenance' holds codes other than 0, 1, 2")
    return codes.astype(np.uint8)


def read_pickle(path: Path) -> list[TapVidVideo]:
    """Validate the whole pickle without writing anything; raises InvalidInput naming the
    problem (and the video and row where there is one)."""
    if not path.is_file():
        raise _bad(f"{path} is not a file")
    data = _load(path)
    if not isinstance(data, dict):
        hint = (
            " (TAP-Vid-RGB-Stacking and -Kinetics pickles are lists without video names)"
            if isinstance(data, list)
            else ""
        )
        raise _bad(f"{path.name} holds a {type(data).__name__}, not a dict of videos{hint}")
    if not data:
        raise _bad(f"{path.name} holds no videos")
    return [_video(name, entry) for name, entry in data.items()]


def import_tapvid(
    session: Session,
    store: MediaStore,
    path: Path,
    options: media_service.IngestOptions,
    *,
    dataset_name: str | None = None,
    fps: float | None = None,
    progress: ImportProgress | None = None,
) -> ImportResult:
    if fps is not None and not 0 < fps <= 1000:
        raise _bad(f"fps must be in (0, 1000], got {fps:g}")
    videos = read_pickle(path)
    for entry in videos:  # before any frame is unpacked to disk
        problem = size_problem(*entry.size, options.max_frame_pixels)
        if problem is not None:
            raise _bad(f"{entry.name}: 'video' {problem}")
        if len(entry.frames) > options.max_frames:
            raise _bad(
                f"{entry.name}: {len(entry.frames)} frames, more than the {options.max_frames} "
                "a video may have (TRACKLABEL_MAX_FRAMES)"
            )
    name = media_service.check_new_dataset_name(session, dataset_name or path.stem)
    # Decode everything first, write to the database after (see import_store).
    staged: list[tuple[TapVidVideo, StoredFrames]] = []
    for source in videos:
        with tempfile.TemporaryDirectory(prefix="tracklabel-tapvid-") as tmp:
            write_png_frames(
                source.frames, Path(tmp), progress_step(progress, f"unpack {source.name}")
            )
            frames = stage_video(
                session,
                store,
                Path(tmp),
                options,
                name=source.name,
                size=source.size,
                code=CODE,
                fps=fps,
                source_name=f"{path.name}:{source.name}",
                progress=progress,
            )
        staged.append((source, frames))
    dataset = media_service.create_dataset(session, name)
    result = ImportResult(dataset)
    for source, frames in staged:
        video = add_staged_video(session, result, frames)
        store_tracks(
            session,
            video,
            source.tracks,
            source.xy,
            source.visible,
            source=SOURCE,
            source_video=source.name,
        )
        result.videos.append((video, len(source.tracks)))
    log.info(
        "export.tapvid.imported dataset_id=%s videos=%s tracks=%s",
        dataset.id,
        len(result.videos),
        sum(n for _, n in result.videos),
    )
    return result
