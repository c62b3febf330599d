"""Track arrays as the export formats want them (FORMATS.md). Pure numpy, no database.

A stored revision is float32 [T, 3] (x, y, visible). Exported positions of frames that are not
visible carry the last known position, or the query point before any, so that no file holds a
NaN and no reader sees a made-up position jump. "Known" means visible *and* finite: a visible
flag without a finite position (which no editor should write) is exported as occluded rather
than as a point at NaN.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Float32Array = NDArray[np.float32]
BoolArray = NDArray[np.bool_]


def carry_occluded(
    xy: NDArray[np.floating], visible: NDArray[np.bool_], query_xy: NDArray[np.floating]
) -> tuple[Float32Array, BoolArray]:
    """Tracks ``xy`` [N, T, 2] with ``visible`` [N, T] and ``query_xy`` [N, 2] → positions
    where every non-visible frame holds the last visible position before it (the query point
    before the first visible frame), and the visibility actually exported."""
    pts = np.asarray(xy, dtype=np.float32)
    known = np.asarray(visible, dtype=bool) & np.isfinite(pts).all(axis=-1)
    n, t = known.shape
    index = np.where(known, np.arange(t), -1)
    last = np.maximum.accumulate(index, axis=1)
    rows = np.arange(n)[:, None]
    carried = pts[rows, np.maximum(last, 0)]
    fallback = np.broadcast_to(np.asarray(query_xy, dtype=np.float32)[:, None, :], carried.shape)
    out = np.where((last >= 0)[..., None], carried, fallback).astype(np.float32)
    return out, known


def itto_array(xy: Float32Array, visible: BoolArray, query_frames: Sequence[int]) -> Float32Array:
    """float32 [N, T, 4]: x, y, visibility (1/0), and 1.0 at the query frame (0 elsewhere)."""
    n, t = visible.shape
    out = np.zeros((n, t, 4), dtype=np.float32)
    out[..., :2] = xy
    out[..., 2] = visible
    if n:
        out[np.arange(n), np.asarray(query_frames, dtype=np.int64), 3] = 1.0
    return out


def tapvid_points(xy: Float32Array, width: int, height: int) -> Float32Array:
    """Positions normalised to [0, 1] by (W, H), as the TAP-Vid pickle stores them."""
    scale = np.array([width, height], dtype=np.float32)
    out: Float32Array = (np.asarray(xy, dtype=np.float32) / scale).astype(np.float32)
    return out
