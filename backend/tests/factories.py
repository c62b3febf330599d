"""Test data built through the real services (no hand-made rows where a service exists)."""

from __future__ import annotations

from pathlib import Path

from tracklabel.db import Database
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.queries import service as query_service
from tracklabel.synth import SynthPaths, SynthVideo, generate, write_synthetic


def synth_video(
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    *,
    frames: int = 12,
    width: int = 256,
    height: int = 192,
    seed: int = 7,
    dataset: str = "synth",
    name: str = "s",
    stamp: bool = False,
) -> tuple[int, SynthVideo, SynthPaths]:
    """A synthetic video ingested from its frame folder; returns (video id, video, paths)."""
    video = generate(seed, frames, width, height, num_objects=3, stamp=stamp)
    paths = write_synthetic(video, tmp_path / f"synth-{name}", name=name)
    with db.session() as s:
        ds = media_service.get_or_create_dataset(s, dataset)
        result = media_service.ingest(
            s, store, ds, paths.frames_dir, media_service.IngestOptions(95, 10**9), name=name
        )
        return result.video.id, video, paths


def manual_queries(
    db: Database, store: MediaStore, video_id: int, points: list[tuple[int, float, float]]
) -> list[int]:
    """Add queries (frame, x, y) by hand; returns their track ids."""
    from tracklabel.queries import repository

    with db.session() as s:
        video = media_service.get_video(s, video_id)
        ids = [
            query_service.add_manual(s, store, video, frame=f, x=x, y=y).id for f, x, y in points
        ]
        return [repository.query_state(s, qid)[0] for qid in ids]
