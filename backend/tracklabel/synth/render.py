"""Nearest-texel rendering of textured layers, composited back to front.

Each image pixel centre (j + 0.5, i + 0.5) is mapped into texture space by the inverse pose and
floored to a texel, in float64 numpy rather than cv2.warpAffine: OpenCV's fixed-point coordinates
would round differently from the forward map the ground truth uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tracklabel.synth.stamp import stamp_frame_index, stamp_layout
from tracklabel.synth.textures import Alpha, Texture

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class Layer:
    object_id: int
    """0 for the background."""
    texture: Texture
    alpha: Alpha
    poses: FloatArray
    """[T, 2, 3] texture -> image affine maps (see motion.py)."""


@dataclass(frozen=True)
class Scene:
    width: int
    height: int
    num_frames: int
    background: Layer
    objects: tuple[Layer, ...]
    """In depth order, farthest first: later objects are drawn over earlier ones."""
    stamp: bool

    @property
    def stamp_rect(self) -> tuple[int, int, int, int] | None:
        return stamp_layout(self.width, self.height).rect if self.stamp else None

    def layer(self, object_id: int) -> Layer:
        if object_id == 0:
            return self.background
        return next(layer for layer in self.objects if layer.object_id == object_id)


@dataclass(frozen=True)
class RenderedFrame:
    rgb: NDArray[np.uint8]
    mask: NDArray[np.uint8]
    """Front-most object id per pixel; 0 for background and under the stamp."""
    texel: NDArray[np.int32]
    """[H, W, 2] (row, col) of the texel shown, in the texture of layer ``mask`` (-1: stamp)."""


def inverse_pose(pose: FloatArray) -> FloatArray:
    """Invert 2 x 3 affine maps (any leading shape)."""
    a, b, c, d = pose[..., 0, 0], pose[..., 0, 1], pose[..., 1, 0], pose[..., 1, 1]
    det = a * d - b * c
    linear = np.stack([np.stack([d, -b], -1), np.stack([-c, a], -1)], -2) / det[..., None, None]
    offset = -(linear @ pose[..., :, 2:])
    return np.concatenate([linear, offset], axis=-1)


def apply_pose(pose: FloatArray, points: FloatArray) -> FloatArray:
    """Map [..., 2] points (x, y) by a 2 x 3 affine map."""
    return points @ pose[:, :2].T + pose[:, 2]


def texel_grid(inverse: FloatArray, cols: range, rows: range) -> tuple[IntArray, IntArray]:
    """Texel (row, col) indices for the pixel centres of a block; broadcastable arrays.

    An axis-aligned map is evaluated separably; with zero off-diagonal terms the sums are bitwise
    the same as the general case, so both paths pick the same texels.
    """
    xs = np.arange(cols.start, cols.stop, dtype=np.float64) + 0.5
    ys = np.arange(rows.start, rows.stop, dtype=np.float64) + 0.5
    if inverse[0, 1] == 0.0 and inverse[1, 0] == 0.0:
        u = (inverse[0, 0] * xs + inverse[0, 2])[None, :]
        v = (inverse[1, 1] * ys + inverse[1, 2])[:, None]
    else:
        u = (inverse[0, 0] * xs)[None, :] + (inverse[0, 1] * ys)[:, None] + inverse[0, 2]
        v = (inverse[1, 0] * xs)[None, :] + (inverse[1, 1] * ys)[:, None] + inverse[1, 2]
    return np.floor(v).astype(np.int64), np.floor(u).astype(np.int64)


def layer_bounds(layer: Layer, t: int, width: int, height: int) -> tuple[range, range]:
    """Pixel columns and rows that the layer's texture rectangle can touch at frame t."""
    th, tw = layer.alpha.shape
    corners = np.array([[0.0, 0.0], [tw, 0.0], [0.0, th], [tw, th]])
    image = apply_pose(layer.poses[t], corners)
    lo = np.floor(image.min(axis=0)).astype(int)
    hi = np.floor(image.max(axis=0)).astype(int) + 1
    cols = range(max(0, lo[0]), min(width, hi[0]))
    rows = range(max(0, lo[1]), min(height, hi[1]))
    return cols, rows


def coverage(
    layer: Layer, t: int, cols: range, rows: range
) -> tuple[NDArray[np.bool_], IntArray, IntArray]:
    """Which pixels of the block the layer covers, and the texel (row, col) each one samples."""
    tr, tc = texel_grid(inverse_pose(layer.poses[t]), cols, rows)
    th, tw = layer.alpha.shape
    inside = (tr >= 0) & (tr < th) & (tc >= 0) & (tc < tw)
    tr, tc = np.broadcast_arrays(np.clip(tr, 0, th - 1), np.clip(tc, 0, tw - 1))
    return inside & layer.alpha[tr, tc], tr, tc


def render_frame(scene: Scene, t: int) -> RenderedFrame:
    h, w = scene.height, scene.width
    bg = scene.background
    tr, tc = texel_grid(inverse_pose(bg.poses[t]), range(w), range(h))
    if tr.shape[1] != 1 or tc.shape[0] != 1:
        raise ValueError("the background pose must be axis-aligned (scale and translation only)")
    bh, bw = bg.alpha.shape
    if tr.min() < 0 or tc.min() < 0 or tr.max() >= bh or tc.max() >= bw:
        raise RuntimeError(f"background texture does not cover frame {t}")
    # The background map is axis-aligned (texel_grid returns a column and a row of indices):
    # two takes are several times faster than one 2-D fancy index.
    rgb = bg.texture.take(tr[:, 0], axis=0).take(tc[0], axis=1)
    mask = np.zeros((h, w), np.uint8)
    texel = np.empty((h, w, 2), np.int32)
    texel[..., 0], texel[..., 1] = tr, tc
    for layer in scene.objects:
        cols, rows = layer_bounds(layer, t, w, h)
        if not cols or not rows:
            continue
        cover, lr, lc = coverage(layer, t, cols, rows)
        block = (slice(rows.start, rows.stop), slice(cols.start, cols.stop))
        rgb[block][cover] = layer.texture[lr[cover], lc[cover]]
        mask[block][cover] = layer.object_id
        texel[block][cover] = np.stack([lr[cover], lc[cover]], axis=-1)
    if scene.stamp:
        rgb = stamp_frame_index(rgb, t)
        x0, y0, x1, y1 = stamp_layout(w, h).rect
        mask[y0:y1, x0:x1] = 0
        texel[y0:y1, x0:x1] = -1
    return RenderedFrame(rgb=rgb, mask=mask, texel=texel)
