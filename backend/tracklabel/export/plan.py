"""What an export (or the DB statistics) contains: videos, tracks in file order, chosen revisions.

The plan holds everything but the points, so it is cheap to build inside a request; the points
are loaded one video at a time while the files are written (:func:`load_arrays`).
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray
from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.evaluation.itto import KINDS
from tracklabel.export import repository
from tracklabel.export.arrays import BoolArray, Float32Array, carry_occluded
from tracklabel.export.policy import (
    RevisionInfo,
    RevisionPolicy,
    chain_annotators,
    choose_revision,
    revision_chain,
    skip_reason,
)
from tracklabel.media.models import Dataset, Video
from tracklabel.tracks.points import decode_points
from tracklabel.tracks.provenance import (
    CONFIRMED_KEY,
    UNCONFIRMED_KEY,
    Provenance,
    ProvenanceArray,
    frame_provenance,
)


def file_kind(kind: str) -> str:
    """The .npy file a query kind goes to: manual (and anything untyped) goes with random."""
    return kind if kind in KINDS else "random"


@dataclass(frozen=True)
class VideoInfo:
    id: int
    name: str
    storage_key: str
    width: int
    height: int
    fps: float
    num_frames: int
    source_name: str
    has_masks: bool
    frame_format: str

    @classmethod
    def of(cls, v: Video) -> VideoInfo:
        return cls(
            v.id,
            v.name,
            v.storage_key,
            v.width,
            v.height,
            v.fps,
            v.num_frames,
            v.source_name,
            v.masks_imported_at is not None,
            v.frame_format,
        )


@dataclass(frozen=True)
class TrackPlan:
    track_id: int
    kind: str
    object_label: int | None
    query_frame: int
    query_xy: tuple[float, float]
    revision_id: int
    phase: int
    annotators: tuple[str, ...]
    machine_frames: tuple[int, ...] | None
    confirmed_frames: tuple[int, ...] | None

    def provenance(self, num_frames: int) -> ProvenanceArray:
        """Per-frame codes (tracks/provenance.py) of the chosen revision."""
        return frame_provenance(
            {
                UNCONFIRMED_KEY: list(self.machine_frames or ()),
                CONFIRMED_KEY: list(self.confirmed_frames or ()),
            },
            num_frames,
        )

    @property
    def file_kind(self) -> str:
        return file_kind(self.kind)


@dataclass(frozen=True)
class SkippedTrack:
    video: str
    track_id: int
    reason: str


@dataclass
class VideoPlan:
    video: VideoInfo
    tracks: list[TrackPlan]  # concatenated order: gradient, random (+ manual), background


@dataclass
class ExportPlan:
    dataset_id: int
    dataset_name: str
    policy: RevisionPolicy
    # Leave out the frames an assist proposed and nobody confirmed (see load_arrays).
    omit_unconfirmed: bool = False
    videos: list[VideoPlan] = field(default_factory=list)
    skipped: list[SkippedTrack] = field(default_factory=list)

    @property
    def num_tracks(self) -> int:
        return sum(len(v.tracks) for v in self.videos)

    @property
    def total_frames(self) -> int:
        return sum(v.video.num_frames for v in self.videos)


def _check_path_name(name: str, what: str) -> None:
    # Names become folder and file names; ingest allows "." and "..", which must not.
    if name in {".", ".."} or name != name.strip():
        raise InvalidInput(f"{what} name {name!r} cannot be used as a file name in an export")


def _plan_video(
    session: Session, video: Video, policy: RevisionPolicy
) -> tuple[VideoPlan, list[SkippedTrack]]:
    infos = repository.list_revision_infos(session, video.id)
    by_track: dict[int, list[RevisionInfo]] = defaultdict(list)
    for info in infos:
        by_track[info.track_id].append(info)
    by_id = {info.id: info for info in infos}
    names = repository.user_names(session, {i.author_id for i in infos if i.author_id is not None})
    chosen: list[tuple[int, TrackPlan]] = []
    skipped: list[SkippedTrack] = []
    for row in repository.list_tracks(session, video.id):
        revisions = by_track.get(row.track_id, [])
        pick = choose_revision(revisions, row.accepted_revision_id, policy)
        if pick is None:
            skipped.append(
                SkippedTrack(video.name, row.track_id, skip_reason(policy, bool(revisions)))
            )
            continue
        annotators = chain_annotators(revision_chain(pick, by_id), names)
        plan = TrackPlan(
            track_id=row.track_id,
            kind=row.kind,
            object_label=row.object_label,
            query_frame=row.frame,
            query_xy=(row.x, row.y),
            revision_id=pick.id,
            phase=pick.phase,
            annotators=tuple(annotators),
            machine_frames=pick.machine_frames,
            confirmed_frames=pick.confirmed_frames,
        )
        chosen.append((KINDS.index(plan.file_kind), plan))
    # A stable sort keeps query creation order within each file (the import preserves it).
    chosen.sort(key=lambda item: item[0])
    return VideoPlan(VideoInfo.of(video), [p for _, p in chosen]), skipped


def build_plan(
    session: Session, dataset: Dataset, policy: RevisionPolicy, *, omit_unconfirmed: bool = False
) -> ExportPlan:
    _check_path_name(dataset.name, "dataset")
    plan = ExportPlan(dataset.id, dataset.name, policy, omit_unconfirmed)
    for video in repository.list_videos(session, dataset.id):
        _check_path_name(video.name, "video")
        video_plan, skipped = _plan_video(session, video, policy)
        plan.videos.append(video_plan)
        plan.skipped.extend(skipped)
    return plan


@dataclass(frozen=True)
class VideoArrays:
    xy: Float32Array  # [N, T, 2] with occluded frames carried (arrays.carry_occluded)
    visible: BoolArray  # [N, T]
    provenance: NDArray[np.uint8]  # [N, T] tracks/provenance.py codes
    omitted: BoolArray  # [N, T] frames left out (exported as not visible, not labelled)


def load_arrays(session: Session, video: VideoPlan, omit_unconfirmed: bool = False) -> VideoArrays:
    """The video's tracks as exported. With ``omit_unconfirmed``, every frame whose position an
    assist proposed and nobody confirmed is left out: not visible, its position carried like
    an occluded frame's, and marked in ``omitted`` so each format can say "not labelled"."""
    t = video.video.num_frames
    stored = repository.revision_points(session, [tr.revision_id for tr in video.tracks])
    points = np.zeros((len(video.tracks), t, 3), dtype=np.float32)
    for k, track in enumerate(video.tracks):
        if track.revision_id not in stored:
            raise InvalidInput(f"revision {track.revision_id} disappeared during the export")
        num_frames, blob = stored[track.revision_id]
        if num_frames != t:
            raise InvalidInput(
                f"{video.video.name}: revision {track.revision_id} has {num_frames} frames, "
                f"the video {t}"
            )
        try:
            points[k] = decode_points(blob, num_frames)
        except ValueError as exc:
            raise InvalidInput(f"revision {track.revision_id}: {exc}") from exc
    query_xy = np.array([tr.query_xy for tr in video.tracks], dtype=np.float32).reshape(-1, 2)
    codes = np.array([tr.provenance(t) for tr in video.tracks], dtype=np.uint8).reshape(-1, t)
    omitted = (codes == Provenance.unconfirmed) & omit_unconfirmed
    xy, visible = carry_occluded(points[..., :2], (points[..., 2] > 0.5) & ~omitted, query_xy)
    return VideoArrays(xy, visible, codes, omitted)


SessionFactory = Callable[[], AbstractContextManager[Session]]


def iter_arrays(
    sessions: SessionFactory, plan: ExportPlan
) -> Iterator[tuple[VideoPlan, VideoArrays]]:
    """Each video's arrays, read in a short session of its own: a streamed download outlives the
    request's session, and one transaction held for a whole download would pin its snapshot
    (on SQLite, keep the WAL from being checkpointed) for as long as the client takes."""
    for video in plan.videos:
        with sessions() as session:
            arrays = load_arrays(session, video, plan.omit_unconfirmed)
        yield video, arrays
