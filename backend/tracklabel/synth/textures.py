"""Procedural textures and shapes, defined per texel.

Every texture mixes three scales: a smooth colour field (so objects look like surfaces, not noise),
a structured pattern (stripes, checks or rings; humans can follow it) and per-texel luminance noise
(neighbouring texels differ, so a rendered point's colour identifies its texel and the Sobel
magnitude is high almost everywhere, like the gradient points ITTO samples).
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

Texture = NDArray[np.uint8]
Alpha = NDArray[np.bool_]


def _smooth_field(rng: np.random.Generator, h: int, w: int, cells: int) -> NDArray[np.float32]:
    """Zero-mean, roughly unit-variance noise that varies over about ``cells`` texels."""
    gh, gw = max(2, h // cells), max(2, w // cells)
    coarse = rng.normal(0.0, 1.0, (gh, gw, 3)).astype(np.float32)
    return np.asarray(cv2.resize(coarse, (w, h), interpolation=cv2.INTER_CUBIC), np.float32)


def _hsv_to_rgb(hue: float, sat: float, val: float) -> NDArray[np.float32]:
    hsv = np.array([[[hue, sat * 255.0, val * 255.0]]], np.uint8)
    return np.asarray(cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0], np.float32)


def _pattern(rng: np.random.Generator, h: int, w: int, kind: int) -> NDArray[np.float32]:
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    # Features grow with the texture, so large objects (1080p) keep a readable pattern.
    feature = max(1.0, min(h, w) / 40.0)
    if kind == 0:
        angle = rng.uniform(0.0, np.pi)
        period = rng.uniform(4.0, 7.0) * feature
        phase = (xx * np.cos(angle) + yy * np.sin(angle)) / period
        return np.asarray(np.sin(2.0 * np.pi * phase), np.float32)
    if kind == 1:
        cell = max(2, round(rng.uniform(2.0, 4.5) * feature))
        return np.asarray((xx // cell + yy // cell) % 2, np.float32) * 2.0 - 1.0
    cy, cx = rng.uniform(0.3, 0.7) * h, rng.uniform(0.3, 0.7) * w
    radius = np.hypot(xx - cx, yy - cy)
    return np.asarray(np.sin(2.0 * np.pi * radius / (rng.uniform(3.5, 6.0) * feature)), np.float32)


def object_texture(rng: np.random.Generator, h: int, w: int, kind: int) -> Texture:
    """A saturated, strongly patterned RGB texture of h x w texels; kind picks the pattern."""
    base = _hsv_to_rgb(rng.uniform(0.0, 180.0), rng.uniform(0.55, 0.9), rng.uniform(0.6, 0.85))
    rgb = base + 22.0 * _smooth_field(rng, h, w, 6)
    rgb += 38.0 * _pattern(rng, h, w, kind % 3)[..., None]
    rgb += rng.uniform(-24.0, 24.0, (h, w, 1)).astype(np.float32)
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def background_texture(rng: np.random.Generator, h: int, w: int) -> Texture:
    """A muted texture with a tile grid: visibly different from objects, still trackable."""
    base = _hsv_to_rgb(rng.uniform(0.0, 180.0), rng.uniform(0.15, 0.35), rng.uniform(0.45, 0.65))
    # Sized from the texture (which spans the frame), so a 1080p background is not busier.
    blob, grain = max(24, min(h, w) // 10), max(1, min(h, w) // 250)
    luma = _smooth_field(rng, h, w, blob)[..., :1] + 0.5 * _smooth_field(rng, h, w, 5)[..., :1]
    rgb = base + 30.0 * luma + 8.0 * _smooth_field(rng, h, w, blob)
    yy, xx = np.mgrid[0:h, 0:w]
    tile = int(rng.integers(6, 11)) * grain
    grout = (yy % tile == 0) | ((xx + (yy // tile) * (tile // 2)) % tile == 0)
    rgb -= 40.0 * grout[..., None]
    rgb += rng.uniform(-20.0, 20.0, (h, w, 1)).astype(np.float32)
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def object_alpha(rng: np.random.Generator, size: int, kind: int) -> Alpha:
    """The object's silhouette in its size x size texture: an ellipse (even kind) or a polygon."""
    canvas = np.zeros((size, size), np.uint8)
    half = size / 2.0
    if kind % 2 == 0:
        axes = (
            max(1, round(half * rng.uniform(0.7, 0.98))),
            max(1, round(half * rng.uniform(0.55, 0.9))),
        )
        angle = float(rng.uniform(0.0, 180.0))
        cv2.ellipse(canvas, (size // 2, size // 2), axes, angle, 0.0, 360.0, 1, thickness=-1)
    else:
        count = int(rng.integers(5, 9))
        # Jittered, evenly spread angles keep the polygon star-shaped around the texture centre.
        step = 2.0 * np.pi / count
        angles = rng.uniform(0.0, step) + step * (np.arange(count) + rng.uniform(-0.3, 0.3, count))
        radii = half * rng.uniform(0.6, 0.97, count)
        pts = np.stack([half + radii * np.cos(angles), half + radii * np.sin(angles)], axis=1)
        cv2.fillPoly(canvas, [np.rint(pts).astype(np.int32)], 1)
    if not canvas.any():
        canvas[size // 2, size // 2] = 1
    return canvas.astype(bool)


def interior(alpha: Alpha, margin: int) -> Alpha:
    """Texels at least margin texels inside the silhouette (all of it if that leaves nothing)."""
    kernel = np.ones((2 * margin + 1, 2 * margin + 1), np.uint8)
    eroded = np.asarray(
        cv2.erode(alpha.astype(np.uint8), kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0),
        bool,
    )
    return eroded if eroded.any() else alpha
