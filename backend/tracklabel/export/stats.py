"""Dataset statistics (METRICS.md "Dataset statistics") of a dataset in the database.

The tracks are the ones an export with the same revision policy would write, with the same
positions (occluded frames carried), and the masks are the stored ones, so the numbers equal
those of ``tracklabel stats`` on the exported ITTO folder.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import nullcontext
from dataclasses import dataclass
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from tracklabel.export.plan import ExportPlan, SessionFactory, VideoArrays, VideoPlan, iter_arrays
from tracklabel.export.policy import RevisionPolicy
from tracklabel.export.service import plan_export
from tracklabel.media.service import get_dataset
from tracklabel.media.storage import MediaStore
from tracklabel.metrics.partitions import MOTION_BUCKETS
from tracklabel.metrics.stats import DatasetStats, VideoTracks, compute_dataset_stats
from tracklabel.queries.masks import load_mask_png


@dataclass(frozen=True)
class StoredMasks:
    """A video's stored masks, read lazily in frame order each time it is iterated (the report
    goes over them twice: per video and for the whole dataset; one video's masks can be larger
    than memory)."""

    store: MediaStore
    storage_key: str
    num_frames: int
    width: int
    height: int

    def __iter__(self) -> Iterator[np.ndarray]:
        for t in range(self.num_frames):
            yield load_mask_png(
                self.store.mask_path(self.storage_key, t), (self.width, self.height)
            )


def video_tracks(store: MediaStore, video: VideoPlan, arrays: VideoArrays) -> VideoTracks:
    v = video.video
    masks = StoredMasks(store, v.storage_key, v.num_frames, v.width, v.height)
    return VideoTracks(
        name=v.name,
        tracks=arrays.xy,
        visible=arrays.visible,
        width=v.width,
        height=v.height,
        kinds=[t.kind for t in video.tracks],
        object_ids=[t.object_label for t in video.tracks],
        masks=masks if v.has_masks else None,
    )


def dataset_stats(sessions: SessionFactory, store: MediaStore, plan: ExportPlan) -> DatasetStats:
    return compute_dataset_stats(
        video_tracks(store, video, arrays) for video, arrays in iter_arrays(sessions, plan)
    )


DEFINITIONS = {
    "num_tracks": "tracks exported with the revision policy (tracks without one are skipped)",
    "mean_track_duration": "frames per track (a track spans its whole video)",
    "static_share": "% of tracks whose mean frame-to-frame displacement is ≤ 1.5% of the diagonal",
    "reappearance_mean": "occluded → visible transitions per track, mean",
    "occlusion_rate_mean": "% of a track's frames that are occluded, mean over tracks",
    "objects_per_video": "distinct mask labels per video (else distinct track object ids)",
    "motion_buckets": "% of tracks per motion bucket: mean frame-to-frame displacement as % of "
    "the 256×256 diagonal, the evaluation's motion partition",
    "frame_to_start": "mean distance from the first visible position, per track; normalised = "
    "% of the native diagonal, pixels = native pixels; mean and std over tracks",
    "frame_to_frame": "mean displacement between consecutive visible frames, per track; same "
    "units as frame_to_start",
    "bor": "bounding-box occlusion rate from the masks: video BOR = overlap / union of the "
    "objects' boxes per frame, averaged; object BOR = share of a box covered by other boxes",
}


def stats_report(
    session: Session, store: MediaStore, dataset_id: int, policy: RevisionPolicy
) -> dict[str, Any]:
    """The whole dataset and each video, with the definitions, for the admin page's charts."""
    plan = plan_export(session, get_dataset(session, dataset_id), policy)
    rows: list[dict[str, Any]] = []
    tracks: list[VideoTracks] = []
    for video, arrays in iter_arrays(lambda: nullcontext(session), plan):
        vt = video_tracks(store, video, arrays)
        tracks.append(vt)
        v = video.video
        rows.append(
            {
                "video_id": v.id,
                "name": v.name,
                "num_frames": v.num_frames,
                "width": v.width,
                "height": v.height,
                "has_masks": v.has_masks,
                "skipped_tracks": sum(s.video == v.name for s in plan.skipped),
                "stats": compute_dataset_stats([vt]).to_json_dict(),
            }
        )
    return {
        "dataset": {"id": plan.dataset_id, "name": plan.dataset_name},
        "revision_policy": plan.policy.value,
        "skipped_tracks": len(plan.skipped),
        "motion_bucket_labels": list(MOTION_BUCKETS),
        "definitions": DEFINITIONS,
        "overall": compute_dataset_stats(tracks).to_json_dict(),
        "videos": rows,
    }
