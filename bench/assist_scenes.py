"""A real-looking video with exact ground truth, for the assist benchmark.

Photographs (OpenCV's sample images: a building behind, fruit, a baboon and a butterfly in
front) instead of procedural textures: real image statistics, soft (feathered) object edges,
smooth camera motion (pan, zoom, a little roll), objects that turn, scale, cross and hide each
other, a global brightness flicker, sensor noise, and the JPEG compression of ingest applied
by the benchmark. Layers are drawn with bilinear warps; a point is a position in its layer's
image mapped by the same affine transform, so the ground truth is exact (no tracker involved).
Visibility: inside the frame, and no nearer layer's alpha above 0.5 at the point.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

DATA = Path("/usr/share/doc/opencv-doc/examples/data")
BACKGROUND = "building.jpg"
OBJECTS = ("fruits.jpg", "baboon.jpg", "butterfly.jpg")


def available() -> bool:
    return all((DATA / name).is_file() for name in (BACKGROUND, *OBJECTS))


@dataclass(frozen=True)
class Scene:
    frames: NDArray[np.uint8]  # [T, H, W, 3] RGB
    tracks: NDArray[np.float64]  # [N, T, 2] raster-convention pixels
    occluded: NDArray[np.bool_]  # [N, T]
    layer: NDArray[np.int64]  # [N] 0 = background, k = object k


def _read(name: str) -> NDArray[np.uint8]:
    bgr = cv2.imread(str(DATA / name), cv2.IMREAD_COLOR)
    if bgr is None:
        raise FileNotFoundError(DATA / name)
    return np.asarray(bgr[..., ::-1], np.uint8)


def _smooth(rng: np.random.Generator, t: NDArray[np.float64], amp: float) -> NDArray[np.float64]:
    """A sum of two random sinusoids over normalised time t in [0, 1]."""
    out = np.zeros_like(t)
    for _ in range(2):
        out += (
            amp
            * rng.uniform(0.3, 0.7)
            * np.sin(2 * np.pi * rng.uniform(0.3, 1.2) * t + rng.uniform(0, 7))
        )
    return out


def _affine(
    scale: float, angle: float, centre: NDArray[np.float64], pivot: NDArray[np.float64]
) -> NDArray[np.float64]:
    """2 x 3 map: rotate and scale about the texture's ``pivot``, then put it at ``centre``."""
    c, s = np.cos(angle) * scale, np.sin(angle) * scale
    linear = np.array([[c, -s], [s, c]])
    return np.hstack([linear, (centre - linear @ pivot)[:, None]])


def _feathered_ellipse(h: int, w: int) -> NDArray[np.float32]:
    alpha = np.zeros((h, w), np.float32)
    cv2.ellipse(alpha, (w // 2, h // 2), (int(w * 0.46), int(h * 0.46)), 0, 0, 360, 1.0, -1)
    return np.asarray(cv2.GaussianBlur(alpha, (0, 0), 1.5), np.float32)


def _points(
    rng: np.random.Generator, tex: NDArray[np.uint8], alpha: NDArray[np.float32], count: int
) -> NDArray[np.float64]:
    """Points inside the layer, half on strong gradients (like ITTO's gradient queries), half
    uniform; OpenCV coordinates of the layer's image."""
    gray = cv2.cvtColor(tex, cv2.COLOR_RGB2GRAY).astype(np.float32)
    mag = np.hypot(cv2.Sobel(gray, cv2.CV_32F, 1, 0), cv2.Sobel(gray, cv2.CV_32F, 0, 1))
    inner = cv2.erode((alpha > 0.99).astype(np.uint8), np.ones((15, 15), np.uint8)) > 0
    ys, xs = np.nonzero(inner)
    strong = mag[ys, xs] > np.percentile(mag[ys, xs], 80)
    picks = [
        rng.choice(np.flatnonzero(strong), count // 2, replace=False),
        rng.choice(len(xs), count - count // 2, replace=False),
    ]
    idx = np.concatenate(picks)
    return np.stack([xs[idx], ys[idx]], axis=1).astype(np.float64) + rng.uniform(
        -0.5, 0.5, (len(idx), 2)
    )


def render(
    seed: int, num_frames: int = 96, width: int = 640, height: int = 480, points: int = 24
) -> Scene:
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, num_frames)
    bg = _read(BACKGROUND)
    bg_scale = 1.35 * max(width / bg.shape[1], height / bg.shape[0])
    pivot = np.array([bg.shape[1] / 2, bg.shape[0] / 2])
    centre = np.array([width / 2, height / 2])
    pan = np.stack([_smooth(rng, t, 0.08 * width), _smooth(rng, t, 0.06 * height)], axis=1)
    zoom = bg_scale * (1 + _smooth(rng, t, 0.05))
    roll = _smooth(rng, t, 0.03)
    bg_poses = [_affine(zoom[k], roll[k], centre + pan[k], pivot) for k in range(num_frames)]
    layers: list[tuple[NDArray[np.uint8], NDArray[np.float32], list[NDArray[np.float64]]]] = [
        (bg, np.ones(bg.shape[:2], np.float32), bg_poses)
    ]
    for name in OBJECTS:
        img = _read(name)
        side = int(0.34 * min(width, height) * rng.uniform(0.9, 1.2))
        tex = np.asarray(cv2.resize(img, (side, side), interpolation=cv2.INTER_AREA), np.uint8)
        alpha = _feathered_ellipse(side, side)
        start = np.array([rng.uniform(0.2, 0.8) * width, rng.uniform(0.25, 0.75) * height])
        path = np.stack([_smooth(rng, t, 0.3 * width), _smooth(rng, t, 0.25 * height)], axis=1)
        path += (centre - start) * np.sin(np.pi * t)[:, None] * 0.6  # objects meet mid-video
        angle = (
            rng.uniform(0, 2 * np.pi) + rng.choice([-1, 1]) * rng.uniform(0.25, 0.75) * np.pi * t
        )
        scale = 1 + _smooth(rng, t, 0.15)
        mid = np.array([side / 2, side / 2])
        poses = [_affine(scale[k], angle[k], start + path[k], mid) for k in range(num_frames)]
        layers.append((tex, alpha, poses))

    # Every layer's points first, so that visibility is read while each frame is drawn.
    tracks, which = [], []
    for j, (tex, alpha, poses) in enumerate(layers):
        pts = _points(rng, tex, alpha, points if j else points // 2 * 3)
        tracks.append(np.stack([pts @ p[:, :2].T + p[:, 2] for p in poses], axis=1))
        which.append(np.full(len(pts), j))
    xy = np.concatenate(tracks)  # OpenCV pixel centres
    layer = np.concatenate(which)
    x, y = xy[..., 0], xy[..., 1]
    hidden = (x < 0) | (x > width - 1) | (y < 0) | (y > height - 1)
    col = np.clip(np.rint(x), 0, width - 1).astype(np.int64)
    row = np.clip(np.rint(y), 0, height - 1).astype(np.int64)

    frames = np.empty((num_frames, height, width, 3), np.uint8)
    gain = 1 + 0.04 * np.sin(2 * np.pi * 3 * t + rng.uniform(0, 7))
    for k in range(num_frames):
        acc = np.zeros((height, width, 3), np.float32)
        for j, (tex, alpha, poses) in enumerate(layers):
            size = (width, height)
            warped = cv2.warpAffine(
                tex, poses[k], size, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT
            )
            a = cv2.warpAffine(alpha, poses[k], size, flags=cv2.INTER_LINEAR, borderValue=0.0)
            acc = acc * (1 - a[..., None]) + warped.astype(np.float32) * a[..., None]
            behind = layer < j
            hidden[behind, k] |= a[row[behind, k], col[behind, k]] > 0.5
        acc = acc * gain[k] + rng.normal(0, 2.0, acc.shape)
        frames[k] = np.clip(np.rint(acc), 0, 255).astype(np.uint8)
    keep = (~hidden).sum(axis=1) >= 2
    return Scene(frames, xy[keep] + 0.5, hidden[keep], layer[keep])
