"""Evaluating trackers' predictions against an ITTO ground truth (METRICS.md).

The ground truth is prepared once (rescaled to 256×256, partitioned) and shared by all trackers.
Per tracker and video the TAP-Vid counts are computed once; the video sums give the "Average"
(plain mean over videos) and the per-track ratios feed the partition buckets (mean over tracks).

Undefined figures are never averaged as NaN: a video or track whose denominator is empty for a
metric is left out of that metric's mean and counted in ``excluded_videos`` / ``excluded_tracks``.
A video whose prediction fails validation is skipped for that tracker and its message is kept in
``errors``; ground-truth videos that fail to load are skipped for everyone (``gt_errors``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tracklabel.evaluation.itto import GroundTruthSet, GroundTruthVideo
from tracklabel.evaluation.predictions import PredictionError, load_prediction, unknown_predictions
from tracklabel.metrics.curve import FailureCurve, failure_counts
from tracklabel.metrics.partitions import PARTITIONS, TrackPartitions, compute_partitions
from tracklabel.metrics.tapvid import (
    BoolArray,
    FloatArray,
    TrackwiseMetrics,
    masked_mean,
    rescale_points,
    tapvid_counts,
)

METRICS: tuple[str, ...] = ("AJ", "delta_avg", "OA")
QUERY_MODES: tuple[str, ...] = ("first", "strided")
# The reference's keys for AJ, δ_avg and OA, in the order of METRICS.
_KEYS = ("average_jaccard", "average_pts_within_thresh", "occlusion_accuracy")


@dataclass(frozen=True)
class Figures:
    """AJ, δ_avg and OA in percent (None = nothing to average) over ``count`` videos or tracks."""

    AJ: float | None
    delta_avg: float | None
    OA: float | None
    count: int


@dataclass(frozen=True)
class PreparedVideo:
    gt: GroundTruthVideo
    tracks256: FloatArray
    occluded: BoolArray
    partitions: TrackPartitions


@dataclass
class TrackerResult:
    name: str
    directory: Path
    average: Figures  # count = videos evaluated
    partitions: dict[str, dict[str, Figures]]  # count = tracks in the bucket
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    excluded_videos: dict[str, int] = field(default_factory=dict)
    excluded_tracks: dict[str, int] = field(default_factory=dict)
    curve: FailureCurve = field(default_factory=FailureCurve.empty)


@dataclass
class EvaluationReport:
    gt_root: Path
    query_mode: str
    vis_threshold: float
    gt_videos: int
    gt_tracks: int
    gt_errors: list[str]
    trackers: list[TrackerResult]

    @property
    def has_errors(self) -> bool:
        return bool(self.gt_errors) or any(t.errors for t in self.trackers)


def prepare_ground_truth(gt: GroundTruthSet) -> list[PreparedVideo]:
    prepared = []
    for video in gt.videos:
        tracks256 = rescale_points(video.tracks, video.width, video.height)
        parts = compute_partitions(tracks256, video.visible, video.kinds, video.object_ids)
        prepared.append(PreparedVideo(video, tracks256, ~video.visible, parts))
    return prepared


def _percent(value: float | None) -> float | None:
    return None if value is None else 100.0 * value


@dataclass
class _Accumulator:
    """Per-track values of all evaluated videos of one tracker, concatenated at the end."""

    video_values: list[FloatArray] = field(default_factory=list)  # [3] per video
    track_values: list[FloatArray] = field(default_factory=list)  # [N, 3]
    track_defined: list[BoolArray] = field(default_factory=list)  # [N, 3]
    buckets: dict[str, list[np.ndarray]] = field(
        default_factory=lambda: {name: [] for name in PARTITIONS}
    )
    curve: FailureCurve = field(default_factory=FailureCurve.empty)

    def add(
        self, video: PreparedVideo, pred_tracks256: FloatArray, pred_occ: BoolArray, mode: str
    ) -> None:
        counts = tapvid_counts(
            video.gt.query_frames, video.occluded, video.tracks256, pred_occ, pred_tracks256, mode
        )
        per_video = counts.sum_tracks().ratios()
        self.video_values.append(
            np.array([per_video[k] for k in _KEYS], dtype=np.float64).reshape(3)
        )
        tw = TrackwiseMetrics.from_counts(counts)
        self.track_values.append(
            np.stack([tw.average_jaccard, tw.average_pts_within_thresh, tw.occlusion_accuracy], 1)
        )
        self.track_defined.append(np.stack([tw.has_aj, tw.has_delta, tw.has_oa], axis=1))
        for name in PARTITIONS:
            self.buckets[name].append(video.partitions.buckets[name])
        self.curve = self.curve.merge(
            failure_counts(video.tracks256, video.gt.visible, pred_tracks256)
        )


def _figures(values: FloatArray, defined: BoolArray, count: int) -> Figures:
    means = [_percent(masked_mean(values[:, k], defined[:, k])) for k in range(3)]
    return Figures(means[0], means[1], means[2], count)


def _summarise(name: str, directory: Path, acc: _Accumulator) -> TrackerResult:
    videos = np.array(acc.video_values).reshape(-1, 3)
    video_ok = ~np.isnan(videos)
    tracks = np.concatenate(acc.track_values) if acc.track_values else np.zeros((0, 3))
    defined = np.concatenate(acc.track_defined) if acc.track_defined else np.zeros((0, 3), bool)
    partitions: dict[str, dict[str, Figures]] = {}
    for part, labels in PARTITIONS.items():
        index = np.concatenate(acc.buckets[part]) if acc.buckets[part] else np.zeros(0, int)
        partitions[part] = {}
        for k, label in enumerate(labels):
            member = index == k
            partitions[part][label] = _figures(
                tracks, defined & member[:, None], int(np.count_nonzero(member))
            )
    return TrackerResult(
        name=name,
        directory=directory,
        average=_figures(videos, video_ok, len(videos)),
        partitions=partitions,
        excluded_videos={m: int(np.count_nonzero(~video_ok[:, k])) for k, m in enumerate(METRICS)},
        excluded_tracks={m: int(np.count_nonzero(~defined[:, k])) for k, m in enumerate(METRICS)},
        curve=acc.curve,
    )


def evaluate_tracker(
    prepared: Sequence[PreparedVideo],
    directory: Path,
    name: str,
    query_mode: str = "first",
    vis_threshold: float = 0.5,
    advance: Callable[[], None] | None = None,
) -> TrackerResult:
    if query_mode not in QUERY_MODES:
        raise ValueError(f"query mode must be one of {QUERY_MODES}, got {query_mode!r}")
    acc = _Accumulator()
    errors: list[str] = []
    for video in prepared:
        gt = video.gt
        try:
            pred = load_prediction(directory, gt.name, gt.num_tracks, gt.num_frames, vis_threshold)
        except PredictionError as exc:
            errors.append(str(exc))
        else:
            pred256 = rescale_points(pred.tracks, gt.width, gt.height)
            acc.add(video, pred256, pred.occluded, query_mode)
        if advance is not None:
            advance()
    result = _summarise(name, directory, acc)
    result.errors = errors
    extra = unknown_predictions(directory, {v.gt.name for v in prepared})
    if extra:
        result.warnings.append(
            f"{len(extra)} prediction file(s) match no ground-truth video: " + ", ".join(extra)
        )
    return result


def evaluate(
    gt: GroundTruthSet,
    directories: Sequence[Path],
    names: Sequence[str],
    query_mode: str = "first",
    vis_threshold: float = 0.5,
    advance: Callable[[], None] | None = None,
) -> EvaluationReport:
    """Evaluate each prediction directory under its name; ``advance`` ticks once per video."""
    if len(directories) != len(names):
        raise ValueError(f"{len(names)} names for {len(directories)} prediction directories")
    prepared = prepare_ground_truth(gt)
    trackers = [
        evaluate_tracker(prepared, d, n, query_mode, vis_threshold, advance)
        for d, n in zip(directories, names, strict=True)
    ]
    return EvaluationReport(
        gt_root=gt.root,
        query_mode=query_mode,
        vis_threshold=vis_threshold,
        gt_videos=len(gt.videos),
        gt_tracks=gt.num_tracks,
        gt_errors=list(gt.errors),
        trackers=trackers,
    )
