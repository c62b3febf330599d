"""Write a synthetic video to disk, and read Kubric point-track files (FORMATS.md)."""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from tracklabel.npyfiles import load_npz
from tracklabel.safe_pickle import load_arrays_only
from tracklabel.synth.generate import GENERATOR_VERSION, SynthVideo

REQUIRED_KEYS = ("video", "target_points", "occluded", "query_points")
_ZIP_MAGIC = b"PK\x03\x04"
# zlib level 1 (lossless at any level): encoding a frame takes half the time of level 3.
_PNG_FLAGS = [cv2.IMWRITE_PNG_COMPRESSION, 1]


@dataclass(frozen=True)
class SynthPaths:
    root: Path
    frames_dir: Path
    masks_dir: Path
    npz: Path
    meta: Path


def _write_png(path: Path, image: NDArray[np.uint8]) -> None:
    if not cv2.imwrite(str(path), image, _PNG_FLAGS):
        raise OSError(f"could not write {path}")


def save_npz(path: Path, arrays: dict[str, NDArray[Any]]) -> None:
    """np.savez_compressed at zlib level 1: two thirds of the time, files 3% larger."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as zf:
        for key, array in arrays.items():
            with zf.open(f"{key}.npy", "w", force_zip64=True) as f:
                np.lib.format.write_array(f, np.ascontiguousarray(array), allow_pickle=False)


def _remove_stale(folder: Path, num_frames: int) -> None:
    """Drop <t>.png files left by a longer video: readers take every integer stem as a frame."""
    for path in folder.glob("*.png"):
        if path.stem.isdigit() and int(path.stem) >= num_frames:
            path.unlink()


def write_synthetic(video: SynthVideo, out_dir: Path, name: str = "synth") -> SynthPaths:
    """frames/<t>.png (RGB), masks/<t>.png (object id), <name>.npz (Kubric keys) and meta.json.

    Writing over an earlier output replaces it, frames beyond this video's length included.
    """
    if not name or Path(name).name != name or name.startswith("."):
        raise ValueError(f"name must be a plain file name, got {name!r}")
    out_dir = Path(out_dir)
    paths = SynthPaths(
        root=out_dir,
        frames_dir=out_dir / "frames",
        masks_dir=out_dir / "masks",
        npz=out_dir / f"{name}.npz",
        meta=out_dir / "meta.json",
    )
    paths.frames_dir.mkdir(parents=True, exist_ok=True)
    paths.masks_dir.mkdir(parents=True, exist_ok=True)
    for folder in (paths.frames_dir, paths.masks_dir):
        _remove_stale(folder, video.num_frames)
    for t in range(video.num_frames):
        _write_png(paths.frames_dir / f"{t}.png", np.ascontiguousarray(video.frames[t, ..., ::-1]))
        _write_png(paths.masks_dir / f"{t}.png", video.masks[t])
    arrays: dict[str, NDArray[Any]] = {
        "video": video.frames,
        "target_points": video.target_points,
        "occluded": video.occluded,
        "query_points": video.query_points,
        "point_object_ids": video.point_object_ids,
    }
    save_npz(paths.npz, arrays)
    meta = {
        "seed": video.seed,
        "generator_version": GENERATOR_VERSION,
        "fps": video.fps,
        "width": video.width,
        "height": video.height,
        "num_frames": video.num_frames,
        "num_objects": video.num_objects,
        "num_points": int(video.target_points.shape[0]),
        "stamp": video.stamp_rect is not None,
    }
    paths.meta.write_text(json.dumps(meta, indent=2) + "\n")
    return paths


def _as_uint8_video(video: NDArray[Any]) -> NDArray[np.uint8]:
    if video.dtype == np.uint8:
        return video
    if not np.issubdtype(video.dtype, np.floating):
        raise ValueError(f"video must be uint8 or float in [-1, 1], got dtype {video.dtype}")
    if video.size and (video.min() < -1.0 - 1e-6 or video.max() > 1.0 + 1e-6):
        raise ValueError("a float video must hold values in [-1, 1]")
    return np.clip(np.rint((video.astype(np.float64) + 1.0) * 127.5), 0, 255).astype(np.uint8)


def _validated(data: dict[str, Any], source: Path) -> dict[str, NDArray[Any]]:
    missing = [key for key in REQUIRED_KEYS if key not in data]
    if missing:
        raise ValueError(f"{source}: missing Kubric key(s) {', '.join(missing)}")
    video = _as_uint8_video(np.asarray(data["video"]))
    points = np.asarray(data["target_points"], np.float32)
    occluded = np.asarray(data["occluded"]).astype(bool)
    query = np.asarray(data["query_points"], np.float32)
    if video.ndim != 4 or video.shape[3] != 3:
        raise ValueError(f"{source}: video must be [T, H, W, 3], got {video.shape}")
    num_frames = video.shape[0]
    if points.ndim != 3 or points.shape[1:] != (num_frames, 2):
        raise ValueError(
            f"{source}: target_points must be [N, {num_frames}, 2], got {points.shape}"
        )
    n = points.shape[0]
    if occluded.shape != (n, num_frames):
        raise ValueError(f"{source}: occluded must be [{n}, {num_frames}], got {occluded.shape}")
    if query.shape != (n, 3):
        raise ValueError(f"{source}: query_points must be [{n}, 3] (t, y, x), got {query.shape}")
    out: dict[str, NDArray[Any]] = {
        "video": video,
        "target_points": points,
        "occluded": occluded,
        "query_points": query,
    }
    if "point_object_ids" in data:
        ids = np.asarray(data["point_object_ids"]).astype(np.int32)
        if ids.shape != (n,):
            raise ValueError(f"{source}: point_object_ids must be [{n}], got {ids.shape}")
        out["point_object_ids"] = ids
    if "segmentations" in data:
        seg = np.asarray(data["segmentations"])
        if seg.ndim == 4 and seg.shape[3] == 1:
            seg = seg[..., 0]
        if seg.shape != video.shape[:3] or seg.dtype.kind not in "iub":
            raise ValueError(
                f"{source}: segmentations must be integer [{num_frames}, H, W] like the video, "
                f"got {seg.dtype} {seg.shape}"
            )
        out["segmentations"] = seg
    return out


def load_kubric_npz(path: Path) -> dict[str, NDArray[Any]]:
    """Read Kubric point tracks from an .npz or a pickle of the same dict; video comes back uint8.

    Pickles go through the arrays-only unpickler (``tracklabel.safe_pickle``): one that names
    anything but numpy's array globals raises before anything in it runs. ``segmentations``
    ([T, H, W] or [T, H, W, 1] object ids), when present, is passed through.
    """
    path = Path(path)
    with path.open("rb") as f:
        is_zip = f.read(len(_ZIP_MAGIC)) == _ZIP_MAGIC
    if is_zip:
        data: dict[str, Any] = load_npz(path)  # ArrayFileError is a ValueError
    else:
        with path.open("rb") as f:
            loaded = load_arrays_only(f)
        if not isinstance(loaded, dict):
            raise ValueError(f"{path}: expected a pickled dict, got {type(loaded).__name__}")
        data = loaded
    return _validated(data, path)
