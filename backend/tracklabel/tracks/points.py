"""The stored form of a revision's points: float32 little-endian, T × (x, y, visible)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def decode(blob: bytes, num_frames: int) -> npt.NDArray[np.float32]:
    points = np.frombuffer(blob, dtype="<f4")
    if points.size != num_frames * 3:
        raise ValueError(f"revision holds {points.size} values, expected {num_frames} × 3")
    return points.reshape(num_frames, 3).astype(np.float32)


def encode(points: npt.ArrayLike) -> bytes:
    arr = np.asarray(points, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError("points must be T × 3 (x, y, visible)")
    return arr.astype("<f4").tobytes()
