"""TAP-Vid metrics: hand-computed cases and a loop implementation on random data."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracklabel.metrics.tapvid import (
    THRESHOLDS,
    compute_tapvid_metrics,
    compute_trackwise_metrics,
    evaluation_mask,
    masked_mean,
    rescale_points,
)

Inputs = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def one_track(gt_xy, pred_xy, gt_occ, pred_occ, query_frame: int = 0) -> Inputs:
    """A batch of one video with one track, in the reference's [b, n, ...] layout."""
    gt = np.asarray(gt_xy, dtype=np.float64)[None, None]
    pred = np.asarray(pred_xy, dtype=np.float64)[None, None]
    go = np.asarray(gt_occ, dtype=bool)[None, None]
    po = np.asarray(pred_occ, dtype=bool)[None, None]
    qp = np.array([[[query_frame, gt[0, 0, query_frame, 1], gt[0, 0, query_frame, 0]]]])
    return qp, go, gt, po, pred


def test_point_exactly_at_threshold_is_not_within():
    # Frame 1 is exactly 1 px off, frame 2 exactly 16 px off; frame 0 is the query.
    gt = [[10, 10]] * 3
    pred = [[10, 10], [11, 10], [10, 26]]
    m = compute_tapvid_metrics(*one_track(gt, pred, [0, 0, 0], [0, 0, 0]), "first")
    assert m["pts_within_1"][0] == 0.0  # 1 < 1 is false
    for thresh in (2, 4, 8):
        assert m[f"pts_within_{thresh}"][0] == 0.5
    assert m["pts_within_16"][0] == 0.5  # 16 < 16 is false
    assert m["average_pts_within_thresh"][0] == pytest.approx(0.4)
    # All predicted visible: TP = within, FP = 2 − TP, denominator = 2 visible + FP.
    assert m["jaccard_1"][0] == 0.0
    assert m["jaccard_2"][0] == pytest.approx(1 / 3)
    assert m["average_jaccard"][0] == pytest.approx((0 + 4 / 3) / 5)
    assert m["occlusion_accuracy"][0] == 1.0


def test_first_versus_strided():
    # Query at frame 2; the prediction calls frames 0 and 1 occluded though they are visible.
    gt = [[5, 5]] * 5
    inputs = one_track(gt, gt, [0] * 5, [1, 1, 0, 0, 0], query_frame=2)
    first = compute_tapvid_metrics(*inputs, "first")
    strided = compute_tapvid_metrics(*inputs, "strided")
    assert first["occlusion_accuracy"][0] == 1.0  # frames 3, 4
    assert first["average_jaccard"][0] == 1.0
    assert strided["occlusion_accuracy"][0] == 0.5  # frames 0, 1, 3, 4
    # Positions are exact everywhere, so δ ignores the occlusion error; the Jaccard does not.
    assert strided["average_pts_within_thresh"][0] == 1.0
    assert strided["average_jaccard"][0] == 0.5  # TP 2 / (4 visible + 0 FP)


def test_evaluation_masks():
    np.testing.assert_array_equal(evaluation_mask([1], 4, "first"), [[False, False, True, True]])
    np.testing.assert_array_equal(evaluation_mask([1], 4, "strided"), [[True, False, True, True]])
    # The reference builds the masks by indexing an eye matrix with the query frame.
    t = 7
    eye = np.eye(t, dtype=np.int32)
    q = np.arange(t)
    first_ref = (np.cumsum(eye, axis=1) - eye)[q] > 0
    np.testing.assert_array_equal(evaluation_mask(q, t, "first"), first_ref)
    np.testing.assert_array_equal(evaluation_mask(q, t, "strided"), (1 - eye)[q] > 0)
    with pytest.raises(ValueError, match="Unknown query mode"):
        evaluation_mask([0], 3, "middle")
    with pytest.raises(ValueError, match="query frames"):
        evaluation_mask([3], 3, "first")


def test_jaccard_counts_false_positives_and_negatives():
    # t1: TP; t2: GT visible, predicted occluded (FN); t3: GT occluded, predicted visible (FP);
    # t4: visible, predicted visible but 20 px off (FP and FN); t5: both occluded (TN).
    gt = [[0, 0]] * 6
    pred = [[0, 0], [0, 0], [0, 0], [0, 0], [20, 0], [0, 0]]
    inputs = one_track(gt, pred, [0, 0, 0, 1, 0, 1], [0, 0, 1, 0, 0, 1])
    m = compute_tapvid_metrics(*inputs, "first")
    for thresh in THRESHOLDS:
        # visible in E: t1, t2, t4 = 3; FP: t3, t4 = 2; TP: t1 → 1 / (3 + 2).
        assert m[f"jaccard_{thresh}"][0] == pytest.approx(1 / 5)
        assert m[f"pts_within_{thresh}"][0] == pytest.approx(2 / 3)  # t1, t2 within
    assert m["occlusion_accuracy"][0] == pytest.approx(3 / 5)  # t1, t4, t5


def test_empty_denominators_are_nan_in_reference_and_flagged_per_track():
    t = 4
    visible_track = ([[1, 1]] * t, [[1, 1]] * t, [0] * t, [0] * t)
    never_visible = ([[1, 1]] * t, [[1, 1]] * t, [1] * t, [1] * t)
    falsely_visible = ([[1, 1]] * t, [[1, 1]] * t, [1] * t, [0] * t)
    parts = [one_track(*track) for track in (visible_track, never_visible, falsely_visible)]
    qp, go, gt, po, pred = (np.concatenate(x, axis=1) for x in zip(*parts, strict=True))
    # A video holding only the never-visible track: δ and AJ are 0/0 = NaN as in the reference.
    ref = compute_tapvid_metrics(
        qp[:, 1:2], go[:, 1:2], gt[:, 1:2], po[:, 1:2], pred[:, 1:2], "first"
    )
    assert math.isnan(ref["average_pts_within_thresh"][0])
    assert math.isnan(ref["average_jaccard"][0])
    assert ref["occlusion_accuracy"][0] == 1.0
    tw = compute_trackwise_metrics(qp[0], go[0], gt[0], po[0], pred[0], "first")
    np.testing.assert_array_equal(tw.visible, [3, 0, 0])
    np.testing.assert_array_equal(tw.has_delta, [True, False, False])
    # The falsely visible track has an AJ of 0 (0 TP over 3 FP): defined, unlike δ.
    np.testing.assert_array_equal(tw.has_aj, [True, False, True])
    assert tw.average_jaccard[2] == 0.0
    np.testing.assert_array_equal(tw.has_oa, [True, True, True])
    assert masked_mean(tw.average_pts_within_thresh, tw.has_delta) == 1.0
    assert masked_mean(tw.average_pts_within_thresh, np.zeros(3, bool)) is None
    # The query at the last frame leaves nothing to evaluate in "first" mode.
    at_end = np.array([[t - 1, 1.0, 1.0]])
    last = compute_trackwise_metrics(at_end, go[0, :1], gt[0, :1], po[0, :1], pred[0, :1], "first")
    assert last.evaluated[0] == 0 and not last.has_oa[0]


def test_trackwise_matches_reference_flag():
    rng = np.random.default_rng(1)
    qp, go, gt, po, pred = random_batch(rng, 2, 5, 9)
    per_track = compute_tapvid_metrics(qp, go, gt, po, pred, "strided", get_trackwise_metrics=True)
    tw = compute_trackwise_metrics(qp, go, gt, po, pred, "strided")
    np.testing.assert_array_equal(per_track["average_jaccard"], tw.average_jaccard)
    assert per_track["average_jaccard"].shape == (2, 5)


def test_rescale_non_square_frame():
    np.testing.assert_allclose(rescale_points([[512, 128], [4, 1]], 512, 128), [[256, 256], [2, 2]])
    with pytest.raises(ValueError):
        rescale_points([[0, 0]], 0, 10)
    # On a 512×128 frame a 4 px horizontal error is 2 px at 256×256: outside δ=2, inside δ=4.
    gt = rescale_points([[100, 50]] * 2, 512, 128)
    pred = rescale_points([[100, 50], [104, 50]], 512, 128)
    m = compute_tapvid_metrics(*one_track(gt, pred, [0, 0], [0, 0]), "first")
    assert m["pts_within_2"][0] == 0.0 and m["pts_within_4"][0] == 1.0
    # The same error vertically is 8 px at 256×256.
    pred_v = rescale_points([[100, 50], [100, 54]], 512, 128)
    m = compute_tapvid_metrics(*one_track(gt, pred_v, [0, 0], [0, 0]), "first")
    assert m["pts_within_8"][0] == 0.0 and m["pts_within_16"][0] == 1.0


def loop_metrics(qp, go, gt, po, pred, mode: str) -> dict[str, np.ndarray]:
    """Straightforward per-video loops over tracks and frames, written from METRICS.md."""
    b, n, t = go.shape
    out = {k: np.zeros(b) for k in ("oa", "aj", "delta")}
    for v in range(b):
        evaluated = correct_occ = 0
        jac, frac = [], []
        for thresh in THRESHOLDS:
            tp = vis = fp = within = 0
            for i in range(n):
                q = round(qp[v, i, 0])
                for f in range(t):
                    if not (f > q if mode == "first" else f != q):
                        continue
                    dx, dy = pred[v, i, f] - gt[v, i, f]
                    close = dx * dx + dy * dy < thresh * thresh
                    g_vis, p_vis = not go[v, i, f], not po[v, i, f]
                    if thresh == 1:
                        evaluated += 1
                        correct_occ += go[v, i, f] == po[v, i, f]
                    vis += g_vis
                    within += g_vis and close
                    tp += g_vis and p_vis and close
                    fp += p_vis and (not g_vis or not close)
            frac.append(within / vis if vis else math.nan)
            jac.append(tp / (vis + fp) if vis + fp else math.nan)
        out["oa"][v] = correct_occ / evaluated if evaluated else math.nan
        out["aj"][v] = sum(jac) / len(jac)
        out["delta"][v] = sum(frac) / len(frac)
    return out


def random_batch(rng: np.random.Generator, b: int, n: int, t: int) -> Inputs:
    # Integer coordinates on a small grid so that distances often land exactly on a threshold.
    gt = rng.integers(0, 40, size=(b, n, t, 2)).astype(np.float32)
    pred = gt + rng.choice([0, 1, 2, 4, 8, 16, 3, -5], size=gt.shape).astype(np.float32)
    go = rng.random((b, n, t)) < 0.4
    po = rng.random((b, n, t)) < 0.4
    q = rng.integers(0, t, size=(b, n))
    qp = np.stack([q, np.zeros_like(q), np.zeros_like(q)], axis=-1).astype(np.float64)
    return qp, go, gt, po, pred


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    b=st.integers(1, 3),
    n=st.integers(1, 6),
    t=st.integers(1, 12),
    mode=st.sampled_from(["first", "strided"]),
)
def test_matches_loop_implementation(seed, b, n, t, mode):
    qp, go, gt, po, pred = random_batch(np.random.default_rng(seed), b, n, t)
    fast = compute_tapvid_metrics(qp, go, gt, po, pred, mode)
    slow = loop_metrics(qp, go, gt, po, pred, mode)
    np.testing.assert_allclose(fast["occlusion_accuracy"], slow["oa"], rtol=1e-12)
    np.testing.assert_allclose(fast["average_jaccard"], slow["aj"], rtol=1e-12)
    np.testing.assert_allclose(fast["average_pts_within_thresh"], slow["delta"], rtol=1e-12)
