"""A dataset in the database built from synthetic videos, with revisions whose points are the
synthetic ground truth (phase 2, on top of a noisy phase 1), for the export tests."""

from __future__ import annotations

import datetime as dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.queries import mask_import
from tracklabel.queries import repository as query_repository
from tracklabel.synth import SynthVideo, generate, write_synthetic
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import encode_points

W, H, T = 128, 96, 10
OPTIONS = media_service.IngestOptions(95, 10**9)
T0 = dt.datetime(2025, 1, 1, tzinfo=dt.UTC)


@dataclass
class BuiltVideo:
    name: str
    video_id: int
    synth: SynthVideo
    kinds: list[str]
    visible: np.ndarray  # [N, T] as the revisions hold it
    query_frames: np.ndarray  # [N]
    track_ids: list[int]  # per synthetic point, in its order
    unlabelled_track_id: int | None = None


@dataclass
class BuiltDataset:
    dataset_id: int
    name: str
    videos: dict[str, BuiltVideo] = field(default_factory=dict)


def _kinds(object_ids: np.ndarray) -> list[str]:
    kinds = []
    for i, oid in enumerate(object_ids):
        kinds.append("background" if oid == 0 else ("gradient", "random")[i % 2])
    kinds[1] = "manual"  # goes to the random file
    return kinds


def _add_video(
    db: Database,
    store: MediaStore,
    tmp: Path,
    dataset_id: int,
    name: str,
    seed: int,
    *,
    masks: bool,
    background: int,
    users: tuple[int, int],
) -> BuiltVideo:
    synth = generate(
        seed, T, W, H, num_objects=2, points_per_object=4, background_points=background
    )
    paths = write_synthetic(synth, tmp / name, name=name)
    worker, refiner = users
    with db.session() as s:
        ds = media_service.get_dataset(s, dataset_id)
        video = media_service.ingest(
            s, store, ds, paths.frames_dir, OPTIONS, name=name, fps=synth.fps
        ).video
        if masks:
            mask_import.import_mask_dir(s, store, video, paths.masks_dir)
        objects = query_repository.objects_by_label(s, video.id)
        kinds = _kinds(synth.point_object_ids)
        visible = ~synth.occluded
        query_frames = synth.query_points[:, 0].astype(int)
        # One track the annotators saw only from frame 3 on, queried there: frames before it
        # must carry the query point.
        visible[2, :3] = False
        query_frames[2] = 3
        track_ids = []
        for i, kind in enumerate(kinds):
            qf = int(query_frames[i])
            label = int(synth.point_object_ids[i])
            obj = objects.get(label) if label else None
            q = Query(
                video_id=video.id,
                object_id=obj.id if obj else None,
                kind=kind,
                frame=qf,
                x=float(synth.target_points[i, qf, 0]),
                y=float(synth.target_points[i, qf, 1]),
                origin="algorithmic",
            )
            s.add(q)
            s.flush()
            track = Track(query_id=q.id, video_id=video.id)
            s.add(track)
            s.flush()
            rough = TrackRevision(
                track_id=track.id,
                phase=1,
                author_id=worker,
                num_frames=T,
                points=encode_points(synth.target_points[i] + 1.5, visible[i]),
                created_at=T0,
            )
            s.add(rough)
            s.flush()
            # Track 0: frames 3, 4 are an assist's unconfirmed proposals, 8, 9 confirmed ones
            # (the point is hidden at 3 and visible at 4, 8 and 9 in both videos).
            meta = {"machine_frames": [3, 4], "confirmed_frames": [8, 9]} if i == 0 else {}
            refined = TrackRevision(
                track_id=track.id,
                phase=2,
                author_id=refiner,
                parent_id=rough.id,
                num_frames=T,
                points=encode_points(synth.target_points[i], visible[i]),
                meta=meta,
                created_at=T0 + dt.timedelta(hours=1),
            )
            s.add(refined)
            s.flush()
            track.head_revision_id = refined.id
            track_ids.append(track.id)
        # A query nobody has labelled yet: the export skips it and says so.
        q = Query(video_id=video.id, kind="random", frame=0, x=10.5, y=10.5, origin="manual")
        s.add(q)
        s.flush()
        lonely = Track(query_id=q.id, video_id=video.id)
        s.add(lonely)
        s.flush()
        return BuiltVideo(name, video.id, synth, kinds, visible, query_frames, track_ids, lonely.id)


def build_dataset(db: Database, store: MediaStore, tmp: Path, name: str = "synth") -> BuiltDataset:
    """Two videos: "alpha" with masks and background tracks, "beta" without either."""
    with db.session() as s:
        worker = auth_service.create_worker(s, display_name="Crowd Worker", external_id=None).id
        refiner = auth_service.create_user(
            s, username="expert", password="expert-password-1", role=Role.refiner
        ).id
        dataset_id = media_service.create_dataset(s, name).id
    built = BuiltDataset(dataset_id, name)
    users = (worker, refiner)
    built.videos["alpha"] = _add_video(
        db, store, tmp, dataset_id, "alpha", 3, masks=True, background=3, users=users
    )
    built.videos["beta"] = _add_video(
        db, store, tmp, dataset_id, "beta", 5, masks=False, background=0, users=users
    )
    return built
