"""Assemble a scene, render it and derive the ground-truth tracks from the rendering itself.

Tracks are texel centres mapped forward by their layer's pose. A point is occluded at frame t when
it is outside the frame, when the mask at its pixel (row floor(y), column floor(x), using the stored
float32 position) is not its own object (not 0, for a background point), or when that pixel is under
the frame-index stamp: the stamp is an overlay nearer than every object, so it hides points, and the
masks read 0 there. Every point is visible in at least one frame; its query is its first visible
frame (like TAP-Vid's "first" query mode).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from tracklabel.synth import motion
from tracklabel.synth.render import Layer, Scene, apply_pose, inverse_pose, render_frame
from tracklabel.synth.textures import (
    Alpha,
    background_texture,
    interior,
    object_alpha,
    object_texture,
)

GENERATOR_VERSION = "tracklabel-synth/1"
MAX_FRAMES = 500
MIN_SIDE, MAX_SIDE = 64, 4096
MAX_OBJECTS = 20
MAX_POINTS = 2000
# Candidates drawn per requested point, so that points hidden in every frame can be dropped.
CANDIDATE_FACTOR = 8
_BACKGROUND_STREAM, _SCENE_STREAM, _POINT_STREAM = 0, 1, 2


@dataclass(frozen=True)
class SynthVideo:
    frames: NDArray[np.uint8]
    """[T, H, W, 3] RGB."""
    masks: NDArray[np.uint8]
    """[T, H, W] front-most object id, 0 = background (and under the stamp)."""
    target_points: NDArray[np.float32]
    """[N, T, 2] (x, y) pixels, raster convention; also where the point is while occluded."""
    occluded: NDArray[np.bool_]
    """[N, T]."""
    query_points: NDArray[np.float32]
    """[N, 3] (t, y, x), Kubric order: the first visible frame and the position there."""
    point_object_ids: NDArray[np.int32]
    """[N], 0 for background points; objects in id order first, background last."""
    point_texels: NDArray[np.int32]
    """[N, 2] (row, col) of the point's texel in its layer's texture."""
    scene: Scene
    seed: int
    fps: float

    @property
    def num_frames(self) -> int:
        return self.scene.num_frames

    @property
    def width(self) -> int:
        return self.scene.width

    @property
    def height(self) -> int:
        return self.scene.height

    @property
    def num_objects(self) -> int:
        return len(self.scene.objects)

    @property
    def stamp_rect(self) -> tuple[int, int, int, int] | None:
        return self.scene.stamp_rect

    @property
    def poses(self) -> NDArray[np.float64]:
        """[num_objects, T, 2, 3] texture -> image maps, object id order."""
        layers = sorted(self.scene.objects, key=lambda layer: layer.object_id)
        if not layers:
            return np.zeros((0, self.num_frames, 2, 3))
        return np.stack([layer.poses for layer in layers])


def _check_int(name: str, value: object, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if not lo <= int(value) <= hi:
        raise ValueError(f"{name} must be in {lo}..{hi}, got {value}")
    return int(value)


def _rng(seed: int, stream: int, index: int = 0) -> np.random.Generator:
    # One stream per part: the background does not depend on the number of objects, nor an
    # object's texture on the other objects.
    return np.random.default_rng([seed, stream, index])


def _build_scene(
    seed: int, num_frames: int, width: int, height: int, count: int, stamp: bool
) -> Scene:
    rng = _rng(seed, _BACKGROUND_STREAM)
    pan = motion.background_pan(rng, num_frames, width, height)
    bg_tex = background_texture(rng, pan.tex_height, pan.tex_width)
    background = Layer(0, bg_tex, np.ones(bg_tex.shape[:2], bool), pan.poses())

    scene_rng = _rng(seed, _SCENE_STREAM)
    obj_rngs = [_rng(seed, _SCENE_STREAM, i + 1) for i in range(count)]
    # Texture side in texels: objects span 24-36% of the short side at a typical scale.
    short = min(width, height)
    sizes = [max(12, round(r.uniform(0.24, 0.36) * short / motion.TYPICAL_SCALE)) for r in obj_rngs]
    centre = np.array([width / 2.0, height / 2.0])
    layers = []
    for i, (r, size) in enumerate(zip(obj_rngs, sizes, strict=True)):
        # Meeting points this close together make every pair of objects overlap at mid-video.
        angle, dist = r.uniform(0, 2 * np.pi), r.uniform(0, 0.15 * min(sizes))
        meet = centre + dist * np.array([np.cos(angle), np.sin(angle)])
        if i == 0:
            track = motion.leaver_motion(r, num_frames, width, height, size, meet)
        else:
            track = motion.wanderer_motion(r, num_frames, width, height, meet)
        kind = int(r.integers(0, 6))
        texture = object_texture(r, size, size, kind)
        alpha = object_alpha(r, size, kind)
        layers.append(Layer(i + 1, texture, alpha, motion.object_poses(track, size)))
    order = scene_rng.permutation(count)
    objects = tuple(layers[k] for k in order)
    return Scene(width, height, num_frames, background, objects, stamp)


def _visibility(
    points: NDArray[np.float32], object_id: int, masks: NDArray[np.uint8], scene: Scene
) -> NDArray[np.bool_]:
    """[C, T] visibility of [C, T, 2] float32 tracks, read from the rendered masks."""
    x, y = points[..., 0].astype(np.float64), points[..., 1].astype(np.float64)
    inside = (x >= 0) & (x < scene.width) & (y >= 0) & (y < scene.height)
    col = np.clip(np.floor(x), 0, scene.width - 1).astype(np.int64)
    row = np.clip(np.floor(y), 0, scene.height - 1).astype(np.int64)
    frame = np.broadcast_to(np.arange(scene.num_frames), x.shape)
    visible: NDArray[np.bool_] = inside & (masks[frame, row, col] == object_id)
    rect = scene.stamp_rect
    if rect is not None:
        x0, y0, x1, y1 = rect
        visible &= ~((col >= x0) & (col < x1) & (row >= y0) & (row < y1))
    return visible


def _tracks(layer: Layer, texels: NDArray[np.int64]) -> NDArray[np.float32]:
    """[C, T, 2] image positions of texel centres (texels as (row, col))."""
    uv = texels[:, ::-1].astype(np.float64) + 0.5
    per_frame = [apply_pose(pose, uv) for pose in layer.poses]
    return np.stack(per_frame, axis=1).astype(np.float32)


def _object_candidates(rng: np.random.Generator, alpha: Alpha, count: int) -> NDArray[np.int64]:
    """Texels in random order, those away from the silhouette's edge first (easier to annotate)."""
    core = interior(alpha, 2)
    groups = [np.argwhere(core), np.argwhere(alpha & ~core)]
    shuffled = [group[rng.permutation(len(group))] for group in groups]
    return np.concatenate(shuffled)[:count].astype(np.int64)


def _background_candidates(rng: np.random.Generator, scene: Scene, count: int) -> NDArray[np.int64]:
    """Texels under random pixels of random frames, so candidates are in view somewhere."""
    t = rng.integers(0, scene.num_frames, count)
    pix = np.stack([rng.integers(0, scene.width, count), rng.integers(0, scene.height, count)], 1)
    inv = inverse_pose(scene.background.poses[t])
    uv = np.einsum("nij,nj->ni", inv[:, :, :2], pix + 0.5) + inv[:, :, 2]
    texels = np.floor(uv[:, ::-1]).astype(np.int64)
    _, first = np.unique(texels, axis=0, return_index=True)
    unique: NDArray[np.int64] = texels[np.sort(first)]
    return unique


@dataclass(frozen=True)
class _Points:
    object_id: int
    texels: NDArray[np.int64]
    tracks: NDArray[np.float32]
    occluded: NDArray[np.bool_]


def _pick_points(
    layer: Layer, candidates: NDArray[np.int64], wanted: int, masks: NDArray[np.uint8], scene: Scene
) -> _Points:
    """The first ``wanted`` candidates that are visible in at least one frame."""
    tracks = _tracks(layer, candidates)
    visible = _visibility(tracks, layer.object_id, masks, scene)
    keep = np.flatnonzero(visible.any(axis=1))[:wanted]
    return _Points(layer.object_id, candidates[keep], tracks[keep], ~visible[keep])


def generate(
    seed: int,
    num_frames: int,
    width: int,
    height: int,
    *,
    num_objects: int = 3,
    points_per_object: int = 32,
    background_points: int = 16,
    stamp: bool = False,
    fps: float = 12.0,
) -> SynthVideo:
    """A deterministic synthetic video with exact ground truth (see the package docstring).

    Up to ``points_per_object`` points per object (fewer only if an object is hidden nearly all
    the time) and up to ``background_points`` background points.
    """
    seed = _check_int("seed", seed, 0, 2**63 - 1)
    num_frames = _check_int("num_frames", num_frames, 1, MAX_FRAMES)
    width = _check_int("width", width, MIN_SIDE, MAX_SIDE)
    height = _check_int("height", height, MIN_SIDE, MAX_SIDE)
    num_objects = _check_int("num_objects", num_objects, 0, MAX_OBJECTS)
    points_per_object = _check_int("points_per_object", points_per_object, 0, MAX_POINTS)
    background_points = _check_int("background_points", background_points, 0, MAX_POINTS)
    if num_objects * points_per_object + background_points == 0:
        raise ValueError(
            "no points requested: set points_per_object (with objects) or background_points"
        )
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not math.isfinite(fps):
        raise ValueError(f"fps must be a finite number, got {fps!r}")
    if not 0 < fps <= 240:
        raise ValueError(f"fps must be in (0, 240], got {fps}")

    scene = _build_scene(seed, num_frames, width, height, num_objects, stamp)
    frames = np.empty((num_frames, height, width, 3), np.uint8)
    masks = np.empty((num_frames, height, width), np.uint8)
    for t in range(num_frames):
        rendered = render_frame(scene, t)
        frames[t], masks[t] = rendered.rgb, rendered.mask

    rng = _rng(seed, _POINT_STREAM)
    groups = []
    for layer in sorted(scene.objects, key=lambda layer: layer.object_id):
        candidates = _object_candidates(rng, layer.alpha, CANDIDATE_FACTOR * points_per_object)
        groups.append(_pick_points(layer, candidates, points_per_object, masks, scene))
    candidates = _background_candidates(rng, scene, CANDIDATE_FACTOR * background_points)
    groups.append(_pick_points(scene.background, candidates, background_points, masks, scene))

    target = np.concatenate([g.tracks for g in groups]).reshape(-1, num_frames, 2)
    occluded = np.concatenate([g.occluded for g in groups]).reshape(-1, num_frames)
    first = np.argmax(~occluded, axis=1)
    at_query = target[np.arange(len(first)), first]
    query = np.stack([first.astype(np.float32), at_query[:, 1], at_query[:, 0]], axis=1)
    return SynthVideo(
        frames=frames,
        masks=masks,
        target_points=target,
        occluded=occluded,
        query_points=query.astype(np.float32).reshape(-1, 3),
        point_object_ids=np.concatenate(
            [np.full(len(g.texels), g.object_id, np.int32) for g in groups]
        ),
        point_texels=np.concatenate([g.texels for g in groups]).astype(np.int32).reshape(-1, 2),
        scene=scene,
        seed=seed,
        fps=float(fps),
    )
