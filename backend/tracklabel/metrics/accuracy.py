"""Annotator accuracy against Kubric gold (METRICS.md "Annotator accuracy"). Pure: numpy only.

For an annotation A of a gold track with ground truth G, both in the video's own pixels (no
rescaling), over the frames the annotator actually labelled (the query frame is never asked: its
answer is the query point itself):

- counted frames: G visible (``gt_visible``) and, for the error figures, A visible too
  (``both_visible``); both counts are reported;
- within_δ = share of G-visible frames where A is visible and ‖A − G‖ < δ (strict), δ ∈
  {1, 2, 4, 8, 16}; ``within_of_visible`` is the same count over both-visible frames (the share
  of placed points that are close, whatever the visibility calls);
- mean / median / p90 pixel error over frames where both are visible;
- visibility accuracy = share of all counted frames where A's flag equals G's; false-hidden rate
  = G visible but A hidden, over G-visible frames; false-visible rate = A visible but G hidden,
  over G-hidden frames; and the 2×2 confusion.

Figures pool frames: a group's (annotator's, phase's, video's) figures are those of all its
frames together (``Accuracy.merge``), so a long segment weighs more than a short one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

THRESHOLDS: tuple[int, ...] = (1, 2, 4, 8, 16)
# Histogram bin edges in px (log-spaced: phase-1 errors run from sub-pixel to far off).
HISTOGRAM_EDGES: tuple[float, ...] = (0, 0.5, 1, 2, 4, 8, 16, 32, 64, float("inf"))

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class Accuracy:
    """Additive counts and the per-frame errors behind every figure."""

    thresholds: tuple[int, ...] = THRESHOLDS
    frames: int = 0
    gt_visible: int = 0
    both_visible: int = 0
    within: tuple[int, ...] = ()  # per threshold: G and A visible and error < δ
    vis_vis: int = 0  # G visible, A visible
    vis_hidden: int = 0  # G visible, A hidden (false hidden)
    hidden_vis: int = 0  # G hidden, A visible (false visible)
    hidden_hidden: int = 0
    # Per both-visible frame: its error (px) and its distance in frames from the query frame.
    errors: FloatArray = field(default_factory=lambda: np.zeros(0))
    offsets: IntArray = field(default_factory=lambda: np.zeros(0, np.int64))

    def __post_init__(self) -> None:
        if not self.within:
            object.__setattr__(self, "within", (0,) * len(self.thresholds))

    # ---- figures -----------------------------------------------------------------------

    @property
    def gt_hidden(self) -> int:
        return self.frames - self.gt_visible

    def within_share(self) -> dict[int, float | None]:
        """within_δ in % of G-visible frames (None without any)."""
        pairs = zip(self.thresholds, self.within, strict=True)
        return {d: _pct(n, self.gt_visible) for d, n in pairs}

    def within_of_visible(self) -> dict[int, float | None]:
        pairs = zip(self.thresholds, self.within, strict=True)
        return {d: _pct(n, self.both_visible) for d, n in pairs}

    def mean_error(self) -> float | None:
        return float(self.errors.mean()) if self.errors.size else None

    def median_error(self) -> float | None:
        return float(np.median(self.errors)) if self.errors.size else None

    def p90_error(self) -> float | None:
        return float(np.percentile(self.errors, 90)) if self.errors.size else None

    def visibility_accuracy(self) -> float | None:
        return _pct(self.vis_vis + self.hidden_hidden, self.frames)

    def false_hidden_rate(self) -> float | None:
        return _pct(self.vis_hidden, self.gt_visible)

    def false_visible_rate(self) -> float | None:
        return _pct(self.hidden_vis, self.gt_hidden)

    def histogram(self, edges: Sequence[float] = HISTOGRAM_EDGES) -> list[int]:
        """Both-visible frames per error bin [edges[i], edges[i+1])."""
        counts, _ = np.histogram(self.errors, bins=np.asarray(edges, dtype=np.float64))
        return [int(c) for c in counts]

    def error_by_offset(self, max_offset: int | None = None) -> list[dict[str, Any]]:
        """Per distance from the query frame (1, 2, ...): both-visible frames, mean error and
        within 2 px among them (in %)."""
        if not self.errors.size:
            return []
        top = int(self.offsets.max()) if max_offset is None else max_offset
        out = []
        for d in range(1, top + 1):
            sel = self.offsets == d
            n = int(sel.sum())
            if n == 0:
                continue
            e = self.errors[sel]
            out.append(
                {
                    "offset": d,
                    "frames": n,
                    "mean_error": float(e.mean()),
                    "within_2_of_visible": 100.0 * float((e < 2).sum()) / n,
                }
            )
        return out

    def merge(self, other: Accuracy) -> Accuracy:
        if other.thresholds != self.thresholds:
            raise ValueError("cannot merge accuracies with different thresholds")
        return Accuracy(
            self.thresholds,
            self.frames + other.frames,
            self.gt_visible + other.gt_visible,
            self.both_visible + other.both_visible,
            tuple(a + b for a, b in zip(self.within, other.within, strict=True)),
            self.vis_vis + other.vis_vis,
            self.vis_hidden + other.vis_hidden,
            self.hidden_vis + other.hidden_vis,
            self.hidden_hidden + other.hidden_hidden,
            np.concatenate([self.errors, other.errors]),
            np.concatenate([self.offsets, other.offsets]),
        )

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "frames": self.frames,
            "gt_visible": self.gt_visible,
            "both_visible": self.both_visible,
            "within": {str(d): v for d, v in self.within_share().items()},
            "within_of_visible": {str(d): v for d, v in self.within_of_visible().items()},
            "mean_error": self.mean_error(),
            "median_error": self.median_error(),
            "p90_error": self.p90_error(),
            "visibility_accuracy": self.visibility_accuracy(),
            "false_hidden_rate": self.false_hidden_rate(),
            "false_visible_rate": self.false_visible_rate(),
            "confusion": {
                "gt_visible": {"visible": self.vis_vis, "hidden": self.vis_hidden},
                "gt_hidden": {"visible": self.hidden_vis, "hidden": self.hidden_hidden},
            },
        }


def _pct(n: int, d: int) -> float | None:
    return 100.0 * n / d if d else None


def merge_all(items: Iterable[Accuracy], thresholds: tuple[int, ...] = THRESHOLDS) -> Accuracy:
    out = Accuracy(thresholds)
    for item in items:
        out = out.merge(item)
    return out


def track_accuracy(
    annotation: ArrayLike,
    truth: ArrayLike,
    frames: ArrayLike,
    query_frame: int,
    thresholds: tuple[int, ...] = THRESHOLDS,
) -> Accuracy:
    """One annotation of one gold track. ``annotation`` and ``truth`` are [T, 3] (x, y, visible
    > 0.5), ``frames`` the frame indices the annotator labelled (others are ignored). A visible
    annotation without a finite position counts as hidden."""
    a = np.asarray(annotation, dtype=np.float64)
    g = np.asarray(truth, dtype=np.float64)
    if a.shape != g.shape or a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"annotation {a.shape} and truth {g.shape} must both be [T, 3]")
    t = np.unique(np.asarray(frames, dtype=np.int64))
    if t.size and (t[0] < 0 or t[-1] >= len(g)):
        raise ValueError(f"frames must lie in 0..{len(g) - 1}")
    a, g = a[t], g[t]
    a_vis = (a[:, 2] > 0.5) & np.isfinite(a[:, :2]).all(axis=1)
    g_vis = g[:, 2] > 0.5
    both = a_vis & g_vis
    err = np.hypot(a[both, 0] - g[both, 0], a[both, 1] - g[both, 1])
    within = tuple(int((err < d).sum()) for d in thresholds)
    return Accuracy(
        thresholds,
        frames=int(t.size),
        gt_visible=int(g_vis.sum()),
        both_visible=int(both.sum()),
        within=within,
        vis_vis=int(both.sum()),
        vis_hidden=int((g_vis & ~a_vis).sum()),
        hidden_vis=int((~g_vis & a_vis).sum()),
        hidden_hidden=int((~g_vis & ~a_vis).sum()),
        errors=err,
        offsets=np.abs(t[both] - int(query_frame)),
    )
