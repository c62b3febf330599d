"""Phase-1 fixtures: a synthetic video with two manual queries (tracks)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests import factories
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore

T = 8


@pytest.fixture
def video_with_tracks(db: Database, store: MediaStore, tmp_path: Path) -> tuple[int, list[int]]:
    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=T)
    tracks = factories.manual_queries(db, store, vid, [(0, 50.5, 60.5), (3, 100.5, 80.5)])
    return vid, tracks
