"""Annotator accuracy on hand-made cases: every figure computed by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tracklabel.metrics.accuracy import Accuracy, merge_all, track_accuracy

# Ground truth over 6 frames; the query frame is 0 (never counted: it is not asked).
#            frame:   0            1            2            3            4            5
G = np.array(
    [
        [10, 10, 1],  # query
        [20, 10, 1],
        [30, 10, 1],
        [40, 10, 1],
        [50, 10, 0],  # occluded
        [60, 10, 1],
    ],
    dtype=np.float64,
)
# The annotation: errors 0.5 (f1), 3 (f2: 3-4-5 triangle... 3 px in x), hidden at f3 although
# visible (false hidden), visible at f4 although occluded (false visible), 10 px off at f5.
A = np.array(
    [
        [10, 10, 1],
        [20.5, 10, 1],
        [33, 10, 1],
        [0, 0, 0],
        [50, 10, 1],
        [60, 20, 1],
    ],
    dtype=np.float64,
)
FRAMES = [1, 2, 3, 4, 5]


@pytest.fixture
def acc() -> Accuracy:
    return track_accuracy(A, G, FRAMES, query_frame=0)


def test_counts(acc: Accuracy) -> None:
    assert acc.frames == 5
    assert acc.gt_visible == 4  # f1, f2, f3, f5
    assert acc.gt_hidden == 1
    assert acc.both_visible == 3  # f1, f2, f5
    np.testing.assert_allclose(sorted(acc.errors), [0.5, 3.0, 10.0])


def test_within_thresholds_are_over_gt_visible_frames_and_strict(acc: Accuracy) -> None:
    # errors 0.5, 3, 10 over 4 G-visible frames (f3 was called hidden: never within)
    assert acc.within_share() == {1: 25.0, 2: 25.0, 4: 50.0, 8: 50.0, 16: 75.0}
    assert acc.within_of_visible() == pytest.approx(
        {1: 100 / 3, 2: 100 / 3, 4: 200 / 3, 8: 200 / 3, 16: 100.0}
    )
    exact = track_accuracy(
        np.array([[0, 0, 1], [2, 0, 1]]), np.array([[0, 0, 1], [0, 0, 1]]), [1], 0
    )
    assert exact.within_share()[2] == 0.0 and exact.within_share()[4] == 100.0  # 2 px is not < 2


def test_error_statistics(acc: Accuracy) -> None:
    assert acc.mean_error() == pytest.approx(13.5 / 3)
    assert acc.median_error() == pytest.approx(3.0)
    # numpy's linear percentile: 90 % of the way between the 2nd and 3rd of 3 values
    assert acc.p90_error() == pytest.approx(3.0 + 0.8 * 7.0)


def test_visibility(acc: Accuracy) -> None:
    # agreed: f1, f2, f5 visible; disagreed: f3 (false hidden), f4 (false visible)
    assert acc.visibility_accuracy() == pytest.approx(60.0)
    assert acc.false_hidden_rate() == pytest.approx(25.0)  # 1 of 4 G-visible
    assert acc.false_visible_rate() == pytest.approx(100.0)  # 1 of 1 G-hidden
    assert acc.to_json_dict()["confusion"] == {
        "gt_visible": {"visible": 3, "hidden": 1},
        "gt_hidden": {"visible": 1, "hidden": 0},
    }


def test_histogram_and_error_by_offset(acc: Accuracy) -> None:
    # bins [0,.5) [.5,1) [1,2) [2,4) [4,8) [8,16) ...: 0.5 -> 2nd, 3 -> 4th, 10 -> 6th
    assert acc.histogram() == [0, 1, 0, 1, 0, 1, 0, 0, 0]
    rows = acc.error_by_offset()
    assert [(r["offset"], r["frames"], r["mean_error"]) for r in rows] == [
        (1, 1, 0.5),
        (2, 1, 3.0),
        (5, 1, 10.0),
    ]
    assert [r["within_2_of_visible"] for r in rows] == [100.0, 0.0, 0.0]


def test_only_labelled_frames_count_and_nan_clicks_are_hidden() -> None:
    a = A.copy()
    a[5, :2] = np.nan  # "visible" without a position
    only = track_accuracy(a, G, [2, 5], query_frame=0)
    assert (only.frames, only.gt_visible, only.both_visible, only.vis_hidden) == (2, 2, 1, 1)
    with pytest.raises(ValueError, match="frames must lie"):
        track_accuracy(A, G, [6], 0)
    with pytest.raises(ValueError, match="must both be"):
        track_accuracy(A[:, :2], G, [1], 0)


def test_merge_pools_frames() -> None:
    one = track_accuracy(A, G, FRAMES, 0)
    perfect = track_accuracy(G, G, FRAMES, 0)
    both = merge_all([one, perfect])
    assert both.frames == 10 and both.gt_visible == 8 and both.both_visible == 7
    assert both.within_share()[2] == pytest.approx(100 * 5 / 8)  # 1 + 4 of 8
    assert both.mean_error() == pytest.approx(13.5 / 7)
    assert both.visibility_accuracy() == pytest.approx(80.0)


def test_empty_figures_are_none_not_nan() -> None:
    empty = Accuracy()
    d = empty.to_json_dict()
    assert d["mean_error"] is None and d["within"]["2"] is None
    assert d["visibility_accuracy"] is None and empty.error_by_offset() == []
    all_hidden = track_accuracy(np.zeros((3, 3)), G[:3], [1, 2], 0)
    assert all_hidden.mean_error() is None and all_hidden.within_share()[2] == 0.0
    assert not any(isinstance(v, float) and math.isnan(v) for v in d["within"].values() if v)
