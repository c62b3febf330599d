"""Reading an ITTO-layout ground-truth tree (FORMATS.md "ITTO layout").

```
<root>/annotations/<video>/<video>_{gradient,random,background}.npy   float32 [N, T, 4]
<root>/annotations/<video>/<video>_tracks.json                         optional sidecar
<root>/metadata/<video>.json                                            optional: width, height
<root>/frames/<video>/<t>.jpg                                           frame size fallback
<root>/masks/<video>/<t>.png                                            optional object masks
```

Tracks are the concatenation gradient, random, background. Without a sidecar the query frame is
the single frame whose column 3 is 1 (what Tracklabel writes), else the first visible frame (what
the public loaders assume), else 0 for a track that is never visible; no object ids are known.
The frame size comes from the metadata, else the sidecar, else the first frame image.
A broken video raises :class:`IttoFormatError`; :func:`load_itto_ground_truth` collects those
messages and goes on with the other videos.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tracklabel.metrics.tapvid import BoolArray, FloatArray, IntArray
from tracklabel.npyfiles import ArrayFileError, load_npy

KINDS: tuple[str, ...] = ("gradient", "random", "background")
IMAGE_SUFFIXES = (".jpg", ".jpeg", ".png")


class IttoFormatError(ValueError):
    """A video (or the whole tree) does not follow the ITTO layout; the message says how."""


@dataclass(frozen=True)
class GroundTruthVideo:
    name: str
    tracks: FloatArray  # [N, T, 2] native pixels
    visible: BoolArray  # [N, T]
    query_frames: IntArray  # [N]
    kinds: tuple[str, ...]
    object_ids: IntArray  # [N], -1 = no object (or unknown)
    width: int
    height: int
    has_sidecar: bool

    @property
    def num_tracks(self) -> int:
        return int(self.visible.shape[0])

    @property
    def num_frames(self) -> int:
        return int(self.visible.shape[1])


@dataclass
class GroundTruthSet:
    root: Path
    videos: list[GroundTruthVideo] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    @property
    def num_tracks(self) -> int:
        return sum(v.num_tracks for v in self.videos)


def list_itto_videos(root: Path) -> list[str]:
    annotations = root / "annotations"
    if not annotations.is_dir():
        raise IttoFormatError(f"{root}: no annotations/ directory (not an ITTO layout tree)")
    return sorted(p.name for p in annotations.iterdir() if p.is_dir())


def _int_stem(path: Path) -> int | None:
    try:
        return int(path.stem)
    except ValueError:
        return None


def sorted_frame_files(directory: Path, suffixes: tuple[str, ...]) -> list[Path]:
    """Files named ``<t>.<suffix>`` sorted by the integer t (so 10.jpg comes after 9.jpg)."""
    if not directory.is_dir():
        return []
    files = [p for p in directory.iterdir() if p.suffix.lower() in suffixes]
    numbered = [(t, p) for p in files if (t := _int_stem(p)) is not None]
    return [p for _, p in sorted(numbered)]


def _read_json(path: Path, video: str) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise IttoFormatError(f"{video}: cannot read {path.name}: {exc}") from exc
    if not isinstance(data, dict):
        raise IttoFormatError(f"{video}: {path.name} must hold a JSON object")
    return data


def _frame_size(root: Path, video: str, sidecar: dict[str, Any] | None) -> tuple[int, int]:
    candidates: list[tuple[str, dict[str, Any]]] = []
    meta_path = root / "metadata" / f"{video}.json"
    if meta_path.is_file():
        candidates.append((f"metadata/{video}.json", _read_json(meta_path, video)))
    if sidecar is not None:
        candidates.append(("sidecar", sidecar))
    for source, data in candidates:
        if "width" in data and "height" in data:
            w, h = data["width"], data["height"]
            ok = all(isinstance(v, int | float) and float(v).is_integer() and v > 0 for v in (w, h))
            if not ok:
                raise IttoFormatError(f"{video}: {source} width/height must be positive integers")
            return int(w), int(h)
    frames = sorted_frame_files(root / "frames" / video, IMAGE_SUFFIXES)
    if frames:
        import cv2

        image = cv2.imread(str(frames[0]), cv2.IMREAD_UNCHANGED)
        if image is None:
            raise IttoFormatError(f"{video}: cannot decode frame {frames[0].name}")
        return int(image.shape[1]), int(image.shape[0])
    raise IttoFormatError(
        f"{video}: frame size unknown (no metadata/{video}.json, no sidecar size, no frames)"
    )


def _load_kind_arrays(directory: Path, video: str) -> list[tuple[str, np.ndarray]]:
    arrays: list[tuple[str, np.ndarray]] = []
    for kind in KINDS:
        path = directory / f"{video}_{kind}.npy"
        if not path.is_file():
            continue
        try:
            data = load_npy(path)
        except ArrayFileError as exc:
            raise IttoFormatError(f"{video}: {exc}") from exc
        if data.ndim != 3 or data.shape[-1] != 4:
            raise IttoFormatError(
                f"{video}: {path.name} has shape {data.shape}, expected [N, T, 4]"
            )
        if not np.isfinite(data).all():
            bad = int(np.count_nonzero(~np.isfinite(data)))
            raise IttoFormatError(f"{video}: {path.name} contains {bad} NaN/inf values")
        arrays.append((kind, data))
    if not arrays:
        raise IttoFormatError(f"{video}: no {video}_{{gradient,random,background}}.npy files")
    lengths = {a.shape[1] for _, a in arrays}
    if len(lengths) != 1:
        raise IttoFormatError(f"{video}: the kind files disagree on the frame count {lengths}")
    return arrays


def _query_frames_without_sidecar(visible: BoolArray, marker: FloatArray) -> IntArray:
    marked = marker > 0.5
    single = marked.sum(axis=1) == 1
    first_visible = np.where(visible.any(axis=1), np.argmax(visible, axis=1), 0)
    out: IntArray = np.where(single, np.argmax(marked, axis=1), first_visible).astype(np.int64)
    return out


def _apply_sidecar(
    sidecar: dict[str, Any], video: str, origin: list[tuple[str, int]], t: int
) -> tuple[tuple[str, ...], IntArray, IntArray]:
    """Kinds, object ids and query frames from the sidecar, whose ``tracks`` follow the
    concatenated order; ``origin`` is (file kind, row) of each concatenated track."""
    n = len(origin)
    tracks = sidecar.get("tracks")
    if not isinstance(tracks, list) or len(tracks) != n:
        count = len(tracks) if isinstance(tracks, list) else "no"
        raise IttoFormatError(f"{video}: sidecar lists {count} tracks, the .npy files hold {n}")
    kinds: list[str] = []
    objects = np.full(n, -1, dtype=np.int64)
    queries = np.zeros(n, dtype=np.int64)
    for k, track in enumerate(tracks):
        if not isinstance(track, dict):
            raise IttoFormatError(f"{video}: sidecar track {k} is not an object")
        kind, obj, qf = track.get("kind"), track.get("object_id"), track.get("query_frame")
        if not isinstance(kind, str):
            raise IttoFormatError(f"{video}: sidecar track {k} has no kind")
        if obj is not None and not isinstance(obj, int):
            raise IttoFormatError(f"{video}: sidecar track {k} object_id must be int or null")
        if not isinstance(qf, int) or not 0 <= qf < t:
            raise IttoFormatError(f"{video}: sidecar track {k} query_frame {qf!r} not in [0, {t})")
        # "row" indexes the kind's own file; manual queries live in the random file.
        file_kind = "random" if kind == "manual" else kind
        row = track.get("row")
        if file_kind in KINDS and row is not None and (file_kind, row) != origin[k]:
            raise IttoFormatError(
                f"{video}: sidecar track {k} says {kind} row {row}, but the concatenated "
                f"order puts {origin[k][0]} row {origin[k][1]} there"
            )
        kinds.append(kind)
        objects[k] = -1 if obj is None else obj
        queries[k] = qf
    return tuple(kinds), objects, queries


def load_itto_video(root: Path, video: str) -> GroundTruthVideo:
    directory = root / "annotations" / video
    arrays = _load_kind_arrays(directory, video)
    data = np.concatenate([a for _, a in arrays], axis=0)
    n, t = data.shape[0], data.shape[1]
    visible = data[..., 2] > 0.5
    sidecar_path = directory / f"{video}_tracks.json"
    sidecar = _read_json(sidecar_path, video) if sidecar_path.is_file() else None
    if sidecar is not None:
        origin = [(kind, row) for kind, a in arrays for row in range(a.shape[0])]
        kinds, object_ids, query_frames = _apply_sidecar(sidecar, video, origin, t)
    else:
        kinds = tuple(kind for kind, a in arrays for _ in range(a.shape[0]))
        object_ids = np.full(n, -1, dtype=np.int64)
        query_frames = _query_frames_without_sidecar(visible, data[..., 3])
    width, height = _frame_size(root, video, sidecar)
    return GroundTruthVideo(
        name=video,
        tracks=data[..., :2].astype(np.float64),
        visible=visible,
        query_frames=query_frames,
        kinds=kinds,
        object_ids=object_ids,
        width=width,
        height=height,
        has_sidecar=sidecar is not None,
    )


def load_itto_ground_truth(root: Path) -> GroundTruthSet:
    """All videos of the tree; broken ones are listed in ``errors`` instead of raising."""
    result = GroundTruthSet(root=root)
    for video in list_itto_videos(root):
        try:
            result.videos.append(load_itto_video(root, video))
        except IttoFormatError as exc:
            result.errors.append(str(exc))
    return result


def iter_masks(root: Path, video: str) -> Iterator[np.ndarray] | None:
    """Label masks ``<root>/masks/<video>/<t>.png`` in frame order, or None if there are none.

    A colour (palette) PNG, as DAVIS/MOSE ship, decodes to colours; they are folded into one
    integer per pixel (0xRRGGBB) so that distinct colours stay distinct objects and black stays
    background. The ids then differ from the palette indices, which the statistics do not need.
    """
    files = sorted_frame_files(root / "masks" / video, (".png",))
    if not files:
        return None

    def generate() -> Iterator[np.ndarray]:
        import cv2

        for path in files:
            mask = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
            if mask is None:
                raise IttoFormatError(f"{video}: cannot decode mask {path.name}")
            if mask.ndim == 3:
                bgr = mask[..., :3].astype(np.int64)  # OpenCV decodes colour as BGR
                mask = (bgr[..., 2] << 16) | (bgr[..., 1] << 8) | bgr[..., 0]  # 0xRRGGBB
            yield mask

    return generate()
