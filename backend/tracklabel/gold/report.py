"""Rendering a gold :class:`QualityReport` as JSON, Markdown and a self-contained HTML page
(tables and SVG plots: the error histogram and the error by distance from the query frame)."""

from __future__ import annotations

import html
import io
import itertools
import math
from typing import Any

from tracklabel.gold.quality import PAPER, PHASE_NAMES, TAPVID_WITHIN_2, QualityReport
from tracklabel.metrics.accuracy import HISTOGRAM_EDGES, THRESHOLDS, Accuracy


def _edges_json() -> list[float | None]:
    return [None if math.isinf(e) else e for e in HISTOGRAM_EDGES]


def report_to_json_dict(r: QualityReport) -> dict[str, Any]:
    phases = []
    for phase, acc in r.phases.items():
        phases.append(
            {
                "phase": phase,
                "name": PHASE_NAMES.get(phase, f"Phase {phase}"),
                "tracks": r.phase_tracks[phase],
                "accuracy": acc.to_json_dict(),
                "paper": PAPER.get(phase),
                "histogram": acc.histogram(),
                "error_by_offset": acc.error_by_offset(),
            }
        )
    table = []
    for phase in (1, 2):
        acc = r.phases.get(phase, Accuracy())
        table.append(
            {
                "phase": phase,
                "name": PHASE_NAMES[phase],
                "within_2": acc.within_share()[2],
                "mean_error": acc.mean_error(),
                "paper_within_2": PAPER[phase]["within_2"],
                "paper_mean_error": PAPER[phase]["mean_error"],
            }
        )
    return {
        "scope": {"kind": r.scope_kind, "id": r.scope_id, "name": r.scope_name},
        "gold_tracks": r.gold_tracks,
        "thresholds": list(THRESHOLDS),
        "histogram_edges": _edges_json(),
        "overall": r.overall.to_json_dict(),
        "phases": phases,
        "paper_table": table,
        "tapvid_within_2": TAPVID_WITHIN_2,
        "annotators": [
            {
                "user_id": a.user_id,
                "name": a.name,
                "phase": a.phase,
                "units": a.units,
                "accuracy": a.accuracy.to_json_dict(),
            }
            for a in r.annotators
        ],
        "provenance": [
            {"phase": phase, "provenance": name, "accuracy": acc.to_json_dict()}
            for phase, split in r.provenance.items()
            for name, acc in split.items()
        ],
        "videos": [
            {
                "video_id": v.video_id,
                "name": v.name,
                "phase": v.phase,
                "tracks": v.tracks,
                "accuracy": v.accuracy.to_json_dict(),
            }
            for v in r.videos
        ],
    }


def _f(v: float | None, digits: int = 2) -> str:
    return "—" if v is None else f"{v:.{digits}f}"


FIGURE_HEADERS = [
    *(f"< {d} px" for d in THRESHOLDS),
    "mean px",
    "median px",
    "p90 px",
    "visibility",
    "false hidden",
    "false visible",
    "frames (G vis / both)",
]


def _figures(a: Accuracy) -> list[str]:
    w = a.within_share()
    return [
        *(_f(w[d], 1) for d in THRESHOLDS),
        _f(a.mean_error()),
        _f(a.median_error()),
        _f(a.p90_error()),
        _f(a.visibility_accuracy(), 1),
        _f(a.false_hidden_rate(), 1),
        _f(a.false_visible_rate(), 1),
        f"{a.gt_visible} / {a.both_visible}",
    ]


def _tables(r: QualityReport) -> list[tuple[str, list[str], list[list[str]]]]:
    """(title, header, rows) of every table, shared by Markdown and HTML."""
    paper_rows = []
    for phase in (1, 2):
        acc = r.phases.get(phase, Accuracy())
        paper_rows.append(
            [
                PHASE_NAMES[phase],
                _f(acc.within_share()[2]),
                _f(acc.mean_error()),
                _f(PAPER[phase]["within_2"]),
                _f(PAPER[phase]["mean_error"]),
            ]
        )
    paper = (
        "Phase 1 vs phase 2 (the paper's form; TAP-Vid's pipeline: "
        f"{TAPVID_WITHIN_2:g} % within 2 px)",
        ["", "within 2 px (%)", "mean error (px)", "paper: within 2 px (%)", "paper: mean (px)"],
        paper_rows,
    )
    phases = (
        "Per phase (what the pipeline produced)",
        ["phase", "tracks", *FIGURE_HEADERS],
        [
            [PHASE_NAMES.get(p, str(p)), str(r.phase_tracks[p]), *_figures(a)]
            for p, a in r.phases.items()
        ],
    )
    annotators = (
        "Per annotator (their own work)",
        ["annotator", "phase", "segments / tracks", *FIGURE_HEADERS],
        [[a.name, str(a.phase), str(a.units), *_figures(a.accuracy)] for a in r.annotators],
    )
    videos = (
        "Per gold video",
        ["video", "phase", "tracks", *FIGURE_HEADERS],
        [[v.name, str(v.phase), str(v.tracks), *_figures(v.accuracy)] for v in r.videos],
    )
    overall = ("Overall (all annotators' work)", FIGURE_HEADERS, [_figures(r.overall)])
    tables = [paper, phases, annotators, videos, overall]
    assisted = [
        (phase, name, acc)
        for phase, split in r.provenance.items()
        for name, acc in split.items()
        if acc.frames
    ]
    if any(name != "human" for _p, name, _a in assisted):
        tables.insert(
            2,
            (
                "Per phase and provenance (human, confirmed or unconfirmed assist proposal)",
                ["phase", "provenance", *FIGURE_HEADERS],
                [[PHASE_NAMES.get(p, str(p)), name, *_figures(a)] for p, name, a in assisted],
            ),
        )
    return tables


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def render_markdown(r: QualityReport) -> str:
    lines = [
        f"# Gold quality: {r.scope_kind} {_md_escape(r.scope_name)!s}",
        "",
        f"{r.gold_tracks} gold tracks. Errors in the gold videos' pixels; within δ over frames "
        "where the ground truth is visible; mean, median and p90 over frames both call visible.",
    ]
    for title, header, rows in _tables(r):
        lines += ["", f"## {title}", "", "| " + " | ".join(header) + " |"]
        lines.append("|" + "---|" * len(header))
        if not rows:
            lines.append("| " + " | ".join(["—"] * len(header)) + " |")
        for row in rows:
            lines.append("| " + " | ".join(_md_escape(c) for c in row) + " |")
    return "\n".join(lines) + "\n"


def _svg(fig: Any) -> str:
    buf = io.StringIO()
    fig.savefig(buf, format="svg")
    text = buf.getvalue()
    return text[text.index("<svg") :]


def plot_svgs(r: QualityReport) -> dict[str, str]:
    """The error histogram and the error by distance from the query frame, per phase."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    labels = [
        f"{a:g}–{b:g}" if not math.isinf(b) else f"≥{a:g}"
        for a, b in itertools.pairwise(HISTOGRAM_EDGES)
    ]
    hist = Figure(figsize=(7.0, 3.2), layout="constrained")
    FigureCanvasAgg(hist)
    ax = hist.subplots()
    n = max(1, len(r.phases))
    for k, (phase, acc) in enumerate(r.phases.items()):
        counts = acc.histogram()
        total = max(1, sum(counts))
        xs = [i + (k - (n - 1) / 2) * 0.8 / n for i in range(len(counts))]
        share = [100.0 * c / total for c in counts]
        ax.bar(xs, share, width=0.8 / n, label=PHASE_NAMES.get(phase, str(phase)))
    ax.set_xticks(range(len(labels)), labels, fontsize="small")
    ax.set_xlabel("error (px)")
    ax.set_ylabel("frames (%)")
    ax.grid(axis="y", alpha=0.3)
    if r.phases:
        ax.legend(fontsize="small")

    over = Figure(figsize=(7.0, 3.2), layout="constrained")
    FigureCanvasAgg(over)
    ax2 = over.subplots()
    for phase, acc in r.phases.items():
        rows = acc.error_by_offset()
        ax2.plot(
            [row["offset"] for row in rows],
            [row["mean_error"] for row in rows],
            marker=".",
            label=PHASE_NAMES.get(phase, str(phase)),
        )
    ax2.set_xlabel("frames from the query frame")
    ax2.set_ylabel("mean error (px)")
    ax2.grid(alpha=0.3)
    if r.phases:
        ax2.legend(fontsize="small")
    return {"histogram": _svg(hist), "error_by_offset": _svg(over)}


def render_html(r: QualityReport) -> str:
    e = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>Gold quality: {e(r.scope_name)}</title>",
        "<style>body{font:14px system-ui,sans-serif;margin:2rem;max-width:80rem}"
        "table{border-collapse:collapse;margin:.5rem 0 1.5rem}td,th{border:1px solid #ccc;"
        "padding:.25rem .5rem;text-align:right}th:first-child,td:first-child{text-align:left}"
        "</style></head><body>",
        f"<h1>Gold quality: {e(r.scope_kind)} {e(r.scope_name)}</h1>",
        f"<p>{r.gold_tracks} gold tracks. Errors in the gold videos' pixels.</p>",
    ]
    for title, header, rows in _tables(r):
        parts.append(f"<h2>{e(title)}</h2><table><thead><tr>")
        parts += [f"<th>{e(h)}</th>" for h in header]
        parts.append("</tr></thead><tbody>")
        for row in rows:
            parts.append("<tr>" + "".join(f"<td>{e(c)}</td>" for c in row) + "</tr>")
        parts.append("</tbody></table>")
    plots = plot_svgs(r)
    parts.append("<h2>Error histogram</h2>" + plots["histogram"])
    parts.append("<h2>Error by distance from the query frame</h2>" + plots["error_by_offset"])
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
