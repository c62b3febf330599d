from __future__ import annotations

from pathlib import Path

import pytest

from tests import factories
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore

W, H, T = 256, 192, 12


@pytest.fixture
def synth_video(db: Database, store: MediaStore, tmp_path: Path) -> tuple[int, Path]:
    """A synthetic video ingested through the real ingest; returns (video id, masks dir)."""
    vid, _video, paths = factories.synth_video(db, store, tmp_path, frames=T, width=W, height=H)
    return vid, paths.masks_dir
