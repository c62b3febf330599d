"""Gold fixtures: a real video with tracks and an imported gold video, both built through the
real services (ingest, manual queries, the gold importer)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest

from tests import factories
from tracklabel.db import Database
from tracklabel.gold.importer import GoldOptions, import_kubric
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.synth import SynthVideo, generate, write_synthetic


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
