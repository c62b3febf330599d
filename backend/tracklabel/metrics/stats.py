"""Dataset statistics of the paper's Tables 1, 2, 6 and 7 (METRICS.md "Dataset statistics").

Input is plain arrays per video (:class:`VideoTracks`), so the same code serves the ITTO file tree
(``tracklabel.evaluation.command.stats_from_itto_root``) and the database-backed export.

Conventions where the paper leaves a choice (documented in the JSON and the Markdown as well):

- track duration = frames of the track's video (the track arrays span the whole video);
- frame-to-frame displacement = mean ‖p(t) − p(t−1)‖ over consecutive frames both visible;
  frame-to-start = mean ‖p(t) − p(t₀)‖ over visible frames t after the first visible frame t₀;
  a track without such a sample counts as 0, as in the motion partition;
- "normalised" = % of the native frame diagonal and "pixels" = native pixels (Table 7); mean and
  std (population, ddof 0) are over tracks of the per-track means;
- static = frame-to-frame displacement ≤ 1.5 % of the native diagonal (Table 1);
- motion bucket shares use the evaluation's motion partition (256×256 scale), so they count the
  same tracks as the partitioned metrics (Table 6);
- objects per video come from masks where a video has them, else from distinct track object ids.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tracklabel.metrics.bor import FrameBoxes, video_bor, video_bor_of_boxes
from tracklabel.metrics.partitions import (
    MOTION_BUCKETS,
    mean_step_displacement,
    motion_bucket,
    occlusion_rate_percent,
    reappearance_counts,
    snap_percent,
    track_motion_percent,
)
from tracklabel.metrics.tapvid import FloatArray, rescale_points

STATIC_THRESHOLD_PERCENT = 1.5


@dataclass
class VideoTracks:
    """One video's tracks: ``tracks`` [N, T, 2] (x, y native pixels), ``visible`` [N, T] bool.

    ``object_ids`` has a negative value (or None in a list) for tracks without an object; ``masks``
    is an iterable of [H, W] integer label arrays (0 = background), consumed once.
    """

    name: str
    tracks: ArrayLike
    visible: ArrayLike
    width: int
    height: int
    kinds: Sequence[str] = ()
    object_ids: Sequence[int | None] | ArrayLike | None = None
    masks: Iterable[ArrayLike] | None = None
    # Instead of masks: each frame's object labels and boxes (bor.FrameBoxes), as stored.
    boxes: Iterable[FrameBoxes] | None = None


@dataclass(frozen=True)
class DisplacementStats:
    normalised_mean: float  # % of the frame diagonal
    normalised_std: float
    pixels_mean: float
    pixels_std: float


@dataclass(frozen=True)
class BorStats:
    videos: int  # videos with at least one mask frame showing an object
    video_mean: float
    video_std: float
    object_mean: float
    object_std: float


@dataclass(frozen=True)
class DatasetStats:
    num_videos: int
    num_tracks: int
    total_frames: int
    mean_track_duration: float | None
    static_share: float | None  # % of tracks
    reappearance_mean: float | None
    occlusion_rate_mean: float | None  # % of frames
    objects_per_video: float | None
    objects_source: str | None  # "masks", "object_ids", "masks+object_ids" or None
    motion_buckets: dict[str, float | None]  # % of tracks per bucket
    frame_to_start: DisplacementStats | None
    frame_to_frame: DisplacementStats | None
    bor: BorStats | None
    tracks_per_kind: dict[str, int] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self)


def _object_id_array(object_ids: Sequence[int | None] | ArrayLike | None, n: int) -> np.ndarray:
    if object_ids is None:
        return np.full(n, -1, dtype=np.int64)
    values = [-1 if v is None else int(v) for v in np.asarray(object_ids, dtype=object).ravel()]
    if len(values) != n:
        raise ValueError(f"{len(values)} object ids for {n} tracks")
    return np.asarray(values, dtype=np.int64)


def frame_to_start_displacement(tracks: ArrayLike, visible: ArrayLike) -> FloatArray:
    """Mean ‖p(t) − p(t₀)‖ over visible t > t₀ (t₀ = first visible frame), 0 without a sample."""
    pts = np.asarray(tracks, dtype=np.float64)
    vis = np.asarray(visible, dtype=bool)
    n, t = vis.shape
    if n == 0 or t == 0:
        return np.zeros(n)
    first = np.argmax(vis, axis=1)
    start = pts[np.arange(n), first]
    dist = np.linalg.norm(pts - start[:, None, :], axis=-1)
    sample = vis & (np.arange(t) > first[:, None])
    count = sample.sum(axis=1)
    total = np.sum(dist, axis=1, where=sample)
    out: FloatArray = np.divide(total, count, out=np.zeros(n), where=count > 0)
    return out


def _displacement(pixels: FloatArray, normalised: FloatArray) -> DisplacementStats | None:
    if len(pixels) == 0:
        return None
    return DisplacementStats(
        normalised_mean=float(normalised.mean()),
        normalised_std=float(normalised.std()),
        pixels_mean=float(pixels.mean()),
        pixels_std=float(pixels.std()),
    )


def _mean(values: list[float] | FloatArray) -> float | None:
    return float(np.mean(values)) if len(values) else None


def compute_dataset_stats(videos: Iterable[VideoTracks]) -> DatasetStats:
    durations, occ, reapp, f2f_px, f2f_norm, f2s_px, f2s_norm, motion = ([] for _ in range(8))
    kinds: dict[str, int] = {}
    objects: list[float] = []
    sources: set[str] = set()
    video_bors: list[float] = []
    object_bors: list[float] = []
    num_videos = total_frames = 0
    for video in videos:
        pts = np.asarray(video.tracks, dtype=np.float64)
        vis = np.asarray(video.visible, dtype=bool)
        if pts.ndim != 3 or pts.shape[-1] != 2 or pts.shape[:2] != vis.shape:
            raise ValueError(f"{video.name}: tracks {pts.shape} and visible {vis.shape} disagree")
        n, t = vis.shape
        num_videos += 1
        total_frames += t
        diagonal = float(np.hypot(video.width, video.height))
        durations.append(np.full(n, float(t)))
        occ.append(occlusion_rate_percent(vis))
        reapp.append(reappearance_counts(vis).astype(np.float64))
        step = mean_step_displacement(pts, vis)
        f2f_px.append(step)
        f2f_norm.append(100.0 * step / diagonal)
        start = frame_to_start_displacement(pts, vis)
        f2s_px.append(start)
        f2s_norm.append(100.0 * start / diagonal)
        motion.append(track_motion_percent(rescale_points(pts, video.width, video.height), vis))
        for kind in video.kinds:
            kinds[kind] = kinds.get(kind, 0) + 1
        oid = _object_id_array(video.object_ids, n)
        if video.boxes is not None or video.masks is not None:
            vb = (
                video_bor_of_boxes(video.boxes)
                if video.boxes is not None
                else video_bor(video.masks or ())
            )
            objects.append(float(vb.objects))
            sources.add("masks")
            if vb.video_bor is not None and vb.object_bor is not None:
                video_bors.append(vb.video_bor)
                object_bors.append(vb.object_bor)
        elif video.object_ids is not None:
            objects.append(float(len(np.unique(oid[oid >= 0]))))
            sources.add("object_ids")
    cat = [np.concatenate(x) if x else np.zeros(0) for x in (durations, occ, reapp, f2f_px)]
    dur_all, occ_all, reapp_all, f2f_px_all = cat
    f2f_norm_all = np.concatenate(f2f_norm) if f2f_norm else np.zeros(0)
    f2s_px_all = np.concatenate(f2s_px) if f2s_px else np.zeros(0)
    f2s_norm_all = np.concatenate(f2s_norm) if f2s_norm else np.zeros(0)
    motion_all = np.concatenate(motion) if motion else np.zeros(0)
    num_tracks = len(dur_all)
    buckets = np.bincount(motion_bucket(motion_all), minlength=len(MOTION_BUCKETS))
    bor = None
    if video_bors:
        bor = BorStats(
            videos=len(video_bors),
            video_mean=float(np.mean(video_bors)),
            video_std=float(np.std(video_bors)),
            object_mean=float(np.mean(object_bors)),
            object_std=float(np.std(object_bors)),
        )
    static = snap_percent(f2f_norm_all) <= STATIC_THRESHOLD_PERCENT
    return DatasetStats(
        num_videos=num_videos,
        num_tracks=num_tracks,
        total_frames=total_frames,
        mean_track_duration=_mean(dur_all),
        static_share=100.0 * float(static.mean()) if num_tracks else None,
        reappearance_mean=_mean(reapp_all),
        occlusion_rate_mean=_mean(occ_all),
        objects_per_video=_mean(objects),
        objects_source="+".join(sorted(sources)) or None,
        motion_buckets={
            label: (100.0 * float(buckets[k]) / num_tracks if num_tracks else None)
            for k, label in enumerate(MOTION_BUCKETS)
        },
        frame_to_start=_displacement(f2s_px_all, f2s_norm_all),
        frame_to_frame=_displacement(f2f_px_all, f2f_norm_all),
        bor=bor,
        tracks_per_kind=kinds,
    )


def _fmt(value: float | None, digits: int = 1, suffix: str = "") -> str:
    return "–" if value is None else f"{value:,.{digits}f}{suffix}"


def render_stats_markdown(stats: DatasetStats, title: str = "Dataset") -> str:
    """The statistics as the paper's tables (1, 2, 6, 7) in Markdown."""
    lines = [
        "## Dataset statistics (Table 1)",
        "",
        "| Dataset | Num Tracks | Static Points | Reapp Count | Objs per Video | Track Duration "
        "| Num Videos | Occlusion Rate | Total Frames |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        f"| {title} | {stats.num_tracks:,} | {_fmt(stats.static_share, 1, '%')} "
        f"| {_fmt(stats.reappearance_mean, 2)} | {_fmt(stats.objects_per_video, 1)} "
        f"| {_fmt(stats.mean_track_duration, 1)} | {stats.num_videos:,} "
        f"| {_fmt(stats.occlusion_rate_mean, 1, '%')} | {stats.total_frames:,} |",
        "",
        "## Object complexity (Table 2)",
        "",
        "| Dataset | Video BOR Mean | Video BOR Std | Obj BOR Mean | Obj BOR Std | Num Obj Masks |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    b = stats.bor
    bor_cells = (
        [_fmt(b.video_mean, 2), _fmt(b.video_std, 2), _fmt(b.object_mean, 2), _fmt(b.object_std, 2)]
        if b
        else ["–"] * 4
    )
    lines.append(f"| {title} | {' | '.join(bor_cells)} | {_fmt(stats.objects_per_video, 2)} |")
    lines += ["", "## Motion breakdown, % of tracks (Table 6)", ""]
    lines.append("| Dataset | " + " | ".join(MOTION_BUCKETS) + " |")
    lines.append("|---|" + "---:|" * len(MOTION_BUCKETS))
    lines.append(
        f"| {title} | " + " | ".join(_fmt(v) for v in stats.motion_buckets.values()) + " |"
    )
    lines += [
        "",
        "## Displacement (Table 7)",
        "",
        "| Dataset | f2s norm mean | f2s norm std | f2s px mean | f2s px std "
        "| f2f norm mean | f2f norm std | f2f px mean | f2f px std |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    cells: list[str] = []
    for d in (stats.frame_to_start, stats.frame_to_frame):
        values = (
            [d.normalised_mean, d.normalised_std, d.pixels_mean, d.pixels_std] if d else [None] * 4
        )
        cells += [_fmt(v) for v in values]
    lines.append(f"| {title} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Normalised = % of the native frame diagonal; static = frame-to-frame ≤ 1.5 % of it; "
        "motion buckets at 256×256 as in the evaluation.",
    ]
    if stats.objects_source:
        lines.append(f"Objects per video from {stats.objects_source.replace('_', ' ')}.")
    if stats.tracks_per_kind:
        kinds = ", ".join(f"{k}: {v:,}" for k, v in stats.tracks_per_kind.items())
        lines.append(f"Tracks per query kind: {kinds}.")
    if stats.errors:
        lines += ["", "### Skipped videos", ""] + [f"- {e}" for e in stats.errors]
    return "\n".join(lines) + "\n"
