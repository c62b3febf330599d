"""Bringing a gold video to the frame size of the real videos it is mixed with.

A MOVi video is 256×256; real videos are rarely square, and a worker who sees a 256×256 video
among 854×480 ones has found the gold. ``fit_to_size`` scales the video isotropically until it
covers the target size and crops the centre, like a "cover" fit. Tracks follow exactly: in the
raster convention (FORMATS.md) OpenCV's resize maps continuous coordinates by x' = x · W'/W, so
positions are scaled and shifted by the crop, and points that leave the crop become occluded
(out of frame). Tracks whose query point leaves the crop are dropped. Pure: numpy and OpenCV.

Upscaling cannot add detail: a 256×256 video shown at 854×480 is softer than a real one. Gold
made at the right size (``tracklabel synth --size``, ``tracklabel kubric-render --size``) has
no such tell.
"""

from __future__ import annotations

import cv2
import numpy as np

from tracklabel.errors import InvalidInput
from tracklabel.export.arrays import carry_occluded
from tracklabel.gold.kubric import GoldSource

MAX_SIDE = 4096


def fit_to_size(src: GoldSource, width: int, height: int) -> GoldSource:
    if not (16 <= width <= MAX_SIDE and 16 <= height <= MAX_SIDE):
        raise InvalidInput(f"the gold size must be 16..{MAX_SIDE} px a side, got {width}×{height}")
    w, h = src.size
    if (w, h) == (width, height):
        return src
    s = max(width / w, height / h)
    rw, rh = max(width, round(w * s)), max(height, round(h * s))
    sx, sy = rw / w, rh / h
    x0, y0 = (rw - width) // 2, (rh - height) // 2
    interp = cv2.INTER_AREA if s < 1 else cv2.INTER_CUBIC
    frames = np.stack(
        [
            cv2.resize(f, (rw, rh), interpolation=interp)[y0 : y0 + height, x0 : x0 + width]
            for f in src.frames
        ]
    )
    masks = None
    if src.masks is not None:
        masks = np.stack(
            [
                cv2.resize(m, (rw, rh), interpolation=cv2.INTER_NEAREST)[
                    y0 : y0 + height, x0 : x0 + width
                ]
                for m in src.masks
            ]
        )
    shift = np.array([x0, y0], np.float64)
    scale = np.array([sx, sy], np.float64)
    xy = src.xy.astype(np.float64) * scale - shift
    query_xy = src.query_xy.astype(np.float64) * scale - shift

    def inside(p: np.ndarray) -> np.ndarray:
        return (p[..., 0] >= 0) & (p[..., 0] < width) & (p[..., 1] >= 0) & (p[..., 1] < height)

    keep = np.flatnonzero(inside(query_xy))
    visible = src.visible[keep] & inside(xy[keep])
    qxy = query_xy[keep].astype(np.float32)
    carried, _ = carry_occluded(xy[keep], visible, qxy)
    dropped = len(src.rows) - len(keep)
    warnings = list(src.warnings)
    if dropped:
        warnings.append(
            f"{src.name}: {dropped} tracks queried outside the {width}×{height} crop left out"
        )
    if not len(keep):
        raise InvalidInput(f"{src.name}: no track is queried inside the {width}×{height} crop")
    return GoldSource(
        name=src.name,
        format=src.format,
        source_name=src.source_name,
        frames=frames,
        xy=carried,
        visible=visible,
        query_frames=src.query_frames[keep],
        query_xy=qxy,
        rows=src.rows[keep],
        object_labels=None if src.object_labels is None else src.object_labels[keep],
        masks=masks,
        fps=src.fps,
        meta={**src.meta, "resampled": {"from": [w, h], "scale": [sx, sy], "crop": [x0, y0]}},
        warnings=warnings,
    )
