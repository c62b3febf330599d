"""The stored form of a revision's points: float32 little-endian, T × (x, y, visible)."""

from __future__ import annotations

import math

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


def validate_points(
    points: list[tuple[float | None, float | None, bool]],
    num_frames: int,
    width: int,
    height: int,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """A client's track (one (x, y, visible) per frame) as positions and visibility.

    Every frame needs an entry. A visible point lies inside the frame (0 <= x < W, 0 <= y < H).
    A hidden point keeps a position inside the frame, or none (x, y null): it then takes the
    last known position, as FORMATS.md asks of occluded frames (the first visible one before
    any). Raises ValueError naming the first bad frame.
    """
    if len(points) != num_frames:
        raise ValueError(f"{len(points)} points for a {num_frames}-frame video: one per frame")
    xy = np.empty((num_frames, 2), np.float64)
    visible = np.empty(num_frames, np.bool_)
    missing: list[int] = []
    for t, (x, y, v) in enumerate(points):
        visible[t] = bool(v)
        if x is None or y is None:
            if v:
                raise ValueError(f"frame {t}: a visible point needs x and y")
            missing.append(t)
            continue
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ValueError(f"frame {t}: x and y must be finite numbers")
        if not (0 <= x < width and 0 <= y < height):
            raise ValueError(f"frame {t}: ({x}, {y}) is outside the {width}×{height} frame")
        xy[t] = (x, y)
    if missing:
        missing_set = set(missing)
        known = [t for t in range(num_frames) if t not in missing_set]
        if not known:
            raise ValueError("a track needs at least one position")
        fill = xy[known[0]]
        for t in range(num_frames):
            if t in missing_set:
                xy[t] = fill
            else:
                fill = xy[t]
    return xy, visible
