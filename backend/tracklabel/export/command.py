"""Command-line entry points ``tracklabel export``, ``import-itto``, ``import-tapvid`` and the
database half of ``tracklabel stats`` (the ``stats`` command itself lives with the evaluation,
which hands a name that is not a folder to :func:`dataset_stats_command`).

Reports go to stdout, progress and problems to stderr. ``register(app)`` adds the commands.
The CLI helpers (database, progress bar, error rendering) are imported from ``tracklabel.cli``
inside the functions: that module imports this one while it is being set up.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from tracklabel.export.formats import ExportFormat
from tracklabel.export.policy import RevisionPolicy, Unconfirmed

if TYPE_CHECKING:
    from sqlalchemy.orm import Session

    from tracklabel.export.import_store import ImportProgress, ImportResult
    from tracklabel.export.plan import ExportPlan
    from tracklabel.media.service import IngestOptions
    from tracklabel.media.storage import MediaStore

EXIT_OK = 0
EXIT_USAGE = 2
SHOWN_SKIPPED = 10


def _report_skipped(plan: ExportPlan) -> None:
    from tracklabel.cli import err

    if not plan.skipped:
        return
    err.print(
        f"[yellow]skipped {len(plan.skipped)} track(s) without a revision for "
        f"--revision {plan.policy.value}:[/]",
        highlight=False,
    )
    for s in plan.skipped[:SHOWN_SKIPPED]:
        err.print(f"  {s.video}: track {s.track_id} ({s.reason})", highlight=False)
    if len(plan.skipped) > SHOWN_SKIPPED:
        err.print(f"  … and {len(plan.skipped) - SHOWN_SKIPPED} more", highlight=False)


def export_command(
    dataset: str,
    out: Path,
    fmt: ExportFormat,
    revision: RevisionPolicy,
    unconfirmed: Unconfirmed = Unconfirmed.keep,
) -> None:
    from tracklabel.cli import domain_errors, err, open_db, progress_bar
    from tracklabel.export import service
    from tracklabel.media.storage import MediaStore

    with open_db() as (settings, db), domain_errors():
        store = MediaStore(settings.media_root)
        with db.session() as session:
            found = service.find_dataset(session, dataset)
            plan = service.plan_export(session, found, revision, unconfirmed)
        with progress_bar() as bar:
            task = bar.add_task(f"export {plan.dataset_name}", total=plan.total_frames)
            path = service.export_to_path(
                db.session,
                store,
                plan,
                fmt,
                out,
                advance=lambda n: bar.advance(task, n),
            )
    _report_skipped(plan)
    err.print(
        f"exported {plan.num_tracks} tracks of {len(plan.videos)} videos "
        f"({fmt.value}, --revision {revision.value}, --unconfirmed {unconfirmed.value}) "
        f"to {path}",
        highlight=False,
    )


def _run_import(
    run: Callable[[Session, MediaStore, IngestOptions, ImportProgress], ImportResult],
) -> None:
    """Run one importer in one transaction with a progress bar, then report what it stored."""
    from tracklabel.cli import domain_errors, err, open_db, progress_bar
    from tracklabel.media.service import IngestOptions
    from tracklabel.media.storage import MediaStore

    with open_db() as (settings, db), domain_errors(), progress_bar() as bar:
        task = bar.add_task("import", total=None)

        def report(what: str, done: int, total: int | None) -> None:
            bar.update(task, description=what, completed=done, total=total)

        options = IngestOptions.from_settings(settings)
        with db.session() as session:
            result = run(session, MediaStore(settings.media_root), options, report)
            summary = [(v.name, v.id, v.num_frames, n) for v, n in result.videos]
            name, dataset_id = result.dataset.name, result.dataset.id
    for warning in result.warnings:
        err.print(f"[yellow]warning:[/] {warning}", highlight=False, soft_wrap=True)
    for video, video_id, frames, tracks in summary:
        typer.echo(f"{video} (id {video_id}): {frames} frames, {tracks} tracks")
    err.print(
        f"imported {len(summary)} videos, {sum(s[3] for s in summary)} tracks into dataset "
        f"{name!r} (id {dataset_id})",
        highlight=False,
    )


def import_command(root: Path, dataset: str | None) -> None:
    from tracklabel.export.importer import import_itto

    _run_import(
        lambda session, store, options, report: import_itto(
            session, store, root, options, dataset_name=dataset, progress=report
        )
    )


def import_tapvid_command(path: Path, dataset: str | None, fps: float | None) -> None:
    from tracklabel.export.tapvid_import import import_tapvid

    _run_import(
        lambda session, store, options, report: import_tapvid(
            session, store, path, options, dataset_name=dataset, fps=fps, progress=report
        )
    )


def dataset_stats_command(
    name: str, fmt: str = "md", revision: RevisionPolicy = RevisionPolicy.accepted
) -> int:
    """Print the statistics of the stored dataset ``name``, as ``stats ROOT`` does for a tree."""
    from tracklabel.cli import domain_errors, err, fail, open_db
    from tracklabel.export import service
    from tracklabel.export.stats import dataset_stats
    from tracklabel.media import repository as media_repository
    from tracklabel.metrics.stats import render_stats_markdown

    if fmt not in {"md", "json"}:
        err.print(f"[red]error:[/red] --format must be md or json, got {fmt!r}")
        return EXIT_USAGE
    with open_db() as (_settings, db), domain_errors():
        with db.session() as session:
            dataset = media_repository.get_dataset_by_name(session, name.strip())
            if dataset is None:
                raise fail(f"{name!r} is neither an ITTO folder nor a dataset", EXIT_USAGE)
            plan = service.plan_export(session, dataset, revision)
        stats = dataset_stats(db.session, plan)
    _report_skipped(plan)
    if fmt == "json":
        sys.stdout.write(json.dumps(stats.to_json_dict(), indent=2, allow_nan=False) + "\n")
    else:
        sys.stdout.write(render_stats_markdown(stats, title=plan.dataset_name))
    return EXIT_OK


def register(app: typer.Typer) -> None:
    """Add ``export``, ``import-itto`` and ``import-tapvid`` to ``app``."""

    @app.command("export")
    def export_cli(
        dataset: Annotated[str, typer.Argument(metavar="DATASET", help="dataset name")],
        out: Annotated[
            Path,
            typer.Argument(
                metavar="OUT", help="ITTO root folder (new or empty), or the .pkl/.csv file"
            ),
        ],
        fmt: Annotated[ExportFormat, typer.Option("--format", help="file format")] = (
            ExportFormat.itto
        ),
        revision: Annotated[
            RevisionPolicy,
            typer.Option(
                help="per track: the accepted revision, else the newest of the highest "
                "phase (accepted); the newest (newest); the newest of one phase (phaseN)"
            ),
        ] = RevisionPolicy.accepted,
        unconfirmed: Annotated[
            Unconfirmed,
            typer.Option(
                help="frames an assist proposed and nobody confirmed: exported like the rest "
                "(keep) or left out, marked not labelled (omit)"
            ),
        ] = Unconfirmed.keep,
    ) -> None:
        """Export a dataset: ITTO layout, TAP-Vid pickle or CSV (FORMATS.md)."""
        export_command(dataset, out, fmt, revision, unconfirmed)

    @app.command("import-itto")
    def import_itto_cli(
        root: Annotated[
            Path, typer.Argument(metavar="ROOT", help="ITTO-layout root (frames/, annotations/)")
        ],
        dataset: Annotated[
            str | None, typer.Option("--dataset", "-d", help="new dataset (default: ROOT's name)")
        ] = None,
    ) -> None:
        """Import an ITTO-layout tree (e.g. the public ITTO release) as a new dataset."""
        import_command(root, dataset)

    @app.command("import-tapvid")
    def import_tapvid_cli(
        path: Annotated[
            Path,
            typer.Argument(metavar="PKL", help="TAP-Vid pickle {video: {video, points, occluded}}"),
        ],
        dataset: Annotated[
            str | None, typer.Option("--dataset", "-d", help="new dataset (default: PKL's stem)")
        ] = None,
        fps: Annotated[
            float | None,
            typer.Option("--fps", help="frame rate of every video (TAP-Vid stores none)"),
        ] = None,
    ) -> None:
        """Import a TAP-Vid pickle (e.g. tapvid_davis.pkl) as a new dataset: each track is
        queried at its first visible frame, kind manual, phase 2."""
        import_tapvid_command(path, dataset, fps)
