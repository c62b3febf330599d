"""Response models of the export domain (typed, so the frontend's generated client knows them)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel


class DisplacementOut(BaseModel):
    normalised_mean: float  # % of the native frame diagonal
    normalised_std: float
    pixels_mean: float
    pixels_std: float


class BorOut(BaseModel):
    videos: int
    video_mean: float
    video_std: float
    object_mean: float
    object_std: float


class StatsOut(BaseModel):
    """tracklabel.metrics.stats.DatasetStats; percentages are 0–100."""

    num_videos: int
    num_tracks: int
    total_frames: int
    mean_track_duration: float | None
    static_share: float | None
    reappearance_mean: float | None
    occlusion_rate_mean: float | None
    objects_per_video: float | None
    objects_source: str | None
    motion_buckets: dict[str, float | None]
    frame_to_start: DisplacementOut | None
    frame_to_frame: DisplacementOut | None
    bor: BorOut | None
    tracks_per_kind: dict[str, int]
    errors: list[str]


class DatasetRef(BaseModel):
    id: int
    name: str


class ProvenanceFramesOut(BaseModel):
    """Frames per provenance (tracklabel.tracks.provenance)."""

    human: int
    confirmed: int
    unconfirmed: int


class VideoStatsOut(BaseModel):
    video_id: int
    name: str
    num_frames: int
    width: int
    height: int
    has_masks: bool
    skipped_tracks: int
    stats: StatsOut
    provenance_frames: ProvenanceFramesOut


class DatasetStatsOut(BaseModel):
    dataset: DatasetRef
    revision_policy: Literal["accepted", "newest", "phase1", "phase2", "phase3"]
    unconfirmed: Literal["keep", "omit"]
    skipped_tracks: int
    motion_bucket_labels: list[str]  # the keys of motion_buckets, in bucket order
    definitions: dict[str, str]  # what each figure means, for tooltips and captions
    overall: StatsOut
    provenance_frames: ProvenanceFramesOut
    videos: list[VideoStatsOut]
