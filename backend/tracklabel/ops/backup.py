"""`tracklabel backup DEST` and `tracklabel restore SRC`: the database and the media, copied
while the server runs, and put back.

Consistency: the database is copied first, as one snapshot (SQLite's backup API in one step,
or pg_dump, which dumps one transaction's view); the media after it. Media files are written
once and published by renaming a finished directory into place before the rows that name
them commit, so every video in the snapshot has all its files on disk when they are copied;
videos added later may be copied too and are simply not referenced. Last, every video the
database knows is checked against the copy and what is missing is copied again (masks
re-imported during the backup swap their directory at one moment, which a walk can miss).

Layout of a backup: ``manifest.json``, ``tracklabel.sqlite3`` or ``tracklabel.pgdump``, and
``media/``. It is written to ``DEST.partial-*`` and renamed to DEST when complete, so a DEST
that exists is a whole backup.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import os
import shutil
import sqlite3
import subprocess
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy import select
from sqlalchemy.engine import URL, make_url

from tracklabel import migrate
from tracklabel.db import Database
from tracklabel.errors import Conflict, InvalidInput
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings

FORMAT = 1
MANIFEST = "manifest.json"
SQLITE_FILE = "tracklabel.sqlite3"
PG_DUMP_FILE = "tracklabel.pgdump"
MEDIA = "media"
# Work in progress under the media directory, never part of a backup.
_TRANSIENT = frozenset({"staging", "uploads"})

Progress = Callable[[int, int], None]


class BackupError(InvalidInput):
    code = "backup_failed"


@dataclass(frozen=True)
class BackupReport:
    dest: Path
    database: str  # "sqlite" or "postgresql"
    database_bytes: int
    files: int
    media_bytes: int


def _sqlite_path(url: URL) -> Path:
    if not url.database or url.database == ":memory:":
        raise BackupError("an in-memory SQLite database cannot be backed up")
    return Path(url.database)


# ---- the database -------------------------------------------------------------------------


def _copy_sqlite(source: Path, target: Path) -> None:
    """A consistent copy of a live SQLite database, as one self-contained file."""
    if not source.exists():
        raise BackupError(f"there is no database at {source}")
    src = sqlite3.connect(source, timeout=30)
    dst = sqlite3.connect(target)
    try:
        # One step (pages=-1): one read transaction, so one snapshot; writers go on meanwhile
        # (WAL). In steps, each write to the source would restart the copy.
        src.backup(dst, pages=-1)
        dst.execute("PRAGMA journal_mode=DELETE")  # no -wal file to carry along
        check = dst.execute("PRAGMA quick_check").fetchone()[0]
        if check != "ok":
            raise BackupError(f"the copy of the database failed its check: {check}")
    finally:
        dst.close()
        src.close()


def _pg_args(url: URL) -> tuple[str, dict[str, str]]:
    """A libpq connection string for pg_dump / pg_restore, the password in the environment
    (not on a command line that every user of the machine can read)."""
    env = dict(os.environ)
    if url.password is not None:
        env["PGPASSWORD"] = str(url.password)
    plain = url.set(drivername="postgresql", password=None)
    return plain.render_as_string(hide_password=False), env


def _run_pg(tool: str, args: list[str], env: dict[str, str]) -> None:
    exe = shutil.which(tool)
    if exe is None:
        raise BackupError(
            f"{tool} is not installed; install the PostgreSQL client tools "
            f"(Debian: apt install postgresql-client) of the server's version or newer"
        )
    done = subprocess.run([exe, *args], env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise BackupError(f"{tool} failed: {done.stderr.strip()[-1000:]}")


def _dump_postgres(url: URL, target: Path) -> None:
    conninfo, env = _pg_args(url)
    _run_pg("pg_dump", ["--format=custom", f"--file={target}", conninfo], env)


# ---- the media ----------------------------------------------------------------------------


def _media_files(root: Path) -> Iterator[Path]:
    """Files of the media directory that belong in a backup, relative to it."""
    if not root.is_dir():
        return
    for top in sorted(root.iterdir()):
        if top.name in _TRANSIENT or top.name.startswith("."):
            continue
        if top.is_file():
            yield top.relative_to(root)
            continue
        for dirpath, dirnames, filenames in os.walk(top):
            # the previous masks while a re-import swaps them (queries.mask_import)
            dirnames[:] = sorted(d for d in dirnames if not d.startswith("masks.old-"))
            for name in sorted(filenames):
                yield (Path(dirpath) / name).relative_to(root)


def _copy_file(src: Path, dst: Path) -> int:
    dst.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy2(src, dst)
    return dst.stat().st_size


def _copy_media(root: Path, target: Path, progress: Progress | None) -> tuple[int, int]:
    files = list(_media_files(root))
    size = 0
    for i, rel in enumerate(files):
        # a file moved away meanwhile (masks being swapped) is copied again by the check after
        with contextlib.suppress(FileNotFoundError):
            size += _copy_file(root / rel, target / rel)
        if progress is not None:
            progress(i + 1, len(files))
    return len(files), size


def _complete_videos(settings: Settings, target: Path) -> int:
    """Copy again whatever the walk missed of the videos the database knows."""
    store, copy = MediaStore(settings.media_root), MediaStore(target)
    db = Database(settings.database_url)
    try:
        with db.session() as s:
            keys = list(s.scalars(select(Video.storage_key)))
    finally:
        db.dispose()
    copied = 0
    for key in keys:
        src_dir, dst_dir = store.video_dir(key), copy.video_dir(key)
        for rel in _media_files(src_dir):
            src, dst = src_dir / rel, dst_dir / rel
            if not dst.exists() or dst.stat().st_size != src.stat().st_size:
                _copy_file(src, dst)
                copied += 1
    return copied


# ---- backup and restore -------------------------------------------------------------------


def backup(settings: Settings, dest: Path, progress: Progress | None = None) -> BackupReport:
    """Write a backup of the configured database and media directory to ``dest``."""
    if dest.exists() and (not dest.is_dir() or any(dest.iterdir())):
        raise Conflict(f"{dest} already exists and is not an empty folder")
    url = make_url(settings.database_url)
    kind = url.get_backend_name()
    if kind not in ("sqlite", "postgresql"):
        raise BackupError(f"cannot back up a {kind} database")
    partial = dest.with_name(f"{dest.name}.partial-{uuid.uuid4().hex[:8]}")
    partial.mkdir(parents=True)
    try:
        if kind == "sqlite":
            db_file = partial / SQLITE_FILE
            _copy_sqlite(_sqlite_path(url), db_file)
        else:
            db_file = partial / PG_DUMP_FILE
            _dump_postgres(url, db_file)
        files, size = _copy_media(settings.media_root, partial / MEDIA, progress)
        files += _complete_videos(settings, partial / MEDIA)
        manifest = {
            "format": FORMAT,
            "created_at": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
            "database": kind,
            "schema": sorted(migrate.current_heads(settings.database_url)),
            "files": files,
            "media_bytes": size,
        }
        (partial / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        if dest.exists():
            dest.rmdir()  # empty, checked above
        partial.rename(dest)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return BackupReport(dest, kind, (dest / db_file.name).stat().st_size, files, size)


def read_manifest(source: Path) -> dict[str, object]:
    try:
        manifest = json.loads((source / MANIFEST).read_text())
    except (OSError, ValueError):
        raise BackupError(f"{source} is not a Tracklabel backup (no readable {MANIFEST})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise BackupError(f"{source} is a backup in a format this version does not read")
    return manifest


def _aside(path: Path) -> Path:
    stamp = dt.datetime.now(dt.UTC).strftime("%Y%m%dT%H%M%S")
    return path.with_name(f"{path.name}.before-restore-{stamp}")


@dataclass(frozen=True)
class RestoreReport:
    database: str
    files: int
    moved_aside: list[Path]


def restore(settings: Settings, source: Path, *, force: bool = False) -> RestoreReport:
    """Put a backup back: the database and the media directory of ``settings``. The server
    must be stopped. What is there already is refused unless ``force``; then SQLite's file
    and the media directory are moved aside (``*.before-restore-<time>``), and Postgres's
    objects are dropped and recreated by pg_restore."""
    manifest = read_manifest(source)
    url = make_url(settings.database_url)
    kind = url.get_backend_name()
    if manifest["database"] != kind:
        raise BackupError(
            f"this backup is of a {manifest['database']} database; "
            f"the configured database is {kind}"
        )
    media_root = settings.media_root
    media_in_use = media_root.is_dir() and any(_media_files(media_root))
    moved: list[Path] = []
    if kind == "sqlite":
        target = _sqlite_path(url)
        if target.exists() and not force:
            raise Conflict(f"{target} exists: pass --force to replace it (stop the server first)")
    elif not force and migrate.current_heads(settings.database_url):
        raise Conflict("the configured Postgres database has a schema: pass --force to replace it")
    if media_in_use and not force:
        raise Conflict(f"{media_root} holds media: pass --force to replace it")
    if kind == "sqlite":
        target.parent.mkdir(parents=True, exist_ok=True)
        staged = target.with_name(f"{target.name}.restoring")
        shutil.copyfile(source / SQLITE_FILE, staged)
        if target.exists():
            moved.append(target.rename(_aside(target)))
        for suffix in ("-wal", "-shm"):  # the old file's: applied to the new one, they corrupt it
            Path(f"{target}{suffix}").unlink(missing_ok=True)
        staged.rename(target)
    else:
        conninfo, env = _pg_args(url)
        args = ["--clean", "--if-exists", "--no-owner", "--single-transaction"]
        _run_pg("pg_restore", [*args, f"--dbname={conninfo}", str(source / PG_DUMP_FILE)], env)
    if media_root.exists():
        if any(media_root.iterdir()):
            moved.append(media_root.rename(_aside(media_root)))
        else:
            media_root.rmdir()
    shutil.copytree(source / MEDIA, media_root)
    files = sum(1 for _ in _media_files(media_root))
    return RestoreReport(kind, files, moved)
