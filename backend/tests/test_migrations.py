from __future__ import annotations

from pathlib import Path

import pytest
from sqlalchemy import inspect, text
from sqlalchemy.exc import DatabaseError

from tests import dbutil
from tracklabel import migrate
from tracklabel.db import Base, make_engine

EXPECTED_TABLES = {t.name for t in Base.metadata.sorted_tables}


@pytest.mark.parametrize("kind", ["sqlite", "postgres"])
def test_upgrade_to_head_and_downgrade_to_base(kind: str, tmp_path: Path) -> None:
    with dbutil.fresh_database(tmp_path, kind) as url:
        migrate.upgrade(url)
        engine = make_engine(url)
        try:
            tables = set(inspect(engine).get_table_names())
            assert tables >= EXPECTED_TABLES
            assert migrate.current_heads(url) == migrate.head_revisions()
            migrate.downgrade(url, "base")
            remaining = set(inspect(engine).get_table_names()) - {"alembic_version"}
            assert remaining == set()
            assert migrate.current_heads(url) == set()
            # and up again: downgrade left nothing behind that blocks a new upgrade
            migrate.upgrade(url)
            assert set(inspect(engine).get_table_names()) >= EXPECTED_TABLES
        finally:
            engine.dispose()


@pytest.mark.parametrize("kind", ["sqlite", "postgres"])
def test_models_match_migrations(kind: str, tmp_path: Path) -> None:
    from alembic.autogenerate import compare_metadata
    from alembic.migration import MigrationContext

    with dbutil.fresh_database(tmp_path, kind) as url:
        migrate.upgrade(url)
        engine = make_engine(url)
        try:
            with engine.connect() as conn:
                diff = compare_metadata(MigrationContext.configure(conn), Base.metadata)
            assert diff == []
        finally:
            engine.dispose()


def test_sqlite_runs_with_wal_and_foreign_keys(tmp_path: Path) -> None:
    with dbutil.fresh_sqlite(tmp_path) as url:
        migrate.upgrade(url)
        engine = make_engine(url)
        with engine.connect() as conn:
            assert conn.execute(text("PRAGMA journal_mode")).scalar() == "wal"
            assert conn.execute(text("PRAGMA foreign_keys")).scalar() == 1
            with pytest.raises(DatabaseError):
                conn.execute(
                    text(
                        "INSERT INTO videos (dataset_id, name, source_kind, source_name, width, "
                        "height, fps, num_frames, sha256, storage_key, created_at) VALUES "
                        "(999, 'x', 'file', 'x', 1, 1, 1, 1, 'h', 'k', '2026-01-01')"
                    )
                )
        engine.dispose()
