"""BOR on hand-drawn boxes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracklabel.metrics.bor import (
    _boxes_by_sorting,
    bounding_boxes,
    boxes_bor,
    coverage,
    frame_bor,
    video_bor,
)


def two_box_mask() -> np.ndarray:
    """Object 1 spans rows/cols 0-3, object 2 rows/cols 2-5: each box 16 px, overlap 2×2."""
    mask = np.zeros((10, 10), dtype=np.uint8)
    mask[0, 0] = mask[3, 3] = 1  # two pixels are enough to span the box
    mask[2, 2] = mask[5, 5] = 2  # (2, 2) lies inside box 1 but belongs to object 2
    return mask


def test_bounding_boxes_and_coverage():
    labels, boxes = bounding_boxes(two_box_mask())
    assert labels.tolist() == [1, 2]
    assert boxes.tolist() == [[0, 0, 3, 3], [2, 2, 5, 5]]
    cov = coverage(boxes, 10, 10)
    assert cov.sum() == 32 and (cov == 2).sum() == 4 and cov[9, 9] == 0


def test_two_overlapping_boxes():
    fb = frame_bor(two_box_mask())
    assert fb.frame_bor == pytest.approx(4 / 28)  # overlap / (16 + 16 − 4)
    np.testing.assert_allclose(fb.object_bor, [4 / 16, 4 / 16])


def test_triple_overlap_counts_once():
    # Boxes over rows 0-3: A cols 0-3, B cols 2-5, C cols 3-7 (col 3 under all three).
    mask = np.zeros((6, 8), dtype=np.int32)
    for label, pixels in {
        10: [(0, 0), (3, 1), (1, 3)],
        20: [(0, 2), (3, 5)],
        30: [(0, 7), (3, 3)],
    }.items():
        for y, x in pixels:
            mask[y, x] = label
    labels, boxes = bounding_boxes(mask)
    assert labels.tolist() == [10, 20, 30]
    assert boxes.tolist() == [[0, 0, 3, 3], [0, 2, 3, 5], [0, 3, 3, 7]]
    fb = frame_bor(mask)
    # Under ≥ 2 boxes: cols 2-5 × 4 rows = 16 px, counted once; union cols 0-7 × 4 rows = 32.
    assert fb.frame_bor == pytest.approx(16 / 32)
    # A: cols 2-3 of its 4 overlapped; B: all 4; C: cols 3-5 of 5.
    np.testing.assert_allclose(fb.object_bor, [2 / 4, 4 / 4, 3 / 5])


def test_single_and_empty_frames():
    single = np.zeros((4, 4), dtype=np.uint8)
    single[1:3, 1:3] = 5
    fb = frame_bor(single)
    assert fb.frame_bor == 0.0 and fb.object_bor.tolist() == [0.0]
    empty = frame_bor(np.zeros((4, 4), dtype=np.uint8))
    assert empty.frame_bor is None and len(empty.object_bor) == 0


def test_video_bor_averages_frames_and_occurrences():
    single = np.zeros((10, 10), dtype=np.uint8)
    single[7:9, 7:9] = 3
    vb = video_bor([two_box_mask(), np.zeros((10, 10), np.uint8), single])
    assert vb.video_bor == pytest.approx((4 / 28 + 0.0) / 2)  # the empty frame is skipped
    assert vb.object_bor == pytest.approx((0.25 + 0.25 + 0.0) / 3)
    assert vb.objects == 3 and vb.frames == 3
    none = video_bor([np.zeros((3, 3), np.uint8)])
    assert none.video_bor is None and none.object_bor is None and none.objects == 0
    with pytest.raises(ValueError):
        frame_bor(np.zeros((2, 2, 3)))


def _pixel_bor(boxes: np.ndarray, height: int, width: int) -> tuple[float, list[float]]:
    """The definition, pixel by pixel: the coverage image and a mask per box."""
    cov = coverage(boxes, height, width)
    overlap = cov >= 2
    per_box = []
    for y0, x0, y1, x1 in boxes:
        inside = overlap[y0 : y1 + 1, x0 : x1 + 1]
        per_box.append(float(inside.sum()) / inside.size)
    return float(overlap.sum()) / float((cov >= 1).sum()), per_box


@settings(max_examples=300, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 39), st.integers(0, 39), st.integers(0, 39), st.integers(0, 39)),
        min_size=1,
        max_size=8,
    )
)
def test_the_grid_equals_the_pixel_definition(corners: list[tuple[int, int, int, int]]) -> None:
    boxes = np.array(
        [[min(a, c), min(b, d), max(a, c), max(b, d)] for a, b, c, d in corners], dtype=np.int64
    )
    value, objects = boxes_bor(boxes)
    expected, expected_objects = _pixel_bor(boxes, 40, 40)
    assert value == pytest.approx(expected, abs=1e-12)
    assert objects.tolist() == pytest.approx(expected_objects, abs=1e-12)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 30),
    st.sampled_from([np.uint8, np.uint16, np.int32]),
    st.integers(0, 2**32 - 1),
)
def test_boxes_by_label_equal_boxes_by_sorting(labels: int, dtype: type, seed: int) -> None:
    # Few labels: one pass per label; many (> 16): the sort. Both must give the same boxes.
    rng = np.random.default_rng(seed)
    mask = np.zeros((30, 40), dtype=dtype)
    for label in rng.choice(np.arange(1, 300), size=labels, replace=False):
        y, x = rng.integers(0, 30), rng.integers(0, 40)
        mask[y : y + rng.integers(1, 6), x : x + rng.integers(1, 6)] = label % 250 + 1
    got_labels, got = bounding_boxes(mask)
    want_labels, want = _boxes_by_sorting(mask)
    assert got_labels.tolist() == want_labels.tolist()
    assert got.tolist() == want.tolist()
