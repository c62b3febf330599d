"""Point tracks and occlusion from a scene's geometry and its rendered depth (pure numpy).

A point's track is its world position (scene.py, exact at every frame) projected through the
frame's camera (geometry.py). It is occluded at a frame when it is outside the frame, when its
face turns away from the camera or is seen almost edge-on (within acos(MIN_FACING_COS) of it: a
cube hides its own far side, and a sliver of a face cannot be clicked), or when the rendered
depth at its pixel is nearer than the point by more than a tolerance. The depth comes from a
pass whose samples all fall within DEPTH_FILTER_WIDTH_PX / 2 of the pixel's centre (blender.py),
up to SAMPLE_REACH_PX from the point itself, so the tolerance is what the point's own surface
can change by over that reach: the depth slope of the point's plane (per pixel) times
SAMPLE_REACH_PX, plus a little for float rounding. A cube is convex, so its own surface is never
nearer than that plane: only another object (or the cube's near side, for a point on its far
side) can be. Tracks never visible in any frame are dropped; each track's query is its first
visible frame (TAP-Vid's "first" mode), written (t, y, x) as Kubric does.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tracklabel.render.geometry import FloatArray
from tracklabel.render.scene import Scene, SurfacePoints

# The pixel filter width of the depth pass (blender.py): its one sample per pixel lies within
# DEPTH_FILTER_WIDTH_PX / 2 of the pixel's centre, and a point within 0.5 px of it, per axis.
DEPTH_FILTER_WIDTH_PX = 0.01
SAMPLE_REACH_PX = math.sqrt(2.0) * (0.5 + DEPTH_FILTER_WIDTH_PX / 2.0)
# Faces seen more than acos(0.1) = 84 degrees from their normal count as hidden.
MIN_FACING_COS = 0.1
DEPTH_TOLERANCE_M = 0.01
DEPTH_TOLERANCE_REL = 1e-3


@dataclass(frozen=True)
class Rendered:
    """What the renderer gives back for every frame."""

    rgb: NDArray[np.uint8]  # [T, H, W, 3] sRGB, antialiased
    depth: NDArray[np.float32]  # [T, H, W] planar depth (m) at the pixel centre; the sky is far
    object_index: NDArray[np.uint8]  # [T, H, W] cube id at the pixel centre, 0: floor and sky


@dataclass(frozen=True)
class Tracks:
    xy: FloatArray  # [N, T, 2] raster (x, y), where the point is whether or not it is seen
    depth: FloatArray  # [N, T] the point's planar depth
    visible: NDArray[np.bool_]  # [N, T]


def project_points(
    scene: Scene, points: SurfacePoints
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], FloatArray]:
    """Per frame: positions [N, T, 2], depths [N, T], turned to the camera (by more than
    MIN_FACING_COS) [N, T], and the depth tolerance [N, T] of each point."""
    n, t = len(points.object_ids), scene.num_frames
    xy = np.empty((n, t, 2))
    depth = np.empty((n, t))
    facing = np.empty((n, t), bool)
    tolerance = np.empty((n, t))
    for k in range(t):
        cam = scene.camera(k)
        pos, nrm = scene.world_points(points, k)
        xy[:, k], depth[:, k] = cam.project(pos)
        to_camera = cam.position - pos
        cos = np.sum(nrm * to_camera, axis=1) / np.linalg.norm(to_camera, axis=1)
        facing[:, k] = cos > MIN_FACING_COS
        with np.errstate(invalid="ignore"):
            slope = cam.depth_slope(pos, nrm)
        tolerance[:, k] = (
            DEPTH_TOLERANCE_M + DEPTH_TOLERANCE_REL * depth[:, k] + SAMPLE_REACH_PX * slope
        )
    return xy, depth, facing, tolerance


def track_points(
    scene: Scene, points: SurfacePoints, depth_map: NDArray[np.floating[Any]]
) -> Tracks:
    """Every point's track and visibility against the rendered depth ``depth_map`` [T, H, W]."""
    if depth_map.shape != (scene.num_frames, scene.height, scene.width):
        raise ValueError(
            f"depth must be [{scene.num_frames}, {scene.height}, {scene.width}], "
            f"got {depth_map.shape}"
        )
    xy, depth, facing, tolerance = project_points(scene, points)
    with np.errstate(invalid="ignore"):
        inside = (
            (depth > 0)
            & (xy[..., 0] >= 0)
            & (xy[..., 0] < scene.width)
            & (xy[..., 1] >= 0)
            & (xy[..., 1] < scene.height)
        )
    col = np.clip(np.floor(np.nan_to_num(xy[..., 0])), 0, scene.width - 1).astype(np.int64)
    row = np.clip(np.floor(np.nan_to_num(xy[..., 1])), 0, scene.height - 1).astype(np.int64)
    frames = np.broadcast_to(np.arange(scene.num_frames), row.shape)
    rendered = depth_map[frames, row, col].astype(np.float64)
    unblocked = ~(rendered < depth - tolerance)
    return Tracks(xy, depth, inside & facing & unblocked)


def kubric_arrays(
    scene: Scene, points: SurfacePoints, rendered: Rendered
) -> dict[str, NDArray[Any]]:
    """The TAP-Vid-Kubric / MOVi dict (FORMATS.md "Kubric point tracks") of a rendered scene:
    video, target_points (x, y), occluded, query_points (t, y, x), point_object_ids and
    segmentations; tracks never seen are left out."""
    tracks = track_points(scene, points, rendered.depth)
    seen = tracks.visible.any(axis=1)
    visible = tracks.visible[seen]
    target = tracks.xy[seen].astype(np.float32)
    first = np.argmax(visible, axis=1)
    at_query = target[np.arange(len(first)), first]
    query = np.stack([first.astype(np.float32), at_query[:, 1], at_query[:, 0]], axis=1)
    # Where a point is behind the camera it has no position: Kubric's arrays hold numbers.
    target = np.where(np.isfinite(target), target, np.float32(-1.0))
    return {
        "video": rendered.rgb,
        "target_points": target,
        "occluded": ~visible,
        "query_points": query.astype(np.float32),
        "point_object_ids": points.object_ids[seen].astype(np.int32),
        "segmentations": rendered.object_index,
    }
