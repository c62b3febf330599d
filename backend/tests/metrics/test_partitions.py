"""ITTO partitions: bucket edges, reappearances, occlusion tiers, query types and PDV."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tracklabel.metrics.partitions import (
    MOTION_BUCKETS,
    OCCLUSION_TIERS,
    PARTITIONS,
    REAPPEARANCE_BINS,
    bucket_masks,
    compute_partitions,
    motion_bucket,
    object_pdv,
    occlusion_rate_percent,
    occlusion_tier,
    pdv_tier,
    query_type_index,
    reappearance_bin,
    reappearance_counts,
    track_motion_percent,
)

DIAGONAL = 256 * math.sqrt(2)


def moving_track(percent: float, frames: int = 6, direction=(1.0, 0.0)) -> np.ndarray:
    """A 256×256-scale track moving ``percent`` % of the diagonal per frame."""
    step = percent / 100 * DIAGONAL * np.asarray(direction) / np.hypot(*direction)
    track: np.ndarray = np.array([[10.0, 10.0]]) + np.arange(frames)[:, None] * step
    return track


@pytest.mark.parametrize(
    ("percent", "bucket"),
    [
        (0.0, "[0,0.5)"),
        (0.4999, "[0,0.5)"),
        (0.5, "[0.5,1.5)"),
        (1.4999, "[0.5,1.5)"),
        (1.5, "[1.5,5)"),
        (4.9999, "[1.5,5)"),
        (5.0, "[5,100]"),
        (100.0, "[5,100]"),
    ],
)
@pytest.mark.parametrize("direction", [(1.0, 0.0), (1.0, 1.0), (0.3, -0.7)])
def test_motion_bucket_edges(percent, bucket, direction):
    track = moving_track(percent, direction=direction)[None]
    motion = track_motion_percent(track, np.ones((1, 6), bool))
    assert motion[0] == pytest.approx(percent)
    assert MOTION_BUCKETS[motion_bucket(motion)[0]] == bucket


def test_motion_uses_only_consecutive_visible_pairs():
    track = moving_track(1.0, frames=5)
    track[2] = [250.0, 250.0]  # a wild position at an occluded frame must not count
    visible = np.array([[True, True, False, True, True]])
    # Pairs (0,1) and (3,4) are 1 % each; (1,2) and (2,3) involve the occluded frame.
    assert track_motion_percent(track[None], visible)[0] == pytest.approx(1.0)
    # No visible pair at all: motion 0 by definition.
    alternating = np.array([[True, False, True, False, True]])
    assert track_motion_percent(track[None], alternating)[0] == 0.0


@pytest.mark.parametrize(
    ("pattern", "count", "label"),
    [
        ("11111", 0, "[0,1)"),
        ("00000", 0, "[0,1)"),
        ("01111", 1, "[1,3)"),  # starting occluded then appearing counts
        ("11011", 1, "[1,3)"),
        ("10101", 2, "[1,3)"),
        ("0101010", 3, "[3,inf)"),
        ("1010101010", 4, "[3,inf)"),
    ],
)
def test_reappearance_counts(pattern, count, label):
    visible = np.array([[c == "1" for c in pattern]])
    n = reappearance_counts(visible)
    assert n[0] == count
    assert REAPPEARANCE_BINS[reappearance_bin(n)[0]] == label


@pytest.mark.parametrize(
    ("frames", "occluded", "tier"),
    [
        (25, 0, "[0,24]"),
        (25, 6, "[0,24]"),  # exactly 24 %
        (25, 7, "(24,72]"),
        (25, 18, "(24,72]"),  # exactly 72 %
        (25, 19, "(72,100]"),
        (25, 25, "(72,100]"),
        (50, 12, "[0,24]"),
        (50, 36, "(24,72]"),
        (300, 72, "[0,24]"),
        (300, 216, "(24,72]"),
    ],
)
def test_occlusion_tier_edges(frames, occluded, tier):
    visible = np.ones((1, frames), bool)
    visible[0, :occluded] = False
    rate = occlusion_rate_percent(visible)
    assert rate[0] == pytest.approx(100 * occluded / frames)
    assert OCCLUSION_TIERS[occlusion_tier(rate)[0]] == tier


def test_query_types():
    np.testing.assert_array_equal(
        query_type_index(["gradient", "random", "background", "manual", "other"]), [0, 1, 2, 3, -1]
    )


def test_pdv_rigid_versus_deforming():
    t = 4
    # Object 1: two points translating together (distance 10 throughout): PDV 0.
    a = np.stack([np.arange(t) * 7.0, np.full(t, 20.0)], axis=1)
    b = a + np.array([10.0, 0.0])
    # Object 2: distances 1, 3, 1, 3 (the 4th frame hidden for one track, with a wild position).
    c = np.zeros((t, 2))
    d = np.array([[1.0, 0.0], [3.0, 0.0], [1.0, 0.0], [200.0, 0.0]])
    # A track without an object and an object with a single track.
    e, f = np.zeros((t, 2)), np.ones((t, 2))
    tracks = np.stack([a, b, c, d, e, f])
    visible = np.ones((6, t), bool)
    visible[3, 3] = False
    pdv = object_pdv(tracks, visible, [1, 1, 2, 2, -1, 7])
    assert pdv[0] == pdv[1] == 0.0
    # Over frames 0..2: d = 1, 3, 1; mean 5/3; sample variance ((2/3)² + (4/3)² + (2/3)²) / 2 = 4/3.
    expected = (4 / 3) / (5 / 3) ** 2
    assert pdv[2] == pytest.approx(expected) and pdv[3] == pytest.approx(expected)
    assert math.isnan(pdv[4]) and math.isnan(pdv[5])
    np.testing.assert_array_equal(pdv_tier(pdv), [0, 0, 1, 1, -1, -1])


def test_object_pdv_is_the_mean_over_pairs():
    # Three tracks of one object: pair (0,1) rigid, pairs (0,2) and (1,2) deform.
    p0 = np.array([[0.0, 0.0], [0.0, 0.0]])
    p1 = np.array([[4.0, 0.0], [4.0, 0.0]])
    p2 = np.array([[0.0, 1.0], [0.0, 3.0]])
    pdv = object_pdv(np.stack([p0, p1, p2]), np.ones((3, 2), bool), [5, 5, 5])
    # (0,2): d = 1, 3 → var 2, mean 2 → 0.5. (1,2): d = √17, 5 → var (5 − √17)²/2, mean (5+√17)/2.
    d12 = (5 - math.sqrt(17)) ** 2 / 2 / ((5 + math.sqrt(17)) / 2) ** 2
    np.testing.assert_allclose(pdv, (0.0 + 0.5 + d12) / 3)


def test_pdv_pairs_without_two_common_frames_are_left_out():
    tracks = np.zeros((2, 3, 2))
    tracks[1] += 5.0
    visible = np.array([[True, True, False], [False, True, True]])  # one common frame only
    assert np.isnan(object_pdv(tracks, visible, [1, 1])).all()


def test_compute_partitions_and_masks():
    tracks = np.stack([moving_track(0.2, 5), moving_track(2.0, 5), moving_track(6.0, 5)])
    visible = np.array([[1, 1, 1, 1, 1], [0, 1, 0, 1, 1], [1, 0, 0, 0, 0]], bool)
    parts = compute_partitions(tracks, visible, ["gradient", "manual", "background"], [1, 1, -1])
    assert parts.num_tracks == 3
    np.testing.assert_array_equal(parts.buckets["motion"], [0, 2, 0])  # track 3 has no pair
    np.testing.assert_array_equal(parts.buckets["reappearance"], [0, 1, 0])
    np.testing.assert_array_equal(parts.buckets["occlusion_rate"], [0, 1, 2])
    np.testing.assert_array_equal(parts.buckets["query_type"], [0, 3, 2])
    assert parts.buckets["pdv"][2] == -1
    masks = bucket_masks(parts, "motion")
    assert len(masks) == len(PARTITIONS["motion"]) and masks[0].tolist() == [True, False, True]
    with pytest.raises(ValueError):
        compute_partitions(tracks, visible, ["gradient"], None)
