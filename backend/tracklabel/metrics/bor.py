"""Bounding-box occlusion rate (BOR) from per-frame object label masks (METRICS.md, paper appendix).

A mask is an ``[H, W]`` integer array, 0 = background, any other value = one object. B_i is the
axis-aligned bounding box of object i's pixels, taken as a set of pixels (inclusive edges).

- frame (video-level) BOR = |⋃_{i<j} B_i ∩ B_j| / |⋃_i B_i|: pixels under two or more boxes over
  pixels under at least one;
- object BOR_i = |⋃_{j≠i} B_i ∩ B_j| / |B_i|: the share of B_i that some other box also covers.

Both depend on the boxes only, so they are computed on the grid the boxes' edges cut the frame
into (at most 2K × 2K cells for K boxes, each cell with its area and the number of boxes over
it): the cost per frame is that of finding the boxes, not a pass over a coverage image.
``coverage`` (the per-pixel count) is kept as the plain statement of the definition the tests
check the grid against.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tracklabel.metrics.tapvid import FloatArray, IntArray

FEW_LABELS = 16  # up to this many objects, one comparison pass per object beats a sort


def bounding_boxes(mask: ArrayLike) -> tuple[IntArray, IntArray]:
    """Labels present (sorted) and their boxes ``[K, 4]`` as (y0, x0, y1, x1), inclusive."""
    m = np.asarray(mask)
    if m.ndim != 2:
        raise ValueError(f"a mask must be [H, W], got shape {m.shape}")
    if m.dtype.kind == "u" and m.dtype.itemsize <= 2:  # PNG masks: 8 or 16 bits
        present = np.flatnonzero(np.bincount(m.ravel()))
    else:
        present = np.unique(m)
    labels = present[present != 0].astype(np.int64)
    if len(labels) == 0:
        return labels, np.zeros((0, 4), dtype=np.int64)
    if len(labels) > FEW_LABELS:
        return _boxes_by_sorting(m)
    boxes = np.empty((len(labels), 4), dtype=np.int64)
    for i, label in enumerate(labels):
        hit = m == label
        rows = np.flatnonzero(hit.any(axis=1))
        cols = np.flatnonzero(hit.any(axis=0))
        boxes[i] = rows[0], cols[0], rows[-1], cols[-1]
    return labels, boxes


def _boxes_by_sorting(m: np.ndarray) -> tuple[IntArray, IntArray]:
    ys, xs = np.nonzero(m)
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


def boxes_bor(boxes: IntArray) -> tuple[float, FloatArray]:
    """Frame BOR and the object BORs of ``[K, 4]`` boxes (y0, x0, y1, x1 inclusive), K ≥ 1."""
    y0, x0, y1, x1 = boxes[:, 0], boxes[:, 1], boxes[:, 2] + 1, boxes[:, 3] + 1
    ys = np.unique(np.concatenate([y0, y1]))
    xs = np.unique(np.concatenate([x0, x1]))
    iy0, iy1 = np.searchsorted(ys, y0), np.searchsorted(ys, y1)
    ix0, ix1 = np.searchsorted(xs, x0), np.searchsorted(xs, x1)
    diff = np.zeros((len(ys), len(xs)), dtype=np.int64)
    np.add.at(diff, (iy0, ix0), 1)
    np.add.at(diff, (iy0, ix1), -1)
    np.add.at(diff, (iy1, ix0), -1)
    np.add.at(diff, (iy1, ix1), 1)
    cells = diff.cumsum(axis=0).cumsum(axis=1)[:-1, :-1]  # boxes over each grid cell
    area = np.diff(ys)[:, None] * np.diff(xs)[None, :]
    overlap_area = np.where(cells >= 2, area, 0)
    union = int(area[cells >= 1].sum())
    # Integral of the overlap area over the grid: the overlap inside any box in O(1).
    integral = np.zeros((len(ys), len(xs)), dtype=np.int64)
    integral[1:, 1:] = overlap_area.cumsum(axis=0).cumsum(axis=1)
    inside = integral[iy1, ix1] - integral[iy0, ix1] - integral[iy1, ix0] + integral[iy0, ix0]
    box_area = (y1 - y0) * (x1 - x0)
    return int(overlap_area.sum()) / union, inside / box_area


def frame_bor(mask: ArrayLike) -> FrameBor:
    m = np.asarray(mask)
    labels, boxes = bounding_boxes(m)
    if len(labels) == 0:
        return FrameBor(labels, None, np.zeros(0))
    value, objects = boxes_bor(boxes)
    return FrameBor(labels, value, objects)


@dataclass(frozen=True)
class VideoBor:
    """BOR of one video: frame BOR averaged over frames with objects; object BOR averaged over all
    (frame, object) occurrences. None when no frame has an object."""

    video_bor: float | None
    object_bor: float | None
    objects: int  # distinct labels over all frames
    frames: int


FrameBoxes = tuple[IntArray, IntArray]  # a frame's labels (sorted) and their boxes, as above


def video_bor(masks: Iterable[ArrayLike]) -> VideoBor:
    return video_bor_of_boxes(bounding_boxes(mask) for mask in masks)


def video_bor_of_boxes(per_frame: Iterable[FrameBoxes]) -> VideoBor:
    """``video_bor`` from each frame's boxes (e.g. those stored when the masks were imported)."""
    frame_values: list[float] = []
    object_sum = 0.0
    object_count = 0
    labels: set[int] = set()
    frames = 0
    for frame_labels, boxes in per_frame:
        n_objects = len(frame_labels)
        frames += 1
        if n_objects == 0:
            continue
        labels.update(int(v) for v in frame_labels)
        value, objects = boxes_bor(boxes)
        frame_values.append(value)
        object_sum += float(objects.sum())
        object_count += len(objects)
    return VideoBor(
        video_bor=float(np.mean(frame_values)) if frame_values else None,
        object_bor=object_sum / object_count if object_count else None,
        objects=len(labels),
        frames=frames,
    )
