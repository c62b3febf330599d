"""Per-object area, bbox, centroid, and the moving/stationary rule."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracklabel.queries.masks import (
    frame_object_stats,
    is_moving,
    moving_objects,
    object_stats,
)


def square(h, w, oid, x0, y0, size, dtype=np.uint8):
    mask = np.zeros((h, w), dtype)
    mask[y0 : y0 + size, x0 : x0 + size] = oid
    return mask


def test_hand_made_frame():
    mask = np.zeros((5, 8), np.uint8)
    mask[1:3, 2:5] = 4  # 2 rows x 3 cols
    mask[4, 7] = 9
    stats = frame_object_stats(mask)
    assert sorted(stats) == [4, 9]
    assert stats[4].area == 6
    assert stats[4].bbox == (2, 1, 5, 3)  # x0, y0, x1, y1, exclusive ends
    assert stats[4].centroid == (3.5, 2.0)  # pixel centres: cols 2..4 -> 2.5..4.5, rows -> 1.5..2.5
    assert stats[9].bbox == (7, 4, 8, 5)
    assert stats[9].centroid == (7.5, 4.5)


def test_large_ids_use_the_sorting_path():
    mask = np.zeros((3, 3), np.int64)
    mask[0, 0], mask[2, 2] = 10**9, 70000
    stats = frame_object_stats(mask)
    assert sorted(stats) == [70000, 10**9]
    assert stats[10**9].centroid == (0.5, 0.5)


def test_rejects_bad_masks():
    with pytest.raises(ValueError):
        frame_object_stats(np.zeros((2, 2), np.float32))
    with pytest.raises(ValueError):
        frame_object_stats(np.full((2, 2), -1, np.int32))
    with pytest.raises(ValueError, match="frame 1"):
        object_stats([np.zeros((2, 2), np.uint8), np.zeros((3, 2), np.uint8)])


def test_absent_frames_recorded():
    masks = [square(10, 10, 0, 0, 0, 2), square(10, 10, 3, 1, 1, 2), square(10, 10, 0, 0, 0, 1)]
    stats = object_stats(iter(masks))
    s = stats[3]
    assert s.num_frames == 3
    assert s.first_frame == 1
    assert s.present.tolist() == [False, True, False]
    assert s.area.tolist() == [0, 4, 0]
    assert s.bbox[0].tolist() == [-1, -1, -1, -1]
    assert np.isnan(s.centroid[0]).all()
    assert s.at(0) is None
    assert s.at(1).bbox == (1, 1, 3, 3)
    assert s.at(1).centroid == (2.0, 2.0)


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    h=st.integers(1, 30),
    w=st.integers(1, 30),
    n_ids=st.integers(1, 6),
    wide=st.booleans(),
)
def test_matches_brute_force(seed, h, w, n_ids, wide):
    rng = np.random.default_rng(seed)
    pool = rng.choice(70000 if wide else 255, n_ids, replace=False) + 1
    labels = np.concatenate([[0], pool])
    mask = labels[rng.integers(0, n_ids + 1, (h, w))].astype(np.int64 if wide else np.uint8)
    stats = frame_object_stats(mask)
    assert sorted(stats) == sorted(int(v) for v in np.unique(mask) if v != 0)
    for oid, s in stats.items():
        ii, jj = np.nonzero(mask == oid)
        assert s.area == ii.size
        assert s.bbox == (jj.min(), ii.min(), jj.max() + 1, ii.max() + 1)
        assert s.centroid == pytest.approx((jj.mean() + 0.5, ii.mean() + 0.5), abs=1e-9)


def track(h, w, positions, size=2):
    """A square object 1 at the given (x0, y0) per frame (None = absent)."""
    masks = [
        np.zeros((h, w), np.uint8) if p is None else square(h, w, 1, p[0], p[1], size)
        for p in positions
    ]
    return object_stats(masks)[1]


# A 3000x4000 frame has a diagonal of exactly 5000 px: the threshold is 5.0 px.
W, H = 3000, 4000


@pytest.mark.parametrize(
    ("positions", "moving"),
    [
        ([(10, 10), (13, 14)], False),  # exactly 5 px: not more than the threshold
        ([(10, 10), (16, 10)], True),  # 6 px
        ([(10, 10), (15, 10)], False),  # 5 px along x
        ([(10, 10), (10, 10), (10, 16)], True),  # moves at a later frame
        ([(10, 10), (20, 10), (10, 10)], True),  # moves and comes back: it did travel
        ([None, None, (10, 10), (10, 12)], False),  # appears late, 2 px from where it appeared
        ([None, (10, 10), None, (10, 16)], True),  # 6 px across an absent frame
        ([(10, 10), None, None], False),  # present once: cannot travel
        ([None, (40, 40), (41, 41), (42, 42), (43, 43)], False),  # 3*sqrt(2) = 4.24 px from start
        ([None, (40, 40), (41, 41), (42, 42), (44, 44)], True),  # 4*sqrt(2) = 5.66 px
    ],
)
def test_moving_rule(positions, moving):
    assert 0.001 * math.hypot(W, H) == 5.0
    assert is_moving(track(100, 100, positions), W, H) is moving


def test_jitter_below_threshold_relative_to_first_appearance():
    # Small steps that drift: measured from the first appearance, not frame to frame.
    positions = [(10 + t, 10) for t in range(7)]  # 1 px per frame, 6 px in total
    assert is_moving(track(100, 100, positions), W, H)
    assert not is_moving(track(100, 100, positions[:6]), W, H)  # 5 px in total


def test_threshold_parameter_and_moving_objects():
    masks = []
    for t in range(3):
        m = square(20, 20, 1, 0, 0, 4)
        m[10:14, 10 + t : 14 + t] = 2
        masks.append(m)
    stats = object_stats(masks)
    # Diagonal of 20x20 = 28.28 px; object 2 travels 2 px = 7.07% of it.
    assert moving_objects(stats, 20, 20) == {2}
    assert moving_objects(stats, 20, 20, threshold=0.08) == frozenset()
    assert moving_objects(stats, 20, 20, threshold=0.07) == {2}
