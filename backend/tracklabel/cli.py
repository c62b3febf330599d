"""The one command-line entry point: `tracklabel ...`."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape

from tracklabel.errors import DomainError
from tracklabel.queries.coverage import MissingFrames

# Each command imports what it uses in its body: `tracklabel --help`, `tracklabel synth` or
# `tracklabel evaluate` load neither SQLAlchemy, Alembic, OpenCV nor the web app
# (tests/test_cli_imports.py).
if TYPE_CHECKING:
    from rich.progress import Progress

    from tracklabel.db import Database
    from tracklabel.media.staging import StagingQueue
    from tracklabel.media.storage import MediaStore
    from tracklabel.settings import Settings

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
    # One line, whatever a library's message holds (some break theirs over lines).
    message = " ".join(message.split())
    err.print(f"[bold red]error:[/] {escape(message)}", highlight=False, soft_wrap=True)
    return typer.Exit(code)


@contextmanager
def domain_errors() -> Iterator[None]:
    try:
        yield
    except DomainError as exc:
        raise fail(exc.detail) from None


def _settings() -> Settings:
    from tracklabel.settings import get_settings

    try:
        return get_settings()
    except ValueError as exc:
        raise fail(str(exc)) from None


@contextmanager
def open_db(settings: Settings | None = None) -> Iterator[tuple[Settings, Database]]:
    from tracklabel import migrate
    from tracklabel.db import Database

    settings = settings or _settings()
    db = Database(settings.database_url)
    try:
        with db.engine.connect() as conn:
            heads = migrate.heads_on(conn)
        if heads != migrate.head_revisions():
            raise fail(
                "the database is not migrated to the latest schema; run `tracklabel db upgrade`"
            )
        yield settings, db
    finally:
        db.dispose()


def progress_bar() -> Progress:
    """The bar of a long command on stderr (tracklabel.progress: lines where it is no TTY)."""
    from tracklabel import progress

    return progress.progress_bar(err)


@db_app.command("upgrade")
def db_upgrade(revision: str = "head") -> None:
    """Apply the migrations to the configured database (TRACKLABEL_DATABASE_URL)."""
    from tracklabel import migrate

    settings = _settings()
    migrate.upgrade(settings.database_url, revision)
    err.print(f"database at {revision}: {_safe_url(settings.database_url)}", highlight=False)


@db_app.command("downgrade")
def db_downgrade(revision: str) -> None:
    """Undo migrations down to REVISION ("base" removes the whole schema)."""
    from tracklabel import migrate

    settings = _settings()
    migrate.downgrade(settings.database_url, revision)
    err.print(f"database at {revision}", highlight=False)


@db_app.command("current")
def db_current() -> None:
    """Print the database's current revision."""
    from tracklabel import migrate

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
    from rich.progress import TaskID

    from tracklabel.media import staging
    from tracklabel.media.storage import MediaStore

    if name is not None and len(paths) > 1:
        raise fail("--name can only be used with a single path")
    settings = _settings()
    store = MediaStore(settings.media_root)
    options = staging.IngestOptions.from_settings(settings)
    with progress_bar() as bar:
        jobs = []
        for path in paths:
            task = bar.add_task(f"ingest {path.name}", total=None)

            def report(done: int, total: int | None, task: TaskID = task) -> None:
                bar.update(task, completed=done, total=total)

            jobs.append(staging.StageJob(path, name=name, fps=fps, progress=report))
        # Decoding starts now, while the database layer is imported and opened (a third of
        # a second or more); every name is checked before a video's frames are awaited.
        with staging.StagingQueue(store, options, jobs) as queue:
            _ingest_staged(settings, store, queue, dataset, as_json)


def _ingest_staged(
    settings: Settings,
    store: MediaStore,
    queue: StagingQueue,
    dataset: str,
    as_json: bool,
) -> None:
    from tracklabel.media import service as media_service
    from tracklabel.media.staging import default_video_name

    with open_db(settings) as (_, db), domain_errors():
        for index, job in enumerate(queue.jobs):
            with db.session() as session:
                video_name = job.name or default_video_name(job.source.name)
                media_service.check_ingest_target(session, dataset, video_name)
            frames = queue.take(index)
            with db.session() as session:
                result = media_service.add_into_named(session, store, dataset, frames)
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


@app.command("import-masks")
def import_masks(
    video: Annotated[int, typer.Argument(help="video id (as `tracklabel ingest --json` printed)")],
    directory: Annotated[Path, typer.Argument(help="folder of <frame>.png masks")],
    missing_frames: Annotated[
        MissingFrames,
        typer.Option(
            help="frames that have objects in the current masks but no file here: refuse the "
            "import, keep their current masks, or clear them"
        ),
    ] = MissingFrames.refuse,
) -> None:
    """Import object masks (DAVIS / MOSE / LVOS layout: pixel value = object id)."""
    from tracklabel.media import service as media_service
    from tracklabel.media.storage import MediaStore
    from tracklabel.queries import mask_import

    with open_db() as (settings, db), domain_errors():
        store = MediaStore(settings.media_root)
        if not directory.is_dir():
            raise fail(f"{directory} is not a folder of PNG masks")
        with db.session() as session, progress_bar() as bar:
            v = media_service.get_video(session, video)
            task = bar.add_task("import masks", total=v.num_frames)
            result = mask_import.import_mask_dir(
                session,
                store,
                v,
                directory,
                missing=missing_frames,
                progress=lambda done, total: bar.update(task, completed=done),
            )
            summary = [(o.label, o.is_moving, o.frames_present) for o in result.objects]
    kept = f", kept the current masks of {result.frames_kept}" if result.frames_kept else ""
    cleared = f", cleared {result.frames_cleared}" if result.frames_cleared else ""
    err.print(
        f"imported masks for {result.frames_with_masks} of {v.num_frames} frames{kept}"
        f"{cleared}; {len(summary)} objects",
        highlight=False,
    )
    for label, moving, present in summary:
        state = "moving" if moving else "stationary (background)"
        typer.echo(f"object {label}: {state}, in {present} frames")


@app.command("sample-queries")
def sample_queries(
    video: Annotated[int, typer.Argument(help="video id")],
    seed: int = 0,
    every_k: Annotated[int | None, typer.Option(help="also every K frames")] = None,
    fraction: Annotated[
        list[float] | None, typer.Option(help="also at this fraction of the length (repeat)")
    ] = None,
    points_per_area: Annotated[int, typer.Option(help="p = max(1, floor(this * area share))")] = 50,
    cap: Annotated[int | None, typer.Option(help="at most this many points per object")] = None,
    sobel_threshold: float = 20.0,
    interior_margin: Annotated[float, typer.Option(help="px from the mask boundary")] = 10.0,
    background_max_share: float = 0.2,
    background_points: Annotated[int | None, typer.Option(help="aim for this many")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the queries as JSON")] = False,
) -> None:
    """Sample query points with the paper's algorithm (replaces unlabelled algorithmic ones)."""
    from tracklabel.media import service as media_service
    from tracklabel.media.storage import MediaStore
    from tracklabel.queries import repository as query_repository
    from tracklabel.queries import service as query_service
    from tracklabel.queries.sampling import SamplingParams

    try:
        params = SamplingParams(
            seed=seed,
            every_k=every_k,
            fractions=tuple(fraction or ()),
            points_per_area=points_per_area,
            cap=cap,
            sobel_threshold=sobel_threshold,
            interior_margin=interior_margin,
            background_max_share=background_max_share,
            background_points=background_points,
        )
    except ValueError as exc:
        raise fail(str(exc)) from None
    with open_db() as (settings, db), domain_errors(), db.session() as session:
        v = media_service.get_video(session, video)
        with progress_bar() as bar:
            task = bar.add_task("sample query frames", total=None)
            outcome = query_service.sample_with_masks(
                session,
                MediaStore(settings.media_root),
                v,
                params,
                progress=lambda done, total: bar.update(task, completed=done, total=total),
            )
        labels = {o.id: o.label for o in query_repository.list_objects(session, v.id)}
        rows = [
            {
                "kind": q.kind,
                "object_id": labels.get(q.object_id) if q.object_id else None,
                "frame": q.frame,
                "x": q.x,
                "y": q.y,
            }
            for q in outcome.created
        ]
    assert outcome.result is not None
    for s in outcome.result.skipped:
        why = "absent" if s.reason == "absent" else "too small to have an interior"
        err.print(f"[yellow]object {s.object_id} at frame {s.frame}:[/] {why}", highlight=False)
    for f in outcome.result.shortfalls:
        who = "background" if f.object_id is None else f"object {f.object_id}"
        err.print(
            f"[yellow]{who} at frame {f.frame}:[/] {f.got} of {f.wanted} {f.kind} points",
            highlight=False,
        )
    err.print(
        f"{len(rows)} queries sampled (replaced {outcome.removed} unlabelled, kept "
        f"{outcome.kept_labelled} labelled)",
        highlight=False,
    )
    if as_json:
        typer.echo(json.dumps(rows))


@app.command()
def synth(
    out: Annotated[Path, typer.Argument(help="output folder")],
    seed: int = 0,
    frames: Annotated[int, typer.Option(help="number of frames")] = 48,
    size: Annotated[str, typer.Option(help="WxH")] = "512x384",
    objects: Annotated[int, typer.Option(help="number of moving objects")] = 3,
    fps: float = 12.0,
    stamp: Annotated[bool, typer.Option(help="stamp the frame index into each frame")] = False,
) -> None:
    """Write a synthetic video with exact ground truth (frames, masks, Kubric-style .npz)."""
    from tracklabel.synth import generate, write_synthetic

    try:
        width, height = (int(v) for v in size.lower().split("x"))
    except ValueError:
        raise fail(f"--size must look like 640x480, not {size!r}") from None
    try:
        video = generate(seed, frames, width, height, num_objects=objects, stamp=stamp, fps=fps)
    except ValueError as exc:
        raise fail(str(exc)) from None
    paths = write_synthetic(video, out, name=out.name or "synth")
    err.print(
        f"wrote {frames} frames ({width}×{height}), masks and {paths.npz.name} "
        f"({video.target_points.shape[0]} tracks) to {out}",
        highlight=False,
    )


@app.command("create-admin")
def create_admin(
    username: Annotated[str, typer.Option(prompt=True)],
    password: Annotated[str, typer.Option(prompt=True, hide_input=True, confirmation_prompt=True)],
) -> None:
    """Create an administrator who logs in with a password."""
    _create_staff(username, password, "admin")


@app.command("create-refiner")
def create_refiner(
    username: Annotated[str, typer.Option(prompt=True)],
    password: Annotated[str, typer.Option(prompt=True, hide_input=True, confirmation_prompt=True)],
) -> None:
    """Create an expert refiner who logs in with a password."""
    _create_staff(username, password, "refiner")


def _create_staff(username: str, password: str, role_name: str) -> None:
    from tracklabel.auth import service as auth_service
    from tracklabel.auth.models import Role

    role = Role(role_name)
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
    from tracklabel.auth import service as auth_service

    with open_db() as (settings, db), domain_errors(), db.session() as session:
        worker = auth_service.create_worker(session, display_name=name, external_id=None)
        token = auth_service.worker_link_token(settings.secret_key, worker)
    typer.echo(f"{base_url.rstrip('/')}/w/{token}")


@app.command()
def backup(
    dest: Annotated[Path, typer.Argument(help="a new folder for the backup")],
) -> None:
    """Back up the database and the media to DEST while the server runs.

    SQLite: a consistent snapshot of the database file; Postgres: pg_dump (needs the
    PostgreSQL client tools). Put it back with `tracklabel restore DEST`.
    """
    from tracklabel.ops import backup as ops_backup

    settings = _settings()
    with domain_errors(), progress_bar() as bar:
        task = bar.add_task("copy the media", total=None)
        report = ops_backup.backup(
            settings,
            dest,
            progress=lambda done, total: bar.update(task, completed=done, total=total),
        )
    err.print(
        f"backed up the {report.database} database ({report.database_bytes / 1e6:.1f} MB) and "
        f"{report.files} media files ({report.media_bytes / 1e6:.1f} MB) to {report.dest}",
        highlight=False,
    )


@app.command()
def restore(
    source: Annotated[Path, typer.Argument(help="a folder written by `tracklabel backup`")],
    force: Annotated[
        bool, typer.Option("--force", help="replace the database and media that are there")
    ] = False,
) -> None:
    """Put a backup back as the configured database and media directory (stop the server
    first). Then run `tracklabel db upgrade` if the backup is from an older version."""
    from tracklabel import migrate
    from tracklabel.ops import backup as ops_backup

    settings = _settings()
    with domain_errors():
        report = ops_backup.restore(settings, source, force=force)
    for path in report.moved_aside:
        err.print(f"moved what was there to {path}", highlight=False)
    err.print(
        f"restored the {report.database} database and {report.files} media files from {source}",
        highlight=False,
    )
    heads = migrate.current_heads(settings.database_url)
    if heads != migrate.head_revisions():
        err.print(
            "[yellow]the restored database is behind this version:[/] run `tracklabel db upgrade`"
        )


@app.command()
def serve(
    host: str = "127.0.0.1",
    port: int = 8000,
    workers: Annotated[int, typer.Option(help="server processes")] = 1,
) -> None:
    """Serve the web application."""
    import uvicorn

    from tracklabel import logs

    settings = _settings()
    logs.configure(settings.log_format)
    uvicorn.run(
        "tracklabel.api.asgi:app",
        host=host,
        port=port,
        workers=workers,
        log_level="info",
        # The application logs every request itself (tracklabel.api.observe), in the same
        # format as uvicorn's own lines.
        access_log=False,
        log_config=logs.uvicorn_log_config(),
    )


@app.command()
def openapi(out: Path) -> None:
    """Write the HTTP API's OpenAPI document (used to generate the frontend's client)."""
    import tempfile

    from tracklabel.api.app import create_app
    from tracklabel.db import Database
    from tracklabel.settings import Settings

    with tempfile.TemporaryDirectory() as tmp:
        settings = Settings(database_url="sqlite://", var_dir=Path(tmp))
        spec = create_app(settings, db=Database("sqlite://")).openapi()
    out.write_text(json.dumps(spec, indent=2, sort_keys=True) + "\n")


@app.command("seed-demo")
def seed_demo() -> None:
    """Seed the demo dataset (two synthetic videos) and an admin whose password is printed."""
    from tracklabel.demo import seed
    from tracklabel.media.storage import MediaStore

    with open_db() as (settings, db), domain_errors():
        report = seed(settings, db, MediaStore(settings.media_root), progress_bar)
    for line in report:
        typer.echo(line)


from tracklabel.evaluation.command import register as _register_evaluation  # noqa: E402

_register_evaluation(app)
from tracklabel.export.command import register as _register_export  # noqa: E402

_register_export(app)
from tracklabel.gold.command import register as _register_gold  # noqa: E402

_register_gold(app)
from tracklabel.render.command import register as _register_render  # noqa: E402

_register_render(app)

if __name__ == "__main__":  # pragma: no cover
    app(prog_name="tracklabel")
