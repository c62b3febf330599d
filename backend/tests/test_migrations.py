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


@pytest.mark.parametrize("kind", ["sqlite", "postgres"])
def test_upgrading_a_database_with_data_keeps_every_row(kind: str, tmp_path: Path) -> None:
    """Table rebuilds (SQLite batch mode) must not cascade-delete children."""
    with dbutil.fresh_database(tmp_path, kind) as url:
        migrate.upgrade(url, "0001")
        engine = make_engine(url)
        try:
            with engine.begin() as conn:
                conn.execute(
                    text(
                        "INSERT INTO datasets (id, name, created_at) VALUES "
                        "(1, 'd', CURRENT_TIMESTAMP)"
                    )
                )
                conn.execute(
                    text(
                        "INSERT INTO videos (id, dataset_id, name, source_kind, source_name, "
                        "width, "
                        "height, fps, num_frames, sha256, storage_key, created_at) VALUES "
                        "(1, 1, 'v', 'file', 'v', 4, 4, 1, 2, 'h', 'k', CURRENT_TIMESTAMP)"
                    )
                )
                conn.execute(
                    text(
                        "INSERT INTO queries (id, video_id, kind, frame, x, y, "
                        "created_at) VALUES (1, 1, 'manual', 0, 1.5, 1.5, "
                        "CURRENT_TIMESTAMP)"
                    )
                )
                conn.execute(
                    text(
                        "INSERT INTO tracks (id, query_id, video_id, status, "
                        "created_at) VALUES (1, 1, 1, 'new', CURRENT_TIMESTAMP)"
                    )
                )
                conn.execute(
                    text(
                        "INSERT INTO track_revisions (id, track_id, phase, num_frames,"
                        " points, meta, created_at) VALUES (1, 1, 1, 2, :p, '{}', "
                        "CURRENT_TIMESTAMP)"
                    ),
                    {"p": b"\0" * 24},
                )
                conn.execute(
                    text(
                        "INSERT INTO tasks (id, kind, track_id, segment_index, frames,"
                        " status, created_at) VALUES (1, 'phase1', 1, 0, '[]', 'open', "
                        "CURRENT_TIMESTAMP)"
                    )
                )
            migrate.upgrade(url)
            with engine.connect() as conn:
                for table in ("queries", "tracks", "track_revisions", "tasks"):
                    n = conn.execute(text(f"SELECT COUNT(*) FROM {table}")).scalar()
                    assert n == 1, table
                origin = conn.execute(text("SELECT origin FROM queries")).scalar()
                assert origin == "manual"
        finally:
            engine.dispose()


@pytest.mark.parametrize("kind", ["sqlite", "postgres"])
def test_head_and_current_revision_are_alembics(kind: str, tmp_path: Path) -> None:
    """The CLI's and /readyz's migration check, read without Alembic, gives Alembic's answers."""
    from alembic.runtime.migration import MigrationContext
    from alembic.script import ScriptDirectory

    script_heads = ScriptDirectory.from_config(migrate.alembic_config("sqlite://")).get_heads()
    assert migrate.head_revisions() == frozenset(script_heads)
    with dbutil.fresh_database(tmp_path, kind) as url:
        engine = make_engine(url)
        try:
            for revision in (None, "0001", "0003", "head"):
                if revision is not None:
                    migrate.upgrade(url, revision)
                with engine.connect() as conn:
                    alembic_says = set(MigrationContext.configure(conn).get_current_heads())
                assert migrate.current_heads(url) == alembic_says, revision
            assert migrate.current_heads(url) == migrate.head_revisions()
        finally:
            engine.dispose()


def test_heads_of_branches_and_merges(tmp_path: Path) -> None:
    """Two branches from one root are two heads; a merge revision makes them one again."""
    from alembic.script import ScriptDirectory

    versions = tmp_path / "versions"
    versions.mkdir()
    files = {
        "a": 'revision = "a"\ndown_revision = None\n',
        "b": 'revision: str = "b"\ndown_revision: str | None = "a"\n',
        "c": "revision = 'c'\ndown_revision = 'a'\n",
    }

    def write() -> None:
        for name, text_ in files.items():
            (versions / f"{name}.py").write_text(text_ + "def upgrade():\n    pass\n")

    def alembic_heads() -> frozenset[str]:
        return frozenset(ScriptDirectory(str(tmp_path)).get_heads())

    write()
    assert migrate.heads_in(tmp_path) == {"b", "c"} == alembic_heads()
    files["m"] = 'revision = "m"\ndown_revision = ("b", "c")\n'
    write()
    assert migrate.heads_in(tmp_path) == {"m"} == alembic_heads()
