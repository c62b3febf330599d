"""Catastrophic failure curve (METRICS.md, paper Fig. "Catastrophic Track Failure").

Per frame index t: the share of ground-truth-visible points whose prediction is more than 2, 4 and
6 px away at 256×256 scale, pooled over all tracks of all videos that have a frame t. Predicted
visibility is ignored: the curve measures where the prediction is, not what it claims.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from tracklabel.metrics.tapvid import FloatArray, IntArray

CURVE_THRESHOLDS: tuple[int, ...] = (2, 4, 6)


@dataclass(frozen=True)
class FailureCurve:
    thresholds: tuple[int, ...]
    visible: IntArray  # [T] GT-visible points at frame t
    failed: IntArray  # [K, T] of those, how many are more than thresholds[k] away

    @classmethod
    def empty(cls, thresholds: Sequence[int] = CURVE_THRESHOLDS) -> FailureCurve:
        k = len(thresholds)
        return cls(tuple(thresholds), np.zeros(0, np.int64), np.zeros((k, 0), np.int64))

    def share_percent(self) -> FloatArray:
        """[K, T] failure rate in %, NaN at frames without a visible point."""
        with np.errstate(divide="ignore", invalid="ignore"):
            out: FloatArray = 100.0 * self.failed / self.visible
        return out

    def merge(self, other: FailureCurve) -> FailureCurve:
        """Pool two curves frame by frame; the shorter is padded with zero counts."""
        if other.thresholds != self.thresholds:
            raise ValueError("cannot merge curves with different thresholds")
        t = max(len(self.visible), len(other.visible))
        visible = np.zeros(t, np.int64)
        failed = np.zeros((len(self.thresholds), t), np.int64)
        for c in (self, other):
            visible[: len(c.visible)] += c.visible
            failed[:, : c.failed.shape[1]] += c.failed
        return FailureCurve(self.thresholds, visible, failed)

    def to_json_dict(self) -> dict[str, Any]:
        share = self.share_percent()
        return {
            "thresholds": list(self.thresholds),
            "visible": self.visible.tolist(),
            "failure_percent": {
                str(th): [None if np.isnan(v) else float(v) for v in share[k]]
                for k, th in enumerate(self.thresholds)
            },
        }


def failure_counts(
    gt_tracks256: ArrayLike,
    gt_visible: ArrayLike,
    pred_tracks256: ArrayLike,
    thresholds: Sequence[int] = CURVE_THRESHOLDS,
) -> FailureCurve:
    """Counts for one video: tracks [N, T, 2] at 256×256 scale, visibility [N, T]."""
    gt = np.asarray(gt_tracks256, dtype=np.float64)
    pred = np.asarray(pred_tracks256, dtype=np.float64)
    vis = np.asarray(gt_visible, dtype=bool)
    sq = np.sum(np.square(pred - gt), axis=-1)  # [N, T]
    limits = np.square(np.asarray(thresholds, dtype=np.float64))[:, None, None]
    failed = ((sq[None] > limits) & vis[None]).sum(axis=1)
    return FailureCurve(tuple(thresholds), vis.sum(axis=0).astype(np.int64), failed)


def plot_failure_curves(curves: Mapping[str, FailureCurve], out: Path) -> None:
    """One panel per threshold, one line per tracker; PNG or SVG by the file suffix."""
    # Figure + the Agg canvas directly: no pyplot global state and no GUI backend is touched.
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fmt = out.suffix.lower().lstrip(".") or "png"
    if fmt not in {"png", "svg"}:
        raise ValueError(f"plot format must be .png or .svg, got {out.name!r}")
    thresholds = next(iter(curves.values())).thresholds if curves else CURVE_THRESHOLDS
    fig = Figure(figsize=(4.0 * len(thresholds), 3.4), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(thresholds), sharey=True, squeeze=False)[0]
    for k, (ax, th) in enumerate(zip(axes, thresholds, strict=True)):
        for name, curve in curves.items():
            share = curve.share_percent()
            ax.plot(np.arange(share.shape[1]), share[k], label=name, linewidth=1.2)
        ax.set_title(f"> {th} px (256×256)")
        ax.set_xlabel("frame index")
        ax.set_ylim(0, 100)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("track failure rate (%)")
    if curves:
        axes[0].legend(loc="upper left", fontsize="small")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format=fmt, dpi=150)
