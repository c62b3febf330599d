"""Per-campaign and per-queue copies of gold videos.

An imported gold video is never given to annotators itself: each campaign or refinement queue
that uses it gets a copy (a new video row with a new storage key, its own objects, queries,
tracks and ground truth). So a worker or refiner who works in several campaigns or queues never
meets the same video id, frame URL, ETag or cached frame twice — which a real video, ingested
once, never shows either — and each campaign's or queue's revisions of gold tracks stay on its
own copy. Frames are hard-linked (immutable files: no extra disk), copied where the file system
cannot link.
"""

from __future__ import annotations

import logging
import os
import shutil
from pathlib import Path

from sqlalchemy.orm import Session

from tracklabel.db import on_rollback
from tracklabel.gold import repository
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media.models import ObjectFrameStat, Video, VideoObject
from tracklabel.media.storage import MediaStore
from tracklabel.queries import repository as query_repository
from tracklabel.refine.models import RefineQueue
from tracklabel.tasks.models import Campaign
from tracklabel.tracks.models import Query, Track

log = logging.getLogger(__name__)


def _link_tree(src: Path, dst: Path) -> None:
    for path in src.rglob("*"):
        target = dst / path.relative_to(src)
        if path.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        try:
            os.link(path, target)
        except OSError:
            shutil.copy2(path, target)


def _copy_objects(session: Session, original: Video, copy: Video) -> dict[int, int]:
    """Objects and their per-frame statistics; returns old object id → new object id."""
    mapping: dict[int, int] = {}
    for obj in query_repository.list_objects(session, original.id):
        new = VideoObject(
            video_id=copy.id,
            label=obj.label,
            name=obj.name,
            is_moving=obj.is_moving,
            max_centroid_shift=obj.max_centroid_shift,
            first_frame=obj.first_frame,
            last_frame=obj.last_frame,
            frames_present=obj.frames_present,
        )
        session.add(new)
        session.flush()
        mapping[obj.id] = new.id
        session.add_all(
            ObjectFrameStat(
                object_id=new.id,
                frame=s.frame,
                area=s.area,
                x0=s.x0,
                y0=s.y0,
                x1=s.x1,
                y1=s.y1,
                cx=s.cx,
                cy=s.cy,
            )
            for s in query_repository.object_frame_stats(session, obj.id)
        )
    return mapping


def copy_gold_video(
    session: Session,
    store: MediaStore,
    original: Video,
    gold: GoldVideo,
    *,
    campaign: Campaign | None = None,
    queue: RefineQueue | None = None,
    dataset_id: int | None = None,
    name: str | None = None,
) -> Video:
    """A copy of the gold video ``original`` for ``campaign`` or ``queue`` (one of them), with
    its tracks' ground truth; in ``dataset_id`` under ``name`` if given (else the original's
    dataset, and its name with the campaign's id)."""
    if (campaign is None) == (queue is None):
        raise ValueError("a gold copy is for one campaign or one queue")
    if name is None and campaign is not None:
        name = f"{original.name} · campaign {campaign.id}"
    elif name is None and queue is not None:
        name = f"{original.name} · queue {queue.id}"
    assert name is not None
    key, staging = store.new_staging_dir()
    try:
        _link_tree(store.video_dir(original.storage_key), staging)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    session.connection()  # a transaction to roll back, so that the callback below runs
    store.publish(key, staging)
    on_rollback(session, lambda: store.remove_video(key))
    copy = Video(
        dataset_id=dataset_id if dataset_id is not None else original.dataset_id,
        name=name[:255],
        source_kind=original.source_kind,
        source_name=original.source_name,
        width=original.width,
        height=original.height,
        fps=original.fps,
        num_frames=original.num_frames,
        header_frames=original.header_frames,
        sha256=original.sha256,
        storage_key=key,
        frame_format=original.frame_format,
        masks_imported_at=original.masks_imported_at,
    )
    session.add(copy)
    session.flush()
    objects = _copy_objects(session, original, copy)
    for g, _track, q in repository.gold_tracks_of_video(session, original.id):
        query = Query(
            video_id=copy.id,
            object_id=objects.get(q.object_id) if q.object_id is not None else None,
            kind=q.kind,
            frame=q.frame,
            x=q.x,
            y=q.y,
            bbox=q.bbox,
            origin=q.origin,
        )
        session.add(query)
        session.flush()
        track = Track(query_id=query.id, video_id=copy.id)
        session.add(track)
        session.flush()
        session.add(
            GoldTrack(
                track_id=track.id,
                video_id=copy.id,
                source_row=g.source_row,
                num_frames=g.num_frames,
                points=g.points,
            )
        )
    session.add(
        GoldVideo(
            video_id=copy.id,
            source_format=gold.source_format,
            source_name=gold.source_name,
            source_video_id=original.id,
            campaign_id=campaign.id if campaign is not None else None,
            queue_id=queue.id if queue is not None else None,
            meta=gold.meta,
        )
    )
    session.flush()
    log.info(
        "gold.copied video_id=%s copy_id=%s campaign_id=%s queue_id=%s",
        original.id,
        copy.id,
        campaign.id if campaign is not None else None,
        queue.id if queue is not None else None,
    )
    return copy
