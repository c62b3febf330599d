"""TAP-Vid metrics (Jaccard, points within δ, occlusion accuracy), per video and per track.

``compute_tapvid_metrics`` reproduces the reference implementation
(google-deepmind/tapnet, ``tapnet/evaluation_datasets.py``) result for result: the same inputs
(query points as ``[t, y, x]``, raster coordinates already scaled to 256×256), the same keys, the
same strict ``<`` on the squared distance, the same evaluation masks and the same NaN for an empty
denominator. The per-track counts behind it are exposed as well, because the ITTO partitions average
per-track figures and must say which tracks had nothing to average (METRICS.md).

Everything works on arrays with any leading batch shape ``[..., N, T]``; sums run over time first
(per track) and then over tracks, which gives exactly the reference's integers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

THRESHOLDS: tuple[int, ...] = (1, 2, 4, 8, 16)
EVAL_SIZE = 256

QueryMode = Literal["first", "strided"]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]


def rescale_points(
    points: ArrayLike, width: float, height: float, size: int = EVAL_SIZE
) -> FloatArray:
    """Map (x, y) pixels of a ``width``×``height`` frame to a ``size``×``size`` frame.

    The axes scale independently (x·256/W, y·256/H), as the TAP-Vid and ITTO evaluations resize the
    video to a square before measuring distances.
    """
    if width <= 0 or height <= 0:
        raise ValueError(f"frame size must be positive, got {width}×{height}")
    scale = np.array([size / width, size / height], dtype=np.float64)
    return np.asarray(points, dtype=np.float64) * scale


def evaluation_mask(query_frames: ArrayLike, num_frames: int, query_mode: str) -> BoolArray:
    """E[..., n, t]: ``first`` evaluates t > q[n], ``strided`` every t ≠ q[n]."""
    q = np.asarray(query_frames)
    if q.size and (q.min() < 0 or q.max() >= num_frames):
        # The reference indexes an eye matrix with q, which would silently wrap a negative frame.
        raise ValueError(f"query frames must lie in [0, {num_frames}), got {q.min()}..{q.max()}")
    t = np.arange(num_frames)
    mask: BoolArray
    if query_mode == "first":
        mask = t > q[..., None]
    elif query_mode == "strided":
        mask = t != q[..., None]
    else:
        raise ValueError(f"Unknown query mode {query_mode!r} (expected 'first' or 'strided')")
    return mask


@dataclass(frozen=True)
class TapvidCounts:
    """The integer sums every TAP-Vid figure is a ratio of; shape ``[..., N]`` per track.

    ``within``, ``true_positives`` and ``false_positives`` carry a last axis over THRESHOLDS.
    """

    evaluated: IntArray  # Σ E: the OA denominator
    occlusion_correct: IntArray  # Σ (ô = o) ∧ E
    visible: IntArray  # Σ V ∧ E: the δ denominator, and TP + FN of the Jaccard
    pred_visible: IntArray  # Σ P ∧ E
    within: IntArray  # Σ D_δ ∧ V ∧ E
    true_positives: IntArray  # Σ D_δ ∧ V ∧ P ∧ E

    @property
    def false_positives(self) -> IntArray:
        # P ∧ E ∧ (¬V ∨ ¬D) is P ∧ E minus P ∧ E ∧ V ∧ D, i.e. predicted visible minus TP.
        fp: IntArray = self.pred_visible[..., None] - self.true_positives
        return fp

    @property
    def jaccard_denominator(self) -> IntArray:
        den: IntArray = self.visible[..., None] + self.false_positives
        return den

    def sum_tracks(self) -> TapvidCounts:
        """Collapse the track axis: the per-video sums of the reference."""
        return TapvidCounts(
            evaluated=self.evaluated.sum(axis=-1),
            occlusion_correct=self.occlusion_correct.sum(axis=-1),
            visible=self.visible.sum(axis=-1),
            pred_visible=self.pred_visible.sum(axis=-1),
            within=self.within.sum(axis=-2),
            true_positives=self.true_positives.sum(axis=-2),
        )

    def ratios(self) -> dict[str, FloatArray]:
        """The reference's output dict for these counts (NaN where a denominator is 0)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            occ = self.occlusion_correct / self.evaluated
            frac = self.within / self.visible[..., None]
            jac = self.true_positives / self.jaccard_denominator
        out: dict[str, FloatArray] = {"occlusion_accuracy": occ}
        for k, thresh in enumerate(THRESHOLDS):
            out[f"pts_within_{thresh}"] = frac[..., k]
            out[f"jaccard_{thresh}"] = jac[..., k]
        # Mean over the threshold axis; for five values numpy sums them in order, as the reference.
        out["average_jaccard"] = np.mean(jac, axis=-1)
        out["average_pts_within_thresh"] = np.mean(frac, axis=-1)
        return out


def tapvid_counts(
    query_frames: ArrayLike,
    gt_occluded: ArrayLike,
    gt_tracks: ArrayLike,
    pred_occluded: ArrayLike,
    pred_tracks: ArrayLike,
    query_mode: str,
) -> TapvidCounts:
    """Per-track sums of query frames [..., N], occlusion [..., N, T], tracks [..., N, T, 2]."""
    gt_occ = np.asarray(gt_occluded, dtype=bool)
    pred_occ = np.asarray(pred_occluded, dtype=bool)
    gt = np.asarray(gt_tracks)
    pred = np.asarray(pred_tracks)
    if pred_occ.shape != gt_occ.shape or gt.shape != pred.shape or gt.shape[:-1] != gt_occ.shape:
        raise ValueError(
            f"shape mismatch: gt_occluded {gt_occ.shape}, pred_occluded {pred_occ.shape}, "
            f"gt_tracks {gt.shape}, pred_tracks {pred.shape}"
        )
    evaluation = evaluation_mask(query_frames, gt_occ.shape[-1], query_mode)
    visible_eval = ~gt_occ & evaluation
    pred_visible_eval = ~pred_occ & evaluation
    # Squared distance in the inputs' own dtype, compared strictly, as the reference does.
    sq_dist = np.sum(np.square(pred - gt), axis=-1)
    thresholds = np.square(np.asarray(THRESHOLDS)).reshape((-1,) + (1,) * sq_dist.ndim)
    correct = (sq_dist < thresholds) & visible_eval  # [K, ..., N, T]
    within = np.moveaxis(correct.sum(axis=-1), 0, -1)
    true_pos = np.moveaxis((correct & pred_visible_eval).sum(axis=-1), 0, -1)
    return TapvidCounts(
        evaluated=evaluation.sum(axis=-1, dtype=np.int64),
        occlusion_correct=((gt_occ == pred_occ) & evaluation).sum(axis=-1, dtype=np.int64),
        visible=visible_eval.sum(axis=-1, dtype=np.int64),
        pred_visible=pred_visible_eval.sum(axis=-1, dtype=np.int64),
        within=within.astype(np.int64, copy=False),
        true_positives=true_pos.astype(np.int64, copy=False),
    )


def query_frames_from_points(query_points: ArrayLike) -> IntArray:
    """The frame index of ``[t, y, x]`` query points, rounded as the reference does."""
    qp = np.asarray(query_points)
    return np.round(qp[..., 0]).astype(np.int64)


def compute_tapvid_metrics(
    query_points: ArrayLike,
    gt_occluded: ArrayLike,
    gt_tracks: ArrayLike,
    pred_occluded: ArrayLike,
    pred_tracks: ArrayLike,
    query_mode: str,
    get_trackwise_metrics: bool = False,
) -> dict[str, FloatArray]:
    """TAP-Vid metrics per video (``[b, n, ...]`` in, ``[b]`` out) or per track (``[b, n]`` out).

    Inputs as in the reference: ``query_points`` ``[b, n, 3]`` as ``[t, y, x]``, ``gt_occluded`` /
    ``pred_occluded`` bool ``[b, n, t]``, tracks ``[b, n, t, 2]`` as ``[x, y]`` on a 256×256 raster
    (see :func:`rescale_points`). Values are fractions in [0, 1]; NaN where a denominator is empty.
    """
    counts = tapvid_counts(
        query_frames_from_points(query_points),
        gt_occluded,
        gt_tracks,
        pred_occluded,
        pred_tracks,
        query_mode,
    )
    return counts.ratios() if get_trackwise_metrics else counts.sum_tracks().ratios()


@dataclass(frozen=True)
class TrackwiseMetrics:
    """Per-track AJ, δ_avg and OA (fractions) with the denominators that decide if each exists.

    A figure is NaN exactly when its denominator is 0; callers average with :func:`masked_mean`
    and report how many tracks were left out instead of letting NaN spread.
    """

    average_jaccard: FloatArray
    average_pts_within_thresh: FloatArray
    occlusion_accuracy: FloatArray
    evaluated: IntArray  # OA denominator
    visible: IntArray  # δ denominator
    jaccard_denominator: IntArray  # [..., N, K]; all K are 0 or none (Σ V∧E + Σ P∧E − TP)

    @property
    def has_aj(self) -> BoolArray:
        ok: BoolArray = np.all(self.jaccard_denominator > 0, axis=-1)
        return ok

    @property
    def has_delta(self) -> BoolArray:
        ok: BoolArray = self.visible > 0
        return ok

    @property
    def has_oa(self) -> BoolArray:
        ok: BoolArray = self.evaluated > 0
        return ok

    @classmethod
    def from_counts(cls, counts: TapvidCounts) -> TrackwiseMetrics:
        r = counts.ratios()
        return cls(
            average_jaccard=r["average_jaccard"],
            average_pts_within_thresh=r["average_pts_within_thresh"],
            occlusion_accuracy=r["occlusion_accuracy"],
            evaluated=counts.evaluated,
            visible=counts.visible,
            jaccard_denominator=counts.jaccard_denominator,
        )


def compute_trackwise_metrics(
    query_points: ArrayLike,
    gt_occluded: ArrayLike,
    gt_tracks: ArrayLike,
    pred_occluded: ArrayLike,
    pred_tracks: ArrayLike,
    query_mode: str,
) -> TrackwiseMetrics:
    """Per-track figures, the reference's ``get_trackwise_metrics=True`` plus denominators."""
    counts = tapvid_counts(
        query_frames_from_points(query_points),
        gt_occluded,
        gt_tracks,
        pred_occluded,
        pred_tracks,
        query_mode,
    )
    return TrackwiseMetrics.from_counts(counts)


def masked_mean(values: FloatArray, mask: BoolArray) -> float | None:
    """Mean of ``values[mask]``, or None when nothing is selected (never NaN)."""
    n = int(np.count_nonzero(mask))
    if n == 0:
        return None
    return float(np.sum(values, where=mask) / n)
