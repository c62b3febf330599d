"""Running Alembic from code: `tracklabel db upgrade`, the tests and `make run` share this.

Whether a database is at the head (every CLI command that opens the database asks, and
/readyz) is answered without Alembic: importing it and loading its script directory cost
most of a second before any work. The head is read from the migration files' ``revision`` /
``down_revision`` lines and the current revision from the ``alembic_version`` table
(tests/test_migrations.py checks both against Alembic's own answers).
"""

from __future__ import annotations

import ast
import functools
import os
from pathlib import Path
from typing import TYPE_CHECKING

from tracklabel.settings import REPO_ROOT

if TYPE_CHECKING:
    from alembic.config import Config
    from sqlalchemy import Connection

# The repository's migrations/ (editable installs, `make`); an installed package elsewhere
# (a Docker image, a wheel) is told where they are.
MIGRATIONS_DIR = Path(os.environ.get("TRACKLABEL_MIGRATIONS_DIR") or REPO_ROOT / "migrations")


# Alembic's default version table (migrations/env.py keeps it).
VERSION_TABLE = "alembic_version"


def alembic_config(database_url: str) -> Config:
    from alembic.config import Config

    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    # ConfigParser interpolation treats % specially (it appears in escaped passwords).
    cfg.set_main_option("sqlalchemy.url", database_url.replace("%", "%%"))
    return cfg


def _ensure_sqlite_dir(database_url: str) -> None:
    from sqlalchemy.engine import make_url

    url = make_url(database_url)
    if url.get_backend_name() == "sqlite" and url.database not in (None, "", ":memory:"):
        Path(url.database).parent.mkdir(parents=True, exist_ok=True)


def upgrade(database_url: str, revision: str = "head") -> None:
    from alembic import command

    _ensure_sqlite_dir(database_url)
    command.upgrade(alembic_config(database_url), revision)


def downgrade(database_url: str, revision: str) -> None:
    from alembic import command

    command.downgrade(alembic_config(database_url), revision)


def current_heads(database_url: str) -> set[str]:
    """The revisions the database is at (empty: no schema), as Alembic records them."""
    from tracklabel.db import make_engine

    engine = make_engine(database_url)
    try:
        with engine.connect() as conn:
            return heads_on(conn)
    finally:
        engine.dispose()


def heads_on(conn: Connection) -> set[str]:
    """``current_heads`` on an open connection (the CLI asks on the engine it then uses)."""
    from sqlalchemy import inspect, text

    if not inspect(conn).has_table(VERSION_TABLE):
        return set()
    return {str(row[0]) for row in conn.execute(text(f"SELECT version_num FROM {VERSION_TABLE}"))}


def _revision_ids(value: ast.expr | None) -> list[str]:
    """A ``revision``/``down_revision`` value: None, a string, or a tuple of them (a merge)."""
    if value is None:
        return []
    literal = ast.literal_eval(value)
    if literal is None:
        return []
    if isinstance(literal, str):
        return [literal]
    return [str(v) for v in literal]


def _revision_lines(path: Path) -> tuple[list[str], list[str]]:
    """(revision, down revisions) of one migration file, read from its top-level assignments."""
    found: dict[str, list[str]] = {}
    for node in ast.parse(path.read_text(encoding="utf-8"), str(path)).body:
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            name, value = node.target.id, node.value
        elif (
            isinstance(node, ast.Assign)
            and len(node.targets) == 1
            and isinstance(node.targets[0], ast.Name)
        ):
            name, value = node.targets[0].id, node.value
        else:
            continue
        if name in ("revision", "down_revision"):
            found[name] = _revision_ids(value)
    if len(found.get("revision", [])) != 1:
        raise ValueError(f"{path.name} declares no single revision")
    return found["revision"], found.get("down_revision", [])


@functools.cache
def head_revisions() -> frozenset[str]:
    """The heads of the repository's migrations."""
    return heads_in(MIGRATIONS_DIR)


def heads_in(migrations_dir: Path) -> frozenset[str]:
    """The revisions no other migration under ``migrations_dir/versions`` builds on (what
    Alembic's ``ScriptDirectory.get_heads`` answers)."""
    revisions: set[str] = set()
    parents: set[str] = set()
    for path in sorted((migrations_dir / "versions").glob("*.py")):
        revision, down = _revision_lines(path)
        revisions.update(revision)
        parents.update(down)
    return frozenset(revisions - parents)
