"""An independent re-derivation of what the generator should have rendered.

It shares no code with the renderer: poses are inverted with np.linalg.solve, the depth order is
applied by scanning the scene's objects, and the stamp rectangle is taken from the layout.
"""

from __future__ import annotations

import numpy as np

from tracklabel.synth import Scene
from tracklabel.synth.render import Layer


def pixel_of(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(row, col) of the pixel containing each (x, y): floor(y), floor(x)."""
    p = points.astype(np.float64)
    return np.floor(p[..., 1]).astype(np.int64), np.floor(p[..., 0]).astype(np.int64)


def in_frame(points: np.ndarray, width: int, height: int) -> np.ndarray:
    x, y = points[..., 0].astype(np.float64), points[..., 1].astype(np.float64)
    return (x >= 0) & (x < width) & (y >= 0) & (y < height)


def to_texture(layer: Layer, frames: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Texture coordinates (x, y) of image points xy [K, 2] at frames [K]."""
    pose = layer.poses[frames]
    rhs = (xy.astype(np.float64) - pose[:, :, 2])[..., None]
    return np.linalg.solve(pose[:, :, :2], rhs)[..., 0]


def covers(layer: Layer, frames: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Whether the layer's silhouette covers each image point, and the texel (row, col) there."""
    uv = to_texture(layer, frames, xy)
    texel = np.floor(uv[:, ::-1]).astype(np.int64)
    th, tw = layer.alpha.shape
    inside = (texel[:, 0] >= 0) & (texel[:, 0] < th) & (texel[:, 1] >= 0) & (texel[:, 1] < tw)
    safe = np.clip(texel, 0, [th - 1, tw - 1])
    return inside & layer.alpha[safe[:, 0], safe[:, 1]], texel


def front_object(scene: Scene, frames: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Id of the nearest object covering each image point (0 if none), by the depth order."""
    front = np.zeros(len(xy), np.int64)
    for layer in scene.objects:  # farthest first, so nearer objects overwrite
        hit, _ = covers(layer, frames, xy)
        front[hit] = layer.object_id
    return front


def under_stamp(scene: Scene, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    rect = scene.stamp_rect
    if rect is None:
        return np.zeros(rows.shape, bool)
    x0, y0, x1, y1 = rect
    return (cols >= x0) & (cols < x1) & (rows >= y0) & (rows < y1)
