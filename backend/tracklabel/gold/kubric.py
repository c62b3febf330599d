"""Reading gold videos: every form of FORMATS.md "Kubric point tracks", validated, as arrays.

Accepted (``read_gold``):

- a TAP-Vid-Kubric / MOVi dict (``video``, ``target_points`` (x, y) px, ``occluded``,
  ``query_points`` **(t, y, x)**), as ``.npz`` or as a pickle of the dict; optional
  ``point_object_ids`` [N] and ``segmentations`` [T, H, W(, 1)] (object id per pixel);
- the CoTracker Kubric layout ``<seq>/<seq>.npy`` (np.save of a dict with ``coords`` [N, T, 2]
  and ``visibility`` [N, T] whose stored flag means *occluded*, as CoTracker's loader negates it)
  with frames ``<seq>/frames/*.png`` in name order; a folder of such sequences works too. It has
  no query points: each track is queried at its first visible frame (TAP-Vid's "first" mode);
- the output of ``tracklabel synth`` (``meta.json``, ``<name>.npz``, ``masks/<t>.png``).

Pickles (also CoTracker's ``.npy``, which np.save writes as a pickle) are read by the
arrays-only unpickler: a malicious one is refused before anything in it runs. Every check
happens before anything is written; a problem raises InvalidInput naming the file and, where
there is one, the track row and frame. Pure: numpy and OpenCV, no database.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from tracklabel.errors import InvalidInput
from tracklabel.export.arrays import carry_occluded
from tracklabel.media.images import read_checked
from tracklabel.safe_pickle import load_arrays_only
from tracklabel.synth.io import load_kubric_npz

CODE = "invalid_kubric"
MOVI_FPS = 12.0
FORMATS = ("kubric-npz", "kubric-pickle", "cotracker", "synth")
_ZIP_MAGIC = b"PK\x03\x04"
_NPY_MAGIC = b"\x93NUMPY"
# A query point further than this from its track at the query frame is not that track's.
QUERY_TOLERANCE_PX = 0.5
# Visible points this far outside the frame are refused; nearer ones are clipped in.
OUTSIDE_TOLERANCE_PX = 1.0


@dataclass
class GoldSource:
    """One gold video as arrays, checked; positions in the frame's pixels (FORMATS.md)."""

    name: str
    format: str
    source_name: str
    frames: NDArray[np.uint8]  # [T, H, W, 3] RGB
    xy: NDArray[np.float32]  # [N, T, 2]; frames not visible hold the last visible position
    visible: NDArray[np.bool_]  # [N, T]
    query_frames: NDArray[np.int64]  # [N]
    query_xy: NDArray[np.float32]  # [N, 2]
    rows: NDArray[np.int64]  # [N] row of each track in the source file
    object_labels: NDArray[np.int64] | None = None  # [N], 0 = background
    masks: NDArray[np.integer[Any]] | None = None  # [T, H, W] object id per pixel
    fps: float | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    @property
    def num_frames(self) -> int:
        return int(self.frames.shape[0])

    @property
    def size(self) -> tuple[int, int]:
        return int(self.frames.shape[2]), int(self.frames.shape[1])


def _bad(message: str) -> InvalidInput:
    return InvalidInput(message, code=CODE)


def _magic(path: Path) -> bytes:
    try:
        with path.open("rb") as f:
            return f.read(8)
    except OSError as exc:
        raise _bad(f"cannot read {path.name}: {exc.strerror or exc}") from exc


def _kubric_dict(path: Path) -> dict[str, NDArray[Any]]:
    try:
        return load_kubric_npz(path)
    except ValueError as exc:
        raise _bad(str(exc).replace(str(path), path.name)) from exc
    except OSError as exc:
        raise _bad(f"cannot read {path.name}: {exc.strerror or exc}") from exc
    except Exception as exc:  # a damaged or foreign file fails in many ways inside a reader
        raise _bad(f"{path.name} is not a Kubric point-track file: {exc}") from exc


def _check_query(
    name: str, target: NDArray[np.float32], occluded: NDArray[np.bool_], query: NDArray[Any]
) -> NDArray[np.int64]:
    """Query frames from (t, y, x) query points, which must lie on their tracks."""
    n, t = occluded.shape
    qt = query[:, 0].astype(np.float64)
    bad_t = ~np.isfinite(qt) | (qt != np.round(qt)) | (qt < 0) | (qt >= t)
    if bad_t.any():
        k = int(np.flatnonzero(bad_t)[0])
        raise _bad(f"{name}: row {k} has query frame {qt[k]:g}, not a frame index in 0..{t - 1}")
    frames = qt.astype(np.int64)
    rows = np.arange(n)
    at_frame: NDArray[np.bool_] = np.asarray(occluded)[rows, frames]
    if at_frame.any():
        k = int(np.flatnonzero(at_frame)[0])
        raise _bad(f"{name}: row {k} is occluded at its query frame {int(frames[k])}")
    at_query = target[rows, frames].astype(np.float64)  # (x, y)
    yx = query[:, 1:3].astype(np.float64)
    off = np.hypot(at_query[:, 0] - yx[:, 1], at_query[:, 1] - yx[:, 0])
    wrong = ~(off <= QUERY_TOLERANCE_PX)
    if wrong.any():
        k = int(np.flatnonzero(wrong)[0])
        swapped = np.hypot(at_query[k, 0] - yx[k, 0], at_query[k, 1] - yx[k, 1])
        hint = (
            "; the query points look like (t, x, y), but Kubric's order is (t, y, x)"
            if swapped <= QUERY_TOLERANCE_PX
            else ""
        )
        raise _bad(
            f"{name}: row {k}'s query point (t, y, x) = ({qt[k]:g}, {yx[k, 0]:g}, {yx[k, 1]:g}) "
            f"is {off[k]:.2f} px from its track at frame {int(frames[k])} "
            f"({at_query[k, 0]:g}, {at_query[k, 1]:g}){hint}"
        )
    return frames


def _checked_tracks(
    name: str,
    target: NDArray[Any],
    occluded: NDArray[np.bool_],
    size: tuple[int, int],
    warnings: list[str],
) -> tuple[NDArray[np.float32], NDArray[np.bool_]]:
    """(x, y) and visibility; visible points must be finite and in the frame (in pixels)."""
    xy = np.asarray(target, dtype=np.float32)
    visible = ~occluded
    w, h = size
    if xy.shape[0] == 0:
        raise _bad(f"{name}: holds no tracks")
    finite = np.asarray(np.isfinite(xy).all(axis=-1), dtype=bool)
    if (visible & ~finite).any():
        k, t = (int(v) for v in np.argwhere(visible & ~finite)[0])
        raise _bad(f"{name}: row {k} is visible at frame {t} but its point is not finite")
    with np.errstate(invalid="ignore"):
        pts = np.where(finite[..., None], xy, 0.0)
        seen = pts[visible]
        if seen.size and max(w, h) > 4 and float(np.abs(seen).max()) <= 1.0:
            raise _bad(
                f"{name}: every visible point lies in [-1, 1]; Kubric tracks must be in pixels "
                f"of the {w}×{h} frames (multiply normalised points by the frame size first)"
            )
        out_x = (pts[..., 0] < -OUTSIDE_TOLERANCE_PX) | (pts[..., 0] > w + OUTSIDE_TOLERANCE_PX)
        out_y = (pts[..., 1] < -OUTSIDE_TOLERANCE_PX) | (pts[..., 1] > h + OUTSIDE_TOLERANCE_PX)
    far = visible & (out_x | out_y)
    if far.any():
        k, t = (int(v) for v in np.argwhere(far)[0])
        x, y = (float(v) for v in xy[k, t])
        raise _bad(
            f"{name}: row {k} is visible at frame {t} at ({x:g}, {y:g}), outside the {w}×{h} frame"
        )
    # Points on the frame's edge (within the tolerance) are clipped in: a worker's click can
    # only be inside the frame.
    edge = visible & (
        (pts[..., 0] < 0) | (pts[..., 0] >= w) | (pts[..., 1] < 0) | (pts[..., 1] >= h)
    )
    if edge.any():
        warnings.append(f"{name}: {int(edge.sum())} visible points on the frame's edge clipped in")
        xy = xy.copy()
        xy[..., 0] = np.where(visible, np.clip(xy[..., 0], 0, np.nextafter(w, 0)), xy[..., 0])
        xy[..., 1] = np.where(visible, np.clip(xy[..., 1], 0, np.nextafter(h, 0)), xy[..., 1])
    return xy, visible


def _source(
    name: str,
    fmt: str,
    source_name: str,
    frames: NDArray[np.uint8],
    target: NDArray[Any],
    occluded: NDArray[np.bool_],
    query_frames: NDArray[np.int64] | None,
    *,
    object_labels: NDArray[np.int64] | None = None,
    masks: NDArray[np.integer[Any]] | None = None,
    fps: float | None = None,
    meta: dict[str, Any] | None = None,
) -> GoldSource:
    warnings: list[str] = []
    size = (int(frames.shape[2]), int(frames.shape[1]))
    xy, visible = _checked_tracks(name, target, occluded, size, warnings)
    n = xy.shape[0]
    if query_frames is None:  # CoTracker: the first visible frame
        never = np.flatnonzero(~visible.any(axis=1))
        if never.size:
            raise _bad(f"{name}: row {int(never[0])} is never visible")
        query_frames = np.argmax(visible, axis=1).astype(np.int64)
    query_xy = xy[np.arange(n), query_frames].astype(np.float32)
    carried, _ = carry_occluded(xy, visible, query_xy)
    if masks is not None and object_labels is None:
        # The object under each query point, as the masks have it there.
        col = np.clip(np.floor(query_xy[:, 0]).astype(np.int64), 0, size[0] - 1)
        row = np.clip(np.floor(query_xy[:, 1]).astype(np.int64), 0, size[1] - 1)
        object_labels = masks[query_frames, row, col].astype(np.int64)
    return GoldSource(
        name=name,
        format=fmt,
        source_name=source_name,
        frames=frames,
        xy=carried,
        visible=visible,
        query_frames=query_frames,
        query_xy=query_xy,
        rows=np.arange(n, dtype=np.int64),
        object_labels=object_labels,
        masks=masks,
        fps=fps,
        meta=meta or {},
        warnings=warnings,
    )


def read_kubric_file(path: Path, name: str | None = None) -> GoldSource:
    """A TAP-Vid-Kubric / MOVi dict as .npz or pickle."""
    fmt = "kubric-npz" if _magic(path).startswith(_ZIP_MAGIC) else "kubric-pickle"
    data = _kubric_dict(path)
    video_name = name or path.stem
    frames = data["video"]
    occluded = data["occluded"]
    query_frames = _check_query(video_name, data["target_points"], occluded, data["query_points"])
    labels = data.get("point_object_ids")
    return _source(
        video_name,
        fmt,
        path.name,
        frames,
        data["target_points"],
        occluded,
        query_frames,
        object_labels=None if labels is None else labels.astype(np.int64),
        masks=data.get("segmentations"),
        fps=MOVI_FPS,
    )


def _checked(path: Path, where: str) -> bytes:
    """The image's bytes once its header shows no decompression bomb (media.images)."""
    try:
        return read_checked(path)
    except OSError:
        return b""  # missing: the caller's "cannot decode" / "missing" message
    except ValueError as exc:
        raise _bad(f"{where}: {exc}") from exc


def _read_frames(files: list[Path], where: str) -> NDArray[np.uint8]:
    out: list[NDArray[np.uint8]] = []
    for p in files:
        bgr = cv2.imdecode(np.frombuffer(_checked(p, where), np.uint8), cv2.IMREAD_COLOR)
        if bgr is None:
            raise _bad(f"{where}: cannot decode {p.name}")
        if out and bgr.shape != out[0].shape:
            raise _bad(f"{where}: {p.name} is {bgr.shape[1]}×{bgr.shape[0]}, unlike the others")
        out.append(np.asarray(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), dtype=np.uint8))
    return np.stack(out)


def _pickled_npy(path: Path) -> object:
    """np.load(path, allow_pickle=True), through the arrays-only unpickler."""
    try:
        with path.open("rb") as f:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                _shape, _fortran, dtype = np.lib.format.read_array_header_1_0(f)
            else:
                _shape, _fortran, dtype = np.lib.format.read_array_header_2_0(f)
            if not dtype.hasobject:
                raise _bad(f"{path.name} holds a {dtype} array, not CoTracker's pickled dict")
            loaded = load_arrays_only(f)
    except InvalidInput:
        raise
    except OSError as exc:
        raise _bad(f"cannot read {path.name}: {exc.strerror or exc}") from exc
    except Exception as exc:
        raise _bad(f"{path.name} is not a CoTracker annotation file: {exc}") from exc
    if isinstance(loaded, np.ndarray) and loaded.dtype.hasobject and loaded.size == 1:
        return loaded.reshape(()).item()
    return loaded


def read_cotracker(seq_dir: Path) -> GoldSource:
    """One CoTracker Kubric sequence: ``<seq>/<seq>.npy`` and ``<seq>/frames/*.png``."""
    name = seq_dir.name
    npy = seq_dir / f"{name}.npy"
    annot = _pickled_npy(npy)
    if not isinstance(annot, dict) or not {"coords", "visibility"} <= set(annot):
        got = sorted(map(str, annot)) if isinstance(annot, dict) else type(annot).__name__
        raise _bad(f"{name}: {npy.name} must hold a dict with 'coords' and 'visibility', got {got}")
    coords, flag = np.asarray(annot["coords"]), np.asarray(annot["visibility"])
    files = sorted(p for p in (seq_dir / "frames").glob("*.png") if p.is_file())
    if not files:
        raise _bad(f"{name}: no PNG frames in {name}/frames/")
    frames = _read_frames(files, name)
    t = len(files)
    if coords.ndim != 3 or coords.shape[1:] != (t, 2) or coords.dtype.kind not in "fiu":
        raise _bad(
            f"{name}: 'coords' must be [N, {t}, 2] numbers, got {coords.dtype} {coords.shape}"
        )
    if flag.shape != coords.shape[:2] or flag.dtype.kind not in "bfiu":
        raise _bad(f"{name}: 'visibility' must be [N, {t}] like 'coords', got {flag.shape}")
    occluded = flag.astype(bool)  # the stored flag means occluded (CoTracker negates it)
    return _source(
        name, "cotracker", f"{name}/{npy.name}", frames, coords, occluded, None, fps=MOVI_FPS
    )


def _read_masks(folder: Path, num_frames: int, where: str) -> NDArray[np.integer[Any]] | None:
    if not folder.is_dir():
        return None
    out = []
    for t in range(num_frames):
        path = folder / f"{t}.png"
        m = cv2.imdecode(np.frombuffer(_checked(path, where), np.uint8), cv2.IMREAD_UNCHANGED)
        if m is None or m.ndim != 2:
            raise _bad(f"{where}: masks/{t}.png is missing or not a single-channel PNG")
        out.append(m)
    return np.stack(out)


def read_synth(folder: Path, name: str | None = None) -> GoldSource:
    """What ``tracklabel synth`` wrote: meta.json, one .npz and masks/."""
    try:
        meta = json.loads((folder / "meta.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise _bad(f"{folder.name}: cannot read meta.json: {exc}") from exc
    if not isinstance(meta, dict):
        raise _bad(f"{folder.name}: meta.json must hold a JSON object")
    npz = sorted(folder.glob("*.npz"))
    if len(npz) != 1:
        raise _bad(f"{folder.name}: expected one .npz next to meta.json, found {len(npz)}")
    src = read_kubric_file(npz[0], name or npz[0].stem)
    masks = _read_masks(folder / "masks", src.num_frames, folder.name)
    if masks is not None and masks.shape[1:] != src.frames.shape[1:3]:
        raise _bad(f"{folder.name}: the masks are not the size of the frames")
    fps = meta.get("fps")
    ok_fps = isinstance(fps, int | float) and not isinstance(fps, bool) and 0 < fps <= 1000
    src.format = "synth"
    src.source_name = f"{folder.name}/{npz[0].name}"
    src.masks = masks if masks is not None else src.masks
    src.fps = float(fps) if ok_fps and isinstance(fps, int | float) else MOVI_FPS
    src.meta = {k: meta[k] for k in ("seed", "generator_version", "stamp") if k in meta}
    return src


def read_gold(path: Path, name: str | None = None) -> list[GoldSource]:
    """Every gold video at ``path`` (a file, a synth output folder, a CoTracker sequence or a
    folder of sequences), checked; ``name`` names a single video (default: the file or folder
    name)."""
    if path.is_dir():
        if (path / "meta.json").is_file():
            return [read_synth(path, name)]
        if (path / f"{path.name}.npy").is_file():
            src = read_cotracker(path)
            return [_renamed(src, name)]
        seqs = sorted(p for p in path.iterdir() if p.is_dir() and (p / f"{p.name}.npy").is_file())
        if seqs:
            if name is not None and len(seqs) > 1:
                raise _bad("a name can only be given to a single video")
            return [_renamed(read_cotracker(p), name) for p in seqs]
        raise _bad(
            f"{path.name} is not a gold video: expected a Kubric .npz or pickle, a "
            "`tracklabel synth` folder (meta.json) or CoTracker's <seq>/<seq>.npy + frames/"
        )
    if not path.is_file():
        raise _bad(f"{path} is not a file or folder")
    magic = _magic(path)
    if magic.startswith(_NPY_MAGIC):
        raise _bad(
            f"{path.name} is a bare .npy: import CoTracker's sequence folder "
            "(<seq>/<seq>.npy with <seq>/frames/) instead"
        )
    return [read_kubric_file(path, name)]


def _renamed(src: GoldSource, name: str | None) -> GoldSource:
    if name is not None:
        src.name = name
    return src
