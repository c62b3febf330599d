"""Synthetic videos for sampler tests, and brute-force references that share no code with it."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Scene:
    """Ellipse objects drifting over a textured frame; ``frame(t)`` gives (rgb, mask)."""

    seed: int
    width: int
    height: int
    n_objects: int
    noise: int  # 0 leaves flat patches: many equal magnitudes, many pixels below τ

    @functools.lru_cache(maxsize=64)  # noqa: B019 - scenes are few and immutable
    def frame(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(self.seed)
        h, w = self.height, self.width
        blocks = rng.integers(0, 256, (max(1, h // 6), max(1, w // 6), 3), dtype=np.uint8)
        rgb = cv2.resize(blocks, (w, h), interpolation=cv2.INTER_NEAREST)
        mask = np.zeros((h, w), np.uint8)
        for oid in range(1, self.n_objects + 1):
            cx, cy = rng.uniform(0, w), rng.uniform(0, h)
            ax, ay = rng.uniform(2, w / 2), rng.uniform(2, h / 2)
            vx, vy = rng.uniform(-3, 3, 2)
            angle = rng.uniform(0, 180)
            colour = tuple(int(c) for c in rng.integers(0, 256, 3))
            centre = (round(cx + vx * t), round(cy + vy * t))
            axes = (round(ax), round(ay))
            cv2.ellipse(mask, centre, axes, angle, 0, 360, oid, -1)
            cv2.ellipse(rgb, centre, axes, angle, 0, 360, colour, -1)
        if self.noise:
            frame_rng = np.random.default_rng([self.seed, t])
            jitter = frame_rng.integers(-self.noise, self.noise + 1, rgb.shape)
            rgb = np.clip(rgb.astype(np.int64) + jitter, 0, 255).astype(np.uint8)
        return rgb, mask


def reference_magnitude(rgb: np.ndarray) -> np.ndarray:
    """3x3 Sobel magnitude by explicit convolution (border: reflect-101, OpenCV's default)."""
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float64)
    p = np.pad(gray, 1, mode="reflect")
    h, w = gray.shape

    def at(di: int, dj: int) -> np.ndarray:
        return p[1 + di : 1 + di + h, 1 + dj : 1 + dj + w]

    gx = (at(-1, 1) + 2 * at(0, 1) + at(1, 1)) - (at(-1, -1) + 2 * at(0, -1) + at(1, -1))
    gy = (at(1, -1) + 2 * at(1, 0) + at(1, 1)) - (at(-1, -1) + 2 * at(-1, 0) + at(-1, 1))
    return np.sqrt(gx * gx + gy * gy)


def reference_interior(obj: np.ndarray, margin: float) -> np.ndarray:
    """Pixels with no non-object pixel (or outside-the-frame pixel) closer than ``margin``:
    every offset with d < margin must land on the object. Exact, by definition."""
    r = int(np.ceil(margin))
    h, w = obj.shape
    padded = np.pad(obj, r + 1, constant_values=False)
    inside = obj.copy()
    for di in range(-r - 1, r + 2):
        for dj in range(-r - 1, r + 2):
            if di * di + dj * dj < margin * margin:
                inside &= padded[r + 1 + di : r + 1 + di + h, r + 1 + dj : r + 1 + dj + w]
    return inside
