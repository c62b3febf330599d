"""Fixtures of the export tests: the built dataset, and the environment the CLI reads."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.export.builder import BuiltDataset, build_dataset
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings, get_settings


@pytest.fixture
def built(db: Database, store: MediaStore, tmp_path: Path) -> BuiltDataset:
    return build_dataset(db, store, tmp_path / "src")


@pytest.fixture
def cli_env(settings: Settings, monkeypatch: pytest.MonkeyPatch, db: Database) -> Iterator[None]:
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", settings.database_url)
    monkeypatch.setenv("TRACKLABEL_VAR_DIR", str(settings.var_dir))
    get_settings.cache_clear()
    yield
    get_settings.cache_clear()
