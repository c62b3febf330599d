"""The exported arrays: the occluded-frame carry rule, column 3, TAP-Vid scaling (pure)."""

from __future__ import annotations

import numpy as np
import pytest

from tracklabel.export.arrays import (
    carry_occluded,
    itto_array,
    tapvid_points,
)
from tracklabel.tracks.points import decode_points, encode_points

NAN = float("nan")

# (x per frame, visible per frame, query x) -> exported x  (y is x + 100 throughout)
CARRY_CASES = [
    ([1, 2, 3, 4], [1, 1, 1, 1], 9, [1, 2, 3, 4]),  # all visible: unchanged
    ([1, 2, 3, 4], [1, 0, 0, 1], 9, [1, 1, 1, 4]),  # last known position through a gap
    ([1, 2, 3, 4], [0, 0, 1, 0], 9, [9, 9, 3, 3]),  # query point before the first visible
    ([NAN, NAN, 3, NAN], [0, 0, 1, 0], 9, [9, 9, 3, 3]),  # NaN in occluded frames never leaks
    ([1, 2, 3, 4], [0, 0, 0, 0], 9, [9, 9, 9, 9]),  # never visible: the query point
    ([1, NAN, 3, 4], [1, 1, 1, 1], 9, [1, 1, 3, 4]),  # "visible" without a position: occluded
]


@pytest.mark.parametrize(("xs", "vis", "qx", "expected"), CARRY_CASES)
def test_carry_rule(xs: list[float], vis: list[int], qx: float, expected: list[float]) -> None:
    x = np.array(xs, dtype=np.float32)
    xy = np.stack([x, x + 100], axis=-1)[None]
    visible = np.array(vis, dtype=bool)[None]
    out, known = carry_occluded(xy, visible, np.array([[qx, qx + 100]]))
    assert out.dtype == np.float32 and np.isfinite(out).all()
    np.testing.assert_array_equal(out[0, :, 0], expected)
    np.testing.assert_array_equal(out[0, :, 1], np.array(expected) + 100)
    assert known[0].tolist() == [bool(v) and np.isfinite(a) for v, a in zip(vis, xs, strict=True)]


def test_carry_rule_is_per_track() -> None:
    xy = np.array([[[1, 1], [2, 2]], [[5, 5], [6, 6]]], dtype=np.float32)
    visible = np.array([[True, False], [False, True]])
    out, _ = carry_occluded(xy, visible, np.array([[0, 0], [7, 8]]))
    np.testing.assert_array_equal(out, [[[1, 1], [1, 1]], [[7, 8], [6, 6]]])
    empty, known = carry_occluded(np.zeros((0, 3, 2)), np.zeros((0, 3), bool), np.zeros((0, 2)))
    assert empty.shape == (0, 3, 2) and known.shape == (0, 3)


def test_itto_array_columns() -> None:
    xy = np.arange(12, dtype=np.float32).reshape(2, 3, 2)
    visible = np.array([[True, False, True], [False, False, True]])
    out = itto_array(xy, visible, [1, 2])
    assert out.shape == (2, 3, 4) and out.dtype == np.float32
    np.testing.assert_array_equal(out[..., :2], xy)
    np.testing.assert_array_equal(out[..., 2], visible.astype(np.float32))
    np.testing.assert_array_equal(out[..., 3], [[0, 1, 0], [0, 0, 1]])
    assert itto_array(np.zeros((0, 3, 2), np.float32), np.zeros((0, 3), bool), []).shape == (
        0,
        3,
        4,
    )


def test_points_blob_round_trip_and_size_check() -> None:
    xy = np.array([[1.25, 2.5], [3.0, 4.0]], dtype=np.float32)
    blob = encode_points(xy, np.array([True, False]))
    assert len(blob) == 24
    np.testing.assert_array_equal(decode_points(blob, 2), [[1.25, 2.5, 1], [3, 4, 0]])
    with pytest.raises(ValueError, match="expected 36"):
        decode_points(blob, 3)


def test_tapvid_points_are_normalised_by_width_and_height() -> None:
    out = tapvid_points(np.array([[[64.0, 24.0], [128.0, 96.0]]], np.float32), 128, 96)
    assert out.dtype == np.float32
    np.testing.assert_array_equal(out, [[[0.5, 0.25], [1.0, 1.0]]])
