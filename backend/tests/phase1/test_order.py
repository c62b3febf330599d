"""Phase-1 frame order (temporal proximity to the query frame) and segments."""

import pytest

from tracklabel.phase1.order import phase1_frame_order, segments


@pytest.mark.parametrize(
    ("query_frame", "num_frames", "expected"),
    [
        (0, 1, []),  # only the query frame: nothing to label
        (0, 5, [1, 2, 3, 4]),  # frame-0 query: chronological
        (4, 5, [3, 2, 1, 0]),  # last frame: backward only
        (2, 5, [3, 4, 1, 0]),  # forward to the end, then backward to 0
        (1, 3, [2, 0]),
        (3, 8, [4, 5, 6, 7, 2, 1, 0]),
    ],
)
def test_order(query_frame, num_frames, expected):
    assert phase1_frame_order(query_frame, num_frames) == expected


@pytest.mark.parametrize("q", [0, 1, 50, 98, 99])
def test_every_other_frame_exactly_once(q):
    order = phase1_frame_order(q, 100)
    assert sorted(order) == [t for t in range(100) if t != q]


@pytest.mark.parametrize(("q", "n"), [(-1, 5), (5, 5), (0, 0)])
def test_invalid_query_frame(q, n):
    with pytest.raises(ValueError):
        phase1_frame_order(q, n)


@pytest.mark.parametrize(
    ("order", "length", "expected"),
    [
        ([1, 2, 3, 4, 5], 0, [[1, 2, 3, 4, 5]]),
        ([1, 2, 3, 4, 5], 2, [[1, 2], [3, 4], [5]]),
        ([1, 2, 3, 4], 2, [[1, 2], [3, 4]]),
        ([1, 2, 3], 10, [[1, 2, 3]]),
        ([3, 4, 1, 0], 3, [[3, 4, 1], [0]]),  # a segment may span the forward/backward turn
        ([], 0, []),
        ([], 4, []),
    ],
)
def test_segments(order, length, expected):
    assert segments(order, length) == expected


def test_segments_rejects_negative_length():
    with pytest.raises(ValueError):
        segments([1], -1)


def test_order_of_one_segment():
    assert phase1_frame_order(2, 8, segment=(0, 3)) == [3, 4, 5]
    assert phase1_frame_order(2, 8, segment=(1, 3)) == [6, 7, 1]
    assert phase1_frame_order(2, 8, segment=(2, 3)) == [0]
    assert phase1_frame_order(2, 8, segment=(0, 0)) == [3, 4, 5, 6, 7, 1, 0]
    with pytest.raises(ValueError, match="segment 3"):
        phase1_frame_order(2, 8, segment=(3, 3))
