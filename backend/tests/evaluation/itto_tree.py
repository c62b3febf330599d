"""Writing tiny ITTO-layout trees and prediction directories for the evaluation tests."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

FILE_OF_KIND = {
    "gradient": "gradient",
    "random": "random",
    "manual": "random",
    "background": "background",
}


def write_video(
    root: Path,
    name: str,
    tracks: np.ndarray,
    visible: np.ndarray,
    kinds: Sequence[str],
    *,
    width: int,
    height: int,
    object_ids: Sequence[int | None] | None = None,
    query_frames: Sequence[int | None] | None = None,
    sidecar: bool = True,
    metadata: bool = True,
    marker: bool = True,
) -> None:
    """Tracks must be in the concatenated order (gradient, random/manual, background).

    A query frame of None writes no column-3 marker for that track (without a sidecar the reader
    then falls back to the first visible frame).
    """
    n, t = visible.shape
    data = np.zeros((n, t, 4), dtype=np.float32)
    data[..., :2] = tracks
    data[..., 2] = visible
    q = list(query_frames) if query_frames is not None else [int(np.argmax(v)) for v in visible]
    if marker:
        for i, qf in enumerate(q):
            if qf is not None:
                data[i, qf, 3] = 1.0
    directory = root / "annotations" / name
    directory.mkdir(parents=True)
    files = [FILE_OF_KIND[k] for k in kinds]
    for kind in ("gradient", "random", "background"):
        rows = [i for i, f in enumerate(files) if f == kind]
        if rows:
            np.save(directory / f"{name}_{kind}.npy", data[rows])
    if sidecar:
        ids = list(object_ids) if object_ids is not None else [None] * n
        # "row" is the track's row in its own kind's file (FORMATS.md).
        rows = [files[:i].count(f) for i, f in enumerate(files)]
        entries = [
            {"kind": k, "row": r, "track_id": f"{name}-{i}", "object_id": o, "query_frame": qf}
            for i, (k, r, o, qf) in enumerate(zip(kinds, rows, ids, q, strict=True))
        ]
        doc = {"video": name, "width": width, "height": height, "num_frames": t, "tracks": entries}
        (directory / f"{name}_tracks.json").write_text(json.dumps(doc))
    if metadata:
        (root / "metadata").mkdir(exist_ok=True)
        meta = {"fps": 24, "width": width, "height": height, "num_frames": t}
        (root / "metadata" / f"{name}.json").write_text(json.dumps(meta))


def write_prediction(directory: Path, name: str, tracks: np.ndarray, **flags: np.ndarray) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, Any] = {"tracks": np.asarray(tracks, dtype=np.float32), **flags}
    np.savez(directory / f"{name}.npz", **arrays)
