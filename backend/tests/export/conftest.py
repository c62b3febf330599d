"""Fixtures of the export tests: the built dataset."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.export.builder import BuiltDataset, build_dataset
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore


@pytest.fixture
def built(db: Database, store: MediaStore, tmp_path: Path) -> BuiltDataset:
    return build_dataset(db, store, tmp_path / "src")
