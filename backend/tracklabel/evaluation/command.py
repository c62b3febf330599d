"""Command-line entry points ``tracklabel evaluate`` and ``tracklabel stats`` on ITTO file trees.

The report goes to stdout (so it can be redirected), progress and problems to stderr. Exit codes:

- 0: every video of every tracker was evaluated;
- 1: the report was produced, but some prediction (or ground-truth) video failed validation and was
  skipped; the messages are in the report (Markdown "Notes", JSON ``errors``/``ground_truth``), so
  a benchmark script cannot mistake a partial evaluation for a complete one;
- 2: nothing could be evaluated: bad option, missing directory, no loadable ground truth.

``register(app)`` adds both commands to a Typer app; the functions can also be called directly.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console

# The evaluation itself (NumPy, Matplotlib for --plot) is imported by the commands that run it:
# `tracklabel --help` and every other command need none of it.
if TYPE_CHECKING:
    from tracklabel.metrics.stats import DatasetStats

EXIT_OK = 0
EXIT_PARTIAL = 1
EXIT_USAGE = 2


def _usage_problem(
    gt: Path, pred: list[Path], names: list[str], query_mode: str, vis: float, fmt: str
) -> str | None:
    from tracklabel.evaluation.evaluate import QUERY_MODES
    from tracklabel.evaluation.report import RENDERERS

    if fmt not in RENDERERS:
        return f"--format must be one of {', '.join(RENDERERS)}, got {fmt!r}"
    if query_mode not in QUERY_MODES:
        return f"--query-mode must be one of {', '.join(QUERY_MODES)}, got {query_mode!r}"
    if not 0.0 <= vis <= 1.0:
        return f"--vis-threshold must lie in [0, 1], got {vis}"
    if not pred:
        return "give at least one --pred DIR"
    if len(names) != len(pred):
        return f"{len(names)} --name for {len(pred)} --pred; give one name per directory or none"
    if len(set(names)) != len(names):
        return f"tracker names must be unique (got {', '.join(names)}); use --name"
    missing = [str(p) for p in [gt, *pred] if not p.is_dir()]
    if missing:
        return f"not a directory: {', '.join(missing)}"
    return None


def evaluate_command(
    gt: Path,
    pred: list[Path],
    name: list[str] | None = None,
    query_mode: str = "first",
    vis_threshold: float = 0.5,
    fmt: str = "md",
    plot: Path | None = None,
) -> int:
    """Evaluate each ``pred`` directory against the ITTO tree ``gt``; print the report on stdout."""
    from tracklabel.evaluation.evaluate import evaluate
    from tracklabel.evaluation.itto import IttoFormatError, load_itto_ground_truth
    from tracklabel.evaluation.report import RENDERERS
    from tracklabel.progress import progress_bar

    err = Console(stderr=True, soft_wrap=True)
    names = list(name) if name else [p.resolve().name for p in pred]
    problem = _usage_problem(gt, pred, names, query_mode, vis_threshold, fmt)
    if problem:
        err.print(f"[red]error:[/red] {problem}")
        return EXIT_USAGE
    try:
        ground_truth = load_itto_ground_truth(gt)
    except IttoFormatError as exc:
        err.print(f"[red]error:[/red] {exc}")
        return EXIT_USAGE
    if not ground_truth.videos:
        err.print(f"[red]error:[/red] no loadable ground-truth video under {gt}")
        for msg in ground_truth.errors:
            err.print(f"  {msg}")
        return EXIT_USAGE
    with progress_bar(err) as bar:
        task = bar.add_task("evaluating", total=len(ground_truth.videos) * len(pred))
        report = evaluate(
            ground_truth, pred, names, query_mode, vis_threshold, lambda: bar.advance(task)
        )
    sys.stdout.write(RENDERERS[fmt](report))
    sys.stdout.flush()
    if plot is not None:
        from tracklabel.metrics.curve import plot_failure_curves

        plot_failure_curves({t.name: t.curve for t in report.trackers}, plot)
        err.print(f"failure curve written to {plot}")
    if report.has_errors:
        count = len(report.gt_errors) + sum(len(t.errors) for t in report.trackers)
        err.print(f"[yellow]{count} video(s) failed validation and were skipped; see the report")
        return EXIT_PARTIAL
    return EXIT_OK


def stats_from_itto_root(root: Path) -> DatasetStats:
    """Dataset statistics of an ITTO tree; masks from ``<root>/masks/<video>/<t>.png`` if present.

    Videos that fail to load are skipped and listed in ``DatasetStats.errors``.
    """
    from tracklabel.evaluation.itto import iter_masks, load_itto_ground_truth
    from tracklabel.metrics.stats import VideoTracks, compute_dataset_stats

    ground_truth = load_itto_ground_truth(root)

    def videos() -> Iterator[VideoTracks]:
        for v in ground_truth.videos:
            yield VideoTracks(
                name=v.name,
                tracks=v.tracks,
                visible=v.visible,
                width=v.width,
                height=v.height,
                kinds=v.kinds,
                object_ids=v.object_ids if v.has_sidecar else None,
                masks=iter_masks(root, v.name),
            )

    stats = compute_dataset_stats(videos())
    return dataclasses.replace(stats, errors=list(ground_truth.errors))


def stats_command(root: Path, fmt: str = "md") -> int:
    """Print the dataset statistics of an ITTO tree (``md`` or ``json``)."""
    from tracklabel.evaluation.itto import IttoFormatError
    from tracklabel.metrics.stats import render_stats_markdown

    err = Console(stderr=True, soft_wrap=True)
    if fmt not in {"md", "json"}:
        err.print(f"[red]error:[/red] --format must be md or json, got {fmt!r}")
        return EXIT_USAGE
    try:
        stats = stats_from_itto_root(root)
    except IttoFormatError as exc:
        err.print(f"[red]error:[/red] {exc}")
        return EXIT_USAGE
    if fmt == "json":
        import json

        sys.stdout.write(json.dumps(stats.to_json_dict(), indent=2, allow_nan=False) + "\n")
    else:
        sys.stdout.write(render_stats_markdown(stats, title=root.resolve().name))
    return EXIT_PARTIAL if stats.errors else EXIT_OK


def register(app: typer.Typer) -> None:
    """Add ``evaluate`` and ``stats`` to ``app`` with the documented options."""

    @app.command("evaluate")
    def evaluate_cli(
        gt: Annotated[Path, typer.Option("--gt", help="ITTO-layout ground truth root")],
        pred: Annotated[list[Path], typer.Option("--pred", help="predictions dir (repeatable)")],
        name: Annotated[
            list[str] | None, typer.Option("--name", help="tracker name per --pred")
        ] = None,
        query_mode: Annotated[str, typer.Option("--query-mode", help="first|strided")] = "first",
        vis_threshold: Annotated[
            float, typer.Option("--vis-threshold", help="float visibility > this is visible")
        ] = 0.5,
        fmt: Annotated[str, typer.Option("--format", help="md|latex|json")] = "md",
        plot: Annotated[Path | None, typer.Option("--plot", help="failure curve .png/.svg")] = None,
    ) -> None:
        """Evaluate trackers with the ITTO partitioned metrics (report on stdout)."""
        raise typer.Exit(evaluate_command(gt, pred, name, query_mode, vis_threshold, fmt, plot))

    @app.command("stats")
    def stats_cli(
        target: Annotated[
            str,
            typer.Argument(metavar="DATASET|ROOT", help="ITTO-layout root, or a dataset's name"),
        ],
        fmt: Annotated[str, typer.Option("--format", help="md|json")] = "md",
        revision: Annotated[
            str,
            typer.Option(help="stored datasets: accepted|newest|phase1|phase2|phase3"),
        ] = "accepted",
    ) -> None:
        """Dataset statistics (paper Tables 1, 2, 6, 7) of an ITTO tree or a stored dataset."""
        if Path(target).is_dir():
            raise typer.Exit(stats_command(Path(target), fmt))
        # Imported here: statistics of a file tree need no database.
        from tracklabel.export.command import dataset_stats_command
        from tracklabel.export.policy import RevisionPolicy

        try:
            policy = RevisionPolicy(revision)
        except ValueError:
            choices = "|".join(p.value for p in RevisionPolicy)
            typer.echo(f"error: --revision must be one of {choices}", err=True)
            raise typer.Exit(EXIT_USAGE) from None
        raise typer.Exit(dataset_stats_command(target, fmt, policy))
