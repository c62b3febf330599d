"""Command-line entry points ``tracklabel import-kubric`` and ``tracklabel quality``.

``register(app)`` adds them; the CLI helpers are imported from ``tracklabel.cli`` inside the
functions (that module imports this one while it is being set up).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def import_kubric_command(
    path: Path, dataset: str, name: str | None, size: str | None, fps: float | None
) -> None:
    from tracklabel.cli import domain_errors
    from tracklabel.export.command import _run_import
    from tracklabel.gold.importer import GoldOptions, import_kubric
    from tracklabel.gold.service import parse_size

    with domain_errors():
        options = GoldOptions(name=name, size=parse_size(size), fps=fps)
    _run_import(
        lambda session, store, ingest, report: import_kubric(
            session, store, path, ingest, dataset, options, progress=report
        )
    )


def register(app: typer.Typer) -> None:
    @app.command("import-kubric")
    def import_kubric_cli(
        path: Annotated[
            Path,
            typer.Argument(
                metavar="PATH",
                help="Kubric .npz or pickle, a `tracklabel synth` folder, or CoTracker's "
                "<seq>/ (or a folder of them)",
            ),
        ],
        dataset: Annotated[
            str, typer.Option("--dataset", "-d", help="gold dataset (created if new)")
        ],
        name: Annotated[str | None, typer.Option(help="video name (one video only)")] = None,
        size: Annotated[
            str | None,
            typer.Option(
                help="fit to WxH (scale to cover, crop the centre; tracks follow exactly), "
                "e.g. the size of the real videos"
            ),
        ] = None,
        fps: Annotated[
            float | None, typer.Option(help="frame rate (default: the source's)")
        ] = None,
    ) -> None:
        """Import gold videos with exact ground-truth tracks (FORMATS.md "Kubric point
        tracks"); their ground truth is stored apart and shown to admins only."""
        import_kubric_command(path, dataset, name, size, fps)
