"""SQLite's durability setting (README "Operations"): FULL unless configured otherwise, and
applied to every connection the app opens."""

from __future__ import annotations

from pathlib import Path

import pytest
from sqlalchemy import text

from tracklabel.api.app import create_app
from tracklabel.db import Database
from tracklabel.settings import Settings

# PRAGMA synchronous answers a number: 1 NORMAL, 2 FULL.
LEVELS = {"NORMAL": 1, "FULL": 2}


def test_full_is_the_default(tmp_path: Path) -> None:
    assert Settings(var_dir=tmp_path).sqlite_synchronous == "FULL"
    db = Database(f"sqlite:///{tmp_path / 'd.sqlite3'}")
    with db.engine.connect() as conn:
        assert conn.execute(text("PRAGMA synchronous")).scalar() == LEVELS["FULL"]
        assert conn.execute(text("PRAGMA journal_mode")).scalar() == "wal"
    db.dispose()


@pytest.mark.parametrize("setting", ["FULL", "NORMAL"])
def test_the_app_opens_its_connections_with_the_setting(tmp_path: Path, setting: str) -> None:
    settings = Settings(
        var_dir=tmp_path,
        database_url=f"sqlite:///{tmp_path / 'app.sqlite3'}",
        sqlite_synchronous=setting,  # type: ignore[arg-type]
    )
    app = create_app(settings)
    with app.state.db.engine.connect() as conn:
        assert conn.execute(text("PRAGMA synchronous")).scalar() == LEVELS[setting]
    app.state.db.dispose()


def test_an_unknown_setting_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError):
        Database(f"sqlite:///{tmp_path / 'x.sqlite3'}", sqlite_synchronous="OFF")
