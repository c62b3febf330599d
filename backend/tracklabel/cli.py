"""The one command-line entry point: `tracklabel ...`."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)

from tracklabel import migrate
from tracklabel.auth import service as auth_service
from tracklabel.auth.models import Role
from tracklabel.db import Database
from tracklabel.errors import DomainError
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.settings import Settings, get_settings

app = typer.Typer(
    help="Tracklabel: human annotation of long-range point tracks (the ITTO protocol).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
db_app = typer.Typer(help="Database schema migrations.", no_args_is_help=True)
app.add_typer(db_app, name="db")

err = Console(stderr=True)


def fail(message: str, code: int = 1) -> typer.Exit:
    err.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    return typer.Exit(code)


@contextmanager
def domain_errors() -> Iterator[None]:
    try:
        yield
    except DomainError as exc:
        raise fail(exc.detail) from None


def _settings() -> Settings:
    try:
        return get_settings()
    except ValueError as exc:
        raise fail(str(exc)) from None


@contextmanager
def open_db() -> Iterator[tuple[Settings, Database]]:
    settings = _settings()
    heads = migrate.current_heads(settings.database_url)
    if heads != migrate.head_revisions():
        raise fail("the database is not migrated to the latest schema; run `tracklabel db upgrade`")
    db = Database(settings.database_url)
    try:
        yield settings, db
    finally:
        db.dispose()


def progress_bar() -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=err,
        transient=True,
    )


@db_app.command("upgrade")
def db_upgrade(revision: str = "head") -> None:
    """Apply the migrations to the configured database (TRACKLABEL_DATABASE_URL)."""
    settings = _settings()
    migrate.upgrade(settings.database_url, revision)
    err.print(f"database at {revision}: {_safe_url(settings.database_url)}", highlight=False)


@db_app.command("downgrade")
def db_downgrade(revision: str) -> None:
    """Undo migrations down to REVISION ("base" removes the whole schema)."""
    settings = _settings()
    migrate.downgrade(settings.database_url, revision)
    err.print(f"database at {revision}", highlight=False)


@db_app.command("current")
def db_current() -> None:
    """Print the database's current revision."""
    settings = _settings()
    typer.echo(" ".join(sorted(migrate.current_heads(settings.database_url))) or "base")


def _safe_url(url: str) -> str:
    from sqlalchemy.engine import make_url

    return make_url(url).render_as_string(hide_password=True)


@app.command()
def ingest(
    paths: Annotated[list[Path], typer.Argument(help="video files, frame folders or .zip")],
    dataset: Annotated[str, typer.Option("--dataset", "-d", help="dataset name (created if new)")],
    name: Annotated[str | None, typer.Option(help="video name (one path only)")] = None,
    fps: Annotated[
        float | None, typer.Option(help="frame rate (frame folders: default 30)")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="one JSON object per video")] = False,
) -> None:
    """Decode videos or frame folders into a dataset."""
    if name is not None and len(paths) > 1:
        raise fail("--name can only be used with a single path")
    with open_db() as (settings, db), domain_errors():
        store = MediaStore(settings.media_root)
        options = media_service.IngestOptions(settings.jpeg_quality, settings.max_upload_bytes)
        for path in paths:
            with db.session() as session, progress_bar() as bar:
                ds = media_service.get_or_create_dataset(session, dataset)
                task = bar.add_task(f"ingest {path.name}", total=None)

                def report(done: int, total: int | None, task: TaskID = task) -> None:
                    bar.update(task, completed=done, total=total)

                result = media_service.ingest(
                    session, store, ds, path, options, name=name, fps=fps, progress=report
                )
            v = result.video
            for warning in result.warnings:
                err.print(f"[yellow]warning:[/] {warning}", highlight=False, soft_wrap=True)
            if as_json:
                row = {
                    "id": v.id,
                    "name": v.name,
                    "num_frames": v.num_frames,
                    "width": v.width,
                    "height": v.height,
                    "fps": v.fps,
                }
                typer.echo(json.dumps(row))
            else:
                err.print(
                    f"ingested {v.name} (id {v.id}): {v.num_frames} frames, "
                    f"{v.width}×{v.height} at {v.fps:g} fps",
                    highlight=False,
                )


@app.command("create-admin")
def create_admin(
    username: Annotated[str, typer.Option(prompt=True)],
    password: Annotated[str, typer.Option(prompt=True, hide_input=True, confirmation_prompt=True)],
) -> None:
    """Create an administrator who logs in with a password."""
    _create_staff(username, password, Role.admin)


@app.command("create-refiner")
def create_refiner(
    username: Annotated[str, typer.Option(prompt=True)],
    password: Annotated[str, typer.Option(prompt=True, hide_input=True, confirmation_prompt=True)],
) -> None:
    """Create an expert refiner who logs in with a password."""
    _create_staff(username, password, Role.refiner)


def _create_staff(username: str, password: str, role: Role) -> None:
    with open_db() as (_, db), domain_errors(), db.session() as session:
        user = auth_service.create_user(session, username=username, password=password, role=role)
        err.print(f"created {role.value} {user.username} (id {user.id})", highlight=False)


@app.command("create-worker")
def create_worker(
    name: str,
    base_url: Annotated[str, typer.Option(help="where the app is served")] = (
        "http://127.0.0.1:8000"
    ),
) -> None:
    """Create a crowd worker and print their personal signed link."""
    with open_db() as (settings, db), domain_errors(), db.session() as session:
        worker = auth_service.create_worker(session, display_name=name, external_id=None)
        token = auth_service.worker_link_token(settings.secret_key, worker)
    typer.echo(f"{base_url.rstrip('/')}/w/{token}")


@app.command()
def serve(
    host: str = "127.0.0.1",
    port: int = 8000,
    workers: Annotated[int, typer.Option(help="server processes")] = 1,
) -> None:
    """Serve the web application."""
    import uvicorn

    _settings()
    uvicorn.run(
        "tracklabel.api.asgi:app",
        host=host,
        port=port,
        workers=workers,
        log_level="info",
        access_log=False,
    )


@app.command()
def openapi(out: Path) -> None:
    """Write the HTTP API's OpenAPI document (used to generate the frontend's client)."""
    import tempfile

    from tracklabel.api.app import create_app

    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(database_url="sqlite://", var_dir=Path(tmp))
        spec = create_app(settings, db=Database("sqlite://")).openapi()
    out.write_text(json.dumps(spec, indent=2, sort_keys=True) + "\n")


@app.command("seed-demo")
def seed_demo() -> None:
    """Seed the demo dataset (two synthetic videos) and an admin whose password is printed."""
    from tracklabel.demo import seed

    with open_db() as (settings, db), domain_errors():
        report = seed(settings, db, MediaStore(settings.media_root), progress_bar)
    for line in report:
        typer.echo(line)


if __name__ == "__main__":  # pragma: no cover
    app(prog_name="tracklabel")
