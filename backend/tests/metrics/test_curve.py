"""Catastrophic failure curve."""

from __future__ import annotations

import numpy as np

from tracklabel.metrics.curve import FailureCurve, failure_counts, plot_failure_curves


def test_failure_counts_by_frame():
    gt = np.zeros((2, 3, 2))
    pred = gt.copy()
    pred[0, 1] = [2.0, 0.0]  # exactly 2 px: not a failure at 2 (strictly more than)
    pred[0, 2] = [5.0, 0.0]  # fails at 2 and 4, not 6
    pred[1, 2] = [0.0, 7.0]  # 7 px: fails at every threshold
    visible = np.array([[True, True, True], [True, False, True]])
    curve = failure_counts(gt, visible, pred)
    assert curve.visible.tolist() == [2, 1, 2]
    assert curve.failed.tolist() == [[0, 0, 2], [0, 0, 2], [0, 0, 1]]
    np.testing.assert_allclose(curve.share_percent()[:, 2], [100.0, 100.0, 50.0])
    # A hidden GT point never counts, however far the prediction.
    pred[1, 1] = [100.0, 0.0]
    assert failure_counts(gt, visible, pred).failed[:, 1].tolist() == [0, 0, 0]


def test_merge_pads_shorter_videos():
    a = FailureCurve((2, 4, 6), np.array([1, 1]), np.array([[1, 0], [0, 0], [0, 0]]))
    b = FailureCurve((2, 4, 6), np.array([2, 2, 2]), np.array([[1, 1, 1], [0, 0, 1], [0, 0, 0]]))
    m = FailureCurve.empty().merge(a).merge(b)
    assert m.visible.tolist() == [3, 3, 2]
    assert m.failed[0].tolist() == [2, 1, 1]
    data = FailureCurve((2,), np.array([0, 2]), np.array([[0, 1]])).to_json_dict()
    assert data["failure_percent"]["2"] == [None, 50.0]


def test_plot_png_and_svg(tmp_path):
    curve = failure_counts(np.zeros((1, 4, 2)), np.ones((1, 4), bool), np.full((1, 4, 2), 3.0))
    png, svg = tmp_path / "c.png", tmp_path / "sub" / "c.svg"
    plot_failure_curves({"tracker": curve, "other": FailureCurve.empty()}, png)
    plot_failure_curves({"tracker": curve}, svg)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in svg.read_bytes()[:2000]
