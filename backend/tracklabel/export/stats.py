"""Dataset statistics (METRICS.md "Dataset statistics") of a dataset in the database.

The tracks are the ones an export with the same revision policy would write, with the same
positions (occluded frames carried), and the masks are the stored ones, so the numbers equal
those of ``tracklabel stats`` on the exported ITTO folder.
"""

from __future__ import annotations

from contextlib import nullcontext
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from tracklabel.export.plan import (
    ExportPlan,
    SessionFactory,
    VideoArrays,
    VideoInfo,
    VideoPlan,
    iter_arrays,
)
from tracklabel.export.policy import RevisionPolicy, Unconfirmed
from tracklabel.export.service import plan_export
from tracklabel.media.service import get_dataset
from tracklabel.metrics.bor import FrameBoxes
from tracklabel.metrics.partitions import MOTION_BUCKETS
from tracklabel.metrics.stats import DatasetStats, VideoTracks, compute_dataset_stats
from tracklabel.queries import repository as query_repository
from tracklabel.tracks.provenance import NAMES, counts


def stored_boxes(session: Session, video: VideoInfo) -> list[FrameBoxes]:
    """Each frame's object labels and boxes, as stored when the masks were imported (the same
    boxes the mask files give, without decoding a frame of them)."""
    by_frame: list[tuple[list[int], list[list[int]]]] = [([], []) for _ in range(video.num_frames)]
    for frame, label, x0, y0, x1, y1 in query_repository.video_boxes(session, video.id):
        if 0 <= frame < video.num_frames:
            by_frame[frame][0].append(label)
            by_frame[frame][1].append([y0, x0, y1 - 1, x1 - 1])  # bor: inclusive (y, x)
    return [
        (np.array(labels, dtype=np.int64), np.array(boxes, dtype=np.int64).reshape(-1, 4))
        for labels, boxes in by_frame
    ]


def video_tracks(session: Session, video: VideoPlan, arrays: VideoArrays) -> VideoTracks:
    v = video.video
    return VideoTracks(
        name=v.name,
        tracks=arrays.xy,
        visible=arrays.visible,
        width=v.width,
        height=v.height,
        kinds=[t.kind for t in video.tracks],
        object_ids=[t.object_label for t in video.tracks],
        boxes=stored_boxes(session, v) if v.has_masks else None,
    )


def _with_boxes(sessions: SessionFactory, video: VideoPlan, arrays: VideoArrays) -> VideoTracks:
    with sessions() as session:
        return video_tracks(session, video, arrays)


def dataset_stats(sessions: SessionFactory, plan: ExportPlan) -> DatasetStats:
    return compute_dataset_stats(
        _with_boxes(sessions, video, arrays) for video, arrays in iter_arrays(sessions, plan)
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
    "provenance_frames": "frames of the tracks by provenance: human, confirmed (an assist's "
    "proposal a person confirmed), unconfirmed (an assist's proposal nobody confirmed); with "
    "unconfirmed=omit every other figure leaves the unconfirmed frames out (as not visible)",
}


def provenance_frames(arrays: VideoArrays) -> dict[str, int]:
    """Frames of the exported tracks per provenance (human / confirmed / unconfirmed)."""
    return counts(arrays.provenance)


def stats_report(
    session: Session,
    dataset_id: int,
    policy: RevisionPolicy,
    unconfirmed: Unconfirmed = Unconfirmed.keep,
) -> dict[str, Any]:
    """The whole dataset and each video, with the definitions, for the admin page's charts.

    Split by provenance: the frame counts per provenance, and with ``unconfirmed=omit`` the
    statistics of the tracks without the frames an assist proposed and nobody confirmed
    (left out as the export leaves them out: as not visible)."""
    plan = plan_export(session, get_dataset(session, dataset_id), policy, unconfirmed)
    rows: list[dict[str, Any]] = []
    tracks: list[VideoTracks] = []
    total = dict.fromkeys(NAMES, 0)
    for video, arrays in iter_arrays(lambda: nullcontext(session), plan):
        vt = video_tracks(session, video, arrays)
        tracks.append(vt)
        frames = provenance_frames(arrays)
        for name, n in frames.items():
            total[name] += n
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
                "provenance_frames": frames,
            }
        )
    return {
        "dataset": {"id": plan.dataset_id, "name": plan.dataset_name},
        "revision_policy": plan.policy.value,
        "unconfirmed": unconfirmed.value,
        "skipped_tracks": len(plan.skipped),
        "motion_bucket_labels": list(MOTION_BUCKETS),
        "definitions": DEFINITIONS,
        "overall": compute_dataset_stats(tracks).to_json_dict(),
        "provenance_frames": total,
        "videos": rows,
    }
