"""Bounding-box occlusion rate (BOR) from per-frame object label masks (METRICS.md, paper appendix).

A mask is an ``[H, W]`` integer array, 0 = background, any other value = one object. B_i is the
axis-aligned bounding box of object i's pixels, taken as a set of pixels (inclusive edges).

- frame (video-level) BOR = |⋃_{i<j} B_i ∩ B_j| / |⋃_i B_i|: pixels under two or more boxes over
  pixels under at least one;
- object BOR_i = |⋃_{j≠i} B_i ∩ B_j| / |B_i|: the share of B_i that some other box also covers.

Both come from one coverage-count image (a 2-D difference array), so the cost per frame is a few
passes over the image whatever the number of objects.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tracklabel.metrics.tapvid import FloatArray, IntArray


def bounding_boxes(mask: ArrayLike) -> tuple[IntArray, IntArray]:
    """Labels present (sorted) and their boxes ``[K, 4]`` as (y0, x0, y1, x1), inclusive."""
    m = np.asarray(mask)
    if m.ndim != 2:
        raise ValueError(f"a mask must be [H, W], got shape {m.shape}")
    ys, xs = np.nonzero(m)
    if len(ys) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros((0, 4), dtype=np.int64)
    labels, index = np.unique(m[ys, xs], return_inverse=True)
    k = len(labels)
    boxes = np.empty((k, 4), dtype=np.int64)
    boxes[:, 0] = np.iinfo(np.int64).max
    boxes[:, 1] = np.iinfo(np.int64).max
    boxes[:, 2] = -1
    boxes[:, 3] = -1
    np.minimum.at(boxes[:, 0], index, ys)
    np.minimum.at(boxes[:, 1], index, xs)
    np.maximum.at(boxes[:, 2], index, ys)
    np.maximum.at(boxes[:, 3], index, xs)
    return labels.astype(np.int64), boxes


def coverage(boxes: IntArray, height: int, width: int) -> IntArray:
    """Number of boxes covering each pixel, ``[H, W]``."""
    diff = np.zeros((height + 1, width + 1), dtype=np.int64)
    y0, x0, y1, x1 = boxes[:, 0], boxes[:, 1], boxes[:, 2] + 1, boxes[:, 3] + 1
    np.add.at(diff, (y0, x0), 1)
    np.add.at(diff, (y0, x1), -1)
    np.add.at(diff, (y1, x0), -1)
    np.add.at(diff, (y1, x1), 1)
    cov: IntArray = diff.cumsum(axis=0).cumsum(axis=1)[:height, :width]
    return cov


@dataclass(frozen=True)
class FrameBor:
    labels: IntArray
    frame_bor: float | None  # None when the frame has no object
    object_bor: FloatArray  # one value per label


def frame_bor(mask: ArrayLike) -> FrameBor:
    m = np.asarray(mask)
    labels, boxes = bounding_boxes(m)
    if len(labels) == 0:
        return FrameBor(labels, None, np.zeros(0))
    cov = coverage(boxes, m.shape[0], m.shape[1])
    overlap = cov >= 2
    union = int(np.count_nonzero(cov))
    # Integral image of the overlap: sum over any box in O(1).
    integral = np.zeros((m.shape[0] + 1, m.shape[1] + 1), dtype=np.int64)
    integral[1:, 1:] = overlap.cumsum(axis=0).cumsum(axis=1)
    y0, x0, y1, x1 = boxes[:, 0], boxes[:, 1], boxes[:, 2] + 1, boxes[:, 3] + 1
    inside = integral[y1, x1] - integral[y0, x1] - integral[y1, x0] + integral[y0, x0]
    area = (y1 - y0) * (x1 - x0)
    return FrameBor(labels, int(np.count_nonzero(overlap)) / union, inside / area)


@dataclass(frozen=True)
class VideoBor:
    """BOR of one video: frame BOR averaged over frames with objects; object BOR averaged over all
    (frame, object) occurrences. None when no frame has an object."""

    video_bor: float | None
    object_bor: float | None
    objects: int  # distinct labels over all frames
    frames: int


def video_bor(masks: Iterable[ArrayLike]) -> VideoBor:
    frame_values: list[float] = []
    object_sum = 0.0
    object_count = 0
    labels: set[int] = set()
    frames = 0
    for mask in masks:
        frames += 1
        fb = frame_bor(mask)
        labels.update(int(v) for v in fb.labels)
        if fb.frame_bor is not None:
            frame_values.append(fb.frame_bor)
        object_sum += float(fb.object_bor.sum())
        object_count += len(fb.object_bor)
    return VideoBor(
        video_bor=float(np.mean(frame_values)) if frame_values else None,
        object_bor=object_sum / object_count if object_count else None,
        objects=len(labels),
        frames=frames,
    )
