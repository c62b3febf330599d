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


def quality_command(ref: str, fmt: str, out: Path | None) -> None:
    import json
    import sys

    from tracklabel.cli import domain_errors, err, fail, open_db
    from tracklabel.gold import report
    from tracklabel.gold.quality import quality_report
    from tracklabel.gold.service import resolve_scope

    if fmt not in ("md", "json", "html"):
        raise fail(f"--format must be md, json or html, not {fmt!r}", 2)
    with open_db() as (_settings, db), domain_errors(), db.session() as session:
        kind, scope_id, name = resolve_scope(session, ref)
        r = quality_report(session, kind, scope_id, name)
    if fmt == "json":
        text = json.dumps(report.report_to_json_dict(r), indent=2, allow_nan=False) + "\n"
    elif fmt == "md":
        text = report.render_markdown(r)
    else:
        text = report.render_html(r)
    if out is None:
        sys.stdout.write(text)
    else:
        out.write_text(text, encoding="utf-8")
        err.print(f"wrote the {kind} {name!r} gold report to {out}", highlight=False)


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

    @app.command("quality")
    def quality_cli(
        ref: Annotated[
            str,
            typer.Argument(
                metavar="CAMPAIGN|DATASET",
                help="a campaign or gold dataset name (campaign:NAME / dataset:NAME if both)",
            ),
        ],
        fmt: Annotated[str, typer.Option("--format", help="md, json or html")] = "md",
        out: Annotated[Path | None, typer.Option("--out", help="write here, not stdout")] = None,
    ) -> None:
        """Annotator accuracy on gold (METRICS.md): per annotator, phase, video and overall,
        phase 1 vs phase 2 beside the paper's figures; html adds the plots."""
        quality_command(ref, fmt, out)
