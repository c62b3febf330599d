"""The stored form of a revision's points: float32 little-endian, T × (x, y, visible)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def decode_points(blob: bytes, num_frames: int) -> NDArray[np.float32]:
    """A revision's points blob as float32 [T, 3]; raises ValueError if the size is wrong."""
    expected = num_frames * 3 * 4
    if len(blob) != expected:
        raise ValueError(
            f"{len(blob)} bytes of points, expected {expected} for {num_frames} frames"
        )
    return np.frombuffer(blob, dtype="<f4").reshape(num_frames, 3).astype(np.float32)


def encode_points(xy: NDArray[np.floating], visible: NDArray[np.bool_]) -> bytes:
    """float32 [T, 3] little endian, as TrackRevision.points stores them."""
    out = np.empty((len(visible), 3), dtype="<f4")
    out[:, :2] = xy
    out[:, 2] = visible
    return out.tobytes()
