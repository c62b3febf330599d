"""Frame-by-frame comparison of two revisions of one track (review). Pure: numpy in, numbers
out.

Per frame: how far the point moved (pixels, only where both revisions call it visible) and
whether the visibility flipped. The summary counts frames moved by more than ``moved_px``
(half a pixel by default: float32 storage and a refiner's "no change" stay below it)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

MOVED_PX = 0.5


@dataclass(frozen=True)
class Comparison:
    # Per frame: distance in px where both are visible, else None.
    moved_px: list[float | None]
    # Per frame: 0 = same visibility, 1 = visible in a only ("hidden in b"), 2 = visible in b only.
    flips: list[int]
    frames_moved: int
    mean_moved_px: float | None
    max_moved_px: float | None
    flips_to_hidden: int
    flips_to_visible: int


def compare(
    a: NDArray[np.float32], b: NDArray[np.float32], moved_px: float = MOVED_PX
) -> Comparison:
    """Compare revisions ``a`` and ``b`` (both [T, 3]: x, y, visible)."""
    if a.shape != b.shape or a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"revisions of different shapes: {a.shape} and {b.shape}")
    va, vb = a[:, 2] > 0.5, b[:, 2] > 0.5
    both = va & vb
    dist = np.hypot(a[:, 0].astype(np.float64) - b[:, 0], a[:, 1].astype(np.float64) - b[:, 1])
    moved = [float(d) if ok else None for d, ok in zip(dist, both, strict=True)]
    flips = np.where(va == vb, 0, np.where(va, 1, 2))
    shown = dist[both]
    return Comparison(
        moved_px=moved,
        flips=[int(f) for f in flips],
        frames_moved=int((shown > moved_px).sum()),
        mean_moved_px=float(shown.mean()) if shown.size else None,
        max_moved_px=float(shown.max()) if shown.size else None,
        flips_to_hidden=int((flips == 1).sum()),
        flips_to_visible=int((flips == 2).sum()),
    )
