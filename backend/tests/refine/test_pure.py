"""The pure parts of refinement: viewed frames, comparing revisions, validating points."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tracklabel.refine import viewed
from tracklabel.refine.compare import compare
from tracklabel.tracks.points import validate_points


@pytest.mark.parametrize(
    ("ranges", "n", "expected"),
    [
        ([], 5, []),
        ([[0, 4]], 5, [(0, 4)]),
        ([[0, 1], [3, 3]], 5, [(0, 1), (3, 3)]),
        ([[0, 2], [1, 3]], 5, [(0, 3)]),  # overlapping ranges merge
        ([[2, 2], [3, 4]], 5, [(2, 4)]),  # adjacent ranges merge
    ],
)
def test_viewed_ranges_round_trip(
    ranges: list[list[int]], n: int, expected: list[tuple[int, int]]
) -> None:
    mask = viewed.ranges_to_mask(ranges, n)
    assert viewed.mask_to_ranges(mask) == expected
    assert viewed.unpack(viewed.pack(mask), n).tolist() == mask.tolist()


@pytest.mark.parametrize("bad", [[[-1, 2]], [[0, 5]], [[3, 2]], [[1]]])
def test_viewed_ranges_outside_the_video_are_refused(bad: list[list[int]]) -> None:
    with pytest.raises(ValueError):
        viewed.ranges_to_mask(bad, 5)


def test_unpack_tolerates_a_missing_bitmap_and_odd_lengths() -> None:
    assert viewed.unpack(None, 3).tolist() == [False, False, False]
    mask = np.zeros(13, np.bool_)
    mask[[0, 8, 12]] = True
    assert viewed.unpack(viewed.pack(mask), 13).tolist() == mask.tolist()


def test_compare_counts_moves_and_flips() -> None:
    a = np.array([[0, 0, 1], [10, 10, 1], [5, 5, 1], [5, 5, 0], [1, 1, 0]], np.float32)
    b = np.array([[0, 0.2, 1], [13, 14, 1], [5, 5, 0], [5, 5, 1], [9, 9, 0]], np.float32)
    c = compare(a, b)
    assert c.moved_px[0] == pytest.approx(0.2, abs=1e-6) and c.moved_px[1] == 5.0
    assert c.moved_px[2:] == [None, None, None]
    assert c.flips == [0, 0, 1, 2, 0]
    assert (c.frames_moved, c.flips_to_hidden, c.flips_to_visible) == (1, 1, 1)
    assert c.max_moved_px == 5.0 and c.mean_moved_px == pytest.approx(2.6, abs=1e-6)
    with pytest.raises(ValueError):
        compare(a, b[:4])


def test_compare_without_common_visible_frames() -> None:
    a = np.array([[0, 0, 0]], np.float32)
    c = compare(a, a)
    assert c.mean_moved_px is None and c.max_moved_px is None and c.frames_moved == 0


def test_validate_points_fills_hidden_frames_and_refuses_bad_ones() -> None:
    xy, vis = validate_points(
        [(None, None, False), (2.5, 3.5, True), (None, None, False), (4.0, 1.0, False)], 4, 10, 10
    )
    assert xy.tolist() == [[2.5, 3.5], [2.5, 3.5], [2.5, 3.5], [4.0, 1.0]]
    assert vis.tolist() == [False, True, False, False]
    for points, message in [
        ([(math.nan, 1.0, True)], "finite"),
        ([(10.0, 1.0, True)], "outside"),  # x = W is outside (raster convention)
        ([(1.0, -0.001, False)], "outside"),
        ([(None, None, True)], "needs x and y"),
        ([(None, None, False)], "at least one"),
        ([], "one per frame"),
    ]:
        with pytest.raises(ValueError, match=message):
            validate_points(points, max(1, len(points)), 10, 10)
