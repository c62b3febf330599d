"""Rendering an :class:`EvaluationReport` as JSON (METRICS.md shape), Markdown and LaTeX.

The tables follow the paper: rows = trackers, columns = Average (AJ, δ, OA), then each bucket's
(AJ, δ, OA). Table 3 holds the average, track motion and reappearance frequency; the occlusion
rate, query type and PDV partitions follow in the same layout, one table each.

The JSON's ``trackers`` subtree is exactly the METRICS.md shape; diagnostics (validation errors,
excluded counts, warnings, ground-truth summary) sit beside it at the top level so that the
documented subtree stays unchanged.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from tracklabel.evaluation.evaluate import EvaluationReport, Figures, TrackerResult
from tracklabel.metrics.partitions import PARTITIONS

TITLES: dict[str, str] = {
    "motion": "Track Motion",
    "reappearance": "Reappearance Frequency",
    "occlusion_rate": "Track Occlusion Rate",
    "query_type": "Query Type",
    "pdv": "Track PDV",
}
TEX_LABELS: dict[str, str] = {
    "[0,0.5)": r"$[0\%,0.5\%)$",
    "[0.5,1.5)": r"$[0.5\%,1.5\%)$",
    "[1.5,5)": r"$[1.5\%,5\%)$",
    "[5,100]": r"$[5\%,100\%]$",
    "[0,1)": r"$[0,1)$",
    "[1,3)": r"$[1,3)$",
    "[3,inf)": r"$[3,\infty)$",
    "[0,24]": r"$[0,24]$",
    "(24,72]": r"$(24,72]$",
    "(72,100]": r"$(72,100]$",
    "<0.05": r"$<0.05$",
    ">=0.05": r"$\geq 0.05$",
}
MAIN_TABLE = ("motion", "reappearance")
EXTRA_TABLES = ("occlusion_rate", "query_type", "pdv")

Getter = Callable[[TrackerResult], Figures]
Group = tuple[str, list[tuple[str, Getter]]]


def _figures_json(f: Figures, count_key: str) -> dict[str, Any]:
    return {"AJ": f.AJ, "delta_avg": f.delta_avg, "OA": f.OA, count_key: f.count}


def report_to_json_dict(report: EvaluationReport) -> dict[str, Any]:
    trackers = {
        t.name: {
            "average": _figures_json(t.average, "videos"),
            "partitions": {
                part: {label: _figures_json(f, "tracks") for label, f in buckets.items()}
                for part, buckets in t.partitions.items()
            },
        }
        for t in report.trackers
    }
    return {
        "trackers": trackers,
        "errors": {t.name: t.errors for t in report.trackers},
        "warnings": {t.name: t.warnings for t in report.trackers},
        "excluded": {
            t.name: {"videos": t.excluded_videos, "tracks": t.excluded_tracks}
            for t in report.trackers
        },
        "ground_truth": {
            "root": str(report.gt_root),
            "videos": report.gt_videos,
            "tracks": report.gt_tracks,
            "errors": report.gt_errors,
        },
        "settings": {"query_mode": report.query_mode, "vis_threshold": report.vis_threshold},
    }


def render_json(report: EvaluationReport) -> str:
    return json.dumps(report_to_json_dict(report), indent=2, allow_nan=False) + "\n"


def _partition_group(part: str) -> Group:
    def getter(label: str) -> Getter:
        return lambda t: t.partitions[part][label]

    return TITLES[part], [(label, getter(label)) for label in PARTITIONS[part]]


def _groups(parts: tuple[str, ...], with_average: bool) -> list[Group]:
    groups: list[Group] = [("Average", [("", lambda t: t.average)])] if with_average else []
    return groups + [_partition_group(p) for p in parts]


def _cell(value: float | None) -> str:
    return "–" if value is None else f"{value:.1f}"


def _values(f: Figures) -> list[float | None]:
    return [f.AJ, f.delta_avg, f.OA]


def _markdown_table(report: EvaluationReport, groups: list[Group]) -> list[str]:
    header = ["Tracker"]
    for title, buckets in groups:
        for label, _ in buckets:
            name = f"{title} {label}".strip()
            header += [f"{name} AJ", "δ", "OA"]
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    for t in report.trackers:
        cells = [t.name.replace("|", r"\|")]
        for _, buckets in groups:
            for _, get in buckets:
                cells += [_cell(v) for v in _values(get(t))]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _notes(report: EvaluationReport) -> list[str]:
    lines: list[str] = []
    for msg in report.gt_errors:
        lines.append(f"- ground truth: {msg} (video skipped for every tracker)")
    for t in report.trackers:
        for msg in t.errors:
            lines.append(f"- **{t.name}**: {msg}")
        for msg in t.warnings:
            lines.append(f"- {t.name} (warning): {msg}")
        for scope, counts in (("videos", t.excluded_videos), ("tracks", t.excluded_tracks)):
            left_out = {m: n for m, n in counts.items() if n}
            if left_out:
                detail = ", ".join(f"{m} {n}" for m, n in left_out.items())
                lines.append(
                    f"- {t.name}: {scope} with an empty denominator, left out of the mean: {detail}"
                )
    return lines


def render_markdown(report: EvaluationReport) -> str:
    lines = [
        "# Tracker evaluation (ITTO)",
        "",
        f"Ground truth `{report.gt_root}`: {report.gt_videos:,} videos, {report.gt_tracks:,} "
        f"tracks. Query mode `{report.query_mode}`, visibility threshold {report.vis_threshold:g}. "
        "AJ, δ (δ_avg) and OA in %, at 256×256; Average = mean over videos, buckets = mean over "
        "tracks.",
        "",
        "## Average, track motion and reappearance frequency",
        "",
        *_markdown_table(report, _groups(MAIN_TABLE, with_average=True)),
    ]
    for part in EXTRA_TABLES:
        lines += ["", f"## {TITLES[part]}", "", *_markdown_table(report, _groups((part,), False))]
    lines += ["", "## Tracks per bucket", ""]
    for t in report.trackers:
        parts = "; ".join(
            f"{part} " + " / ".join(f"{label} {f.count}" for label, f in buckets.items())
            for part, buckets in t.partitions.items()
        )
        lines.append(f"- {t.name} ({t.average.count} videos): {parts}")
    notes = _notes(report)
    if notes:
        lines += ["", "## Notes", "", *notes]
    return "\n".join(lines) + "\n"


def _tex_escape(text: str) -> str:
    table = {
        "\\": r"\textbackslash{}",
        "&": r"\&",
        "%": r"\%",
        "$": r"\$",
        "#": r"\#",
        "_": r"\_",
        "{": r"\{",
        "}": r"\}",
        "~": r"\textasciitilde{}",
        "^": r"\^{}",
    }
    return "".join(table.get(c, c) for c in text)


def _latex_table(report: EvaluationReport, groups: list[Group], caption: str) -> list[str]:
    widths = [3 * len(buckets) for _, buckets in groups]
    spec = "l|" + "|".join("r" * w for w in widths)
    top = [r"\multicolumn{1}{c|}{}"]
    mid = [r"\multicolumn{1}{c|}{}"]
    last = len(groups) - 1
    for g, ((title, buckets), width) in enumerate(zip(groups, widths, strict=True)):
        bar = "" if g == last else "|"
        top.append(rf"\multicolumn{{{width}}}{{c{bar}}}{{\textbf{{{_tex_escape(title)}}}}}")
        for b, (label, _) in enumerate(buckets):
            inner = "" if (g == last and b == len(buckets) - 1) else "|"
            text = TEX_LABELS.get(label, _tex_escape(label))
            mid.append(rf"\multicolumn{{3}}{{c{inner}}}{{{text}}}")
    columns = sum(widths)
    heads = [""] + [r"\textbf{AJ}", r"$\delta$", r"\textbf{OA}"] * (columns // 3)
    rows = [
        [_values(get(t)) for _, buckets in groups for _, get in buckets] for t in report.trackers
    ]
    flat = [[v for triple in row for v in triple] for row in rows]
    best = [
        max((round(v, 1) for r in flat if (v := r[c]) is not None), default=None)
        for c in range(columns)
    ]
    lines = [
        r"\begin{table}[t]",
        r"\centering",
        rf"\caption{{{caption}}}",
        r"\resizebox{\textwidth}{!}{%",
        rf"\begin{{tabular}}{{{spec}}}",
        r"\toprule",
        " & ".join(top) + r" \\ \hline",
        " & ".join(mid) + r" \\",
        " & ".join(heads) + r" \\",
        r"\midrule",
    ]
    for t, values in zip(report.trackers, flat, strict=True):
        cells = [_tex_escape(t.name)]
        for c, v in enumerate(values):
            text = _cell(v)
            if v is not None and len(report.trackers) > 1 and round(v, 1) == best[c]:
                text = rf"\textbf{{{text}}}"
            cells.append(text)
        lines.append(" & ".join(cells) + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", "}", r"\end{table}"]
    return lines


def render_latex(report: EvaluationReport) -> str:
    lines = [
        f"% Tracker evaluation (ITTO), ground truth {report.gt_root}; query mode "
        f"{report.query_mode}; needs booktabs and graphicx. Best value per column in bold.",
        *_latex_table(
            report,
            _groups(MAIN_TABLE, with_average=True),
            "Performance on ITTO: average and along track motion and reappearance frequency.",
        ),
    ]
    for part in EXTRA_TABLES:
        caption = f"Performance along {TITLES[part].lower()} tiers."
        lines += ["", *_latex_table(report, _groups((part,), False), caption)]
    notes = _notes(report)
    if notes:
        lines += ["", *[f"% {n.lstrip('- ').replace('**', '')}" for n in notes]]
    return "\n".join(lines) + "\n"


RENDERERS: dict[str, Callable[[EvaluationReport], str]] = {
    "md": render_markdown,
    "latex": render_latex,
    "json": render_json,
}
