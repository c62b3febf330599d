"""Gold fixtures: a real video with tracks and an imported gold video, both built through the
real services (ingest, manual queries, the gold importer)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from tests import factories
from tracklabel.db import Database
from tracklabel.gold.importer import GoldOptions, import_kubric
from tracklabel.gold.start import consensus_meta
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.phase1.consolidation import Answer, consolidate
from tracklabel.synth import SynthVideo, generate, write_synthetic
from tracklabel.tracks.models import Track, TrackRevision
from tracklabel.tracks.points import encode_points

T, W, H = 12, 256, 192  # the refinement world's videos


@dataclass(frozen=True)
class GoldSetup:
    real_video: int
    real_tracks: list[int]
    gold_video: int
    gold: SynthVideo


def import_gold(
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    video: SynthVideo,
    name: str = "g",
    dataset: str = "gold",
    fps: float | None = 30.0,
) -> int:
    """Import ``video`` as gold (at 30 fps, as the real frame folders here are ingested)."""
    paths = write_synthetic(video, tmp_path / f"gold-{name}", name=name)
    with db.session() as s:
        result = import_kubric(
            s,
            store,
            paths.root,
            media_service.IngestOptions(95, 10**9),
            dataset,
            GoldOptions(fps=fps),
        )
        return result.videos[0][0].id


@pytest.fixture
def gold_setup(db: Database, store: MediaStore, tmp_path: Path) -> GoldSetup:
    """A real 12-frame 256×192 video with 6 tracks, and a gold video of the same size."""
    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=12, dataset="real")
    points = [(0, 30.5 + 30 * i, 40.5 + 20 * i) for i in range(6)]
    tracks = factories.manual_queries(db, store, vid, points)
    gold = generate(21, 12, 256, 192, num_objects=2, points_per_object=6, background_points=2)
    return GoldSetup(vid, tracks, import_gold(db, store, tmp_path, gold), gold)


@dataclass
class World:
    real_videos: list[int]  # their tracks have a phase-1 consensus (ready for refinement)
    real_tracks: list[int]
    gold_videos: list[int]
    phase1_video: int  # a real video whose tracks still need phase 1 (for a campaign)


def add_consensus(db: Database, track_id: int, xy: np.ndarray, query_frame: int) -> int:
    """A track's phase-1 consensus of one crowd click per frame (the rules of
    phase1.consolidation, the meta phase1.revisions writes)."""
    answers = {
        t: [Answer(t, True, float(x), float(y))] for t, (x, y) in enumerate(xy) if t != query_frame
    }
    qx, qy = float(xy[query_frame, 0]), float(xy[query_frame, 1])
    result = consolidate(answers, len(xy), query_frame, (qx, qy))
    with db.session() as s:
        track = s.get(Track, track_id)
        assert track is not None
        rev = TrackRevision(
            track_id=track_id,
            phase=1,
            num_frames=len(xy),
            points=encode_points(result.positions(), result.visibility()),
            meta={"source": "phase1-consensus", **consensus_meta(result)},
        )
        s.add(rev)
        s.flush()
        track.head_revision_id = rev.id
        track.status = "phase1"
        return rev.id


def _real_video(db: Database, store: MediaStore, tmp: Path, name: str, seed: int) -> list[int]:
    vid, _v, _p = factories.synth_video(
        db, store, tmp, frames=T, name=name, seed=seed, dataset="real"
    )
    queries = [(0, 40.5 + 60 * i, 50.5 + 30 * i) for i in range(3)]
    tracks = factories.manual_queries(db, store, vid, queries)
    for track, (_f, qx, qy) in zip(tracks, queries, strict=True):
        xy = np.array([[qx + t, qy + 0.5 * t] for t in range(T)], np.float64)
        add_consensus(db, track, xy, 0)
    return tracks


@pytest.fixture
def world(db: Database, store: MediaStore, tmp_path: Path) -> World:
    """Two real 12-frame 256×192 videos of 3 tracks with a phase-1 consensus each, a third one
    without, and two imported gold videos of the same size and length with up to 3 tracks
    each."""
    real_tracks, real_videos = [], []
    for i in range(2):
        tracks = _real_video(db, store, tmp_path, f"real-{i}", 7 + i)
        real_tracks += tracks
        with db.session() as s:
            track = s.get(Track, tracks[0])
            assert track is not None
            real_videos.append(track.video_id)
    fresh, _v, _p = factories.synth_video(
        db, store, tmp_path, frames=T, name="fresh", seed=9, dataset="real"
    )
    factories.manual_queries(db, store, fresh, [(0, 60.5, 70.5), (0, 150.5, 90.5)])
    gold = [
        import_gold(
            db,
            store,
            tmp_path,
            generate(31 + i, T, W, H, num_objects=1, points_per_object=2, background_points=1),
            name=f"clip-{i}",
        )
        for i in range(2)
    ]
    return World(real_videos, real_tracks, gold, fresh)


def json_shape(value: Any) -> Any:
    """The JSON's shape: keys and value types, recursively (list items: their shapes' union),
    to compare what a client receives for gold and for real work."""
    if isinstance(value, dict):
        return {k: json_shape(v) for k, v in value.items()}
    if isinstance(value, list):
        return sorted({repr(json_shape(v)) for v in value})
    return type(value).__name__
