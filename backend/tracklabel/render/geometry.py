"""Pinhole cameras and rigid poses in Blender's conventions, as plain numpy (no bpy).

World: metres, z up, the floor is z = 0. A camera looks along its local -z with local +y up
(Blender's camera object); its rotation here is world -> camera, rows (right, up, back). Images
follow FORMATS.md's raster convention: (0, 0) is the top-left corner of the top-left pixel, the
centre of pixel (i, j) is (j + 0.5, i + 0.5), and y grows downwards. The principal point is the
frame's centre and the focal length in pixels is lens / sensor width * image width (Blender's
sensor fit "HORIZONTAL", no lens shift), so a projection here lands where Cycles draws the point.
Depth is planar: the distance along the camera's viewing axis, what Cycles writes in its Depth
pass for a perspective camera.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
WORLD_UP = np.array([0.0, 0.0, 1.0])


def rotation_z(angle: float) -> FloatArray:
    """3 x 3 rotation by ``angle`` radians about the world's z axis (counter-clockwise seen from
    above)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def look_at(position: FloatArray, target: FloatArray) -> FloatArray:
    """World -> camera rotation (rows right, up, back) of a camera at ``position`` looking at
    ``target`` with the world's z axis up on screen."""
    forward = np.asarray(target, float) - np.asarray(position, float)
    norm = float(np.linalg.norm(forward))
    if norm == 0.0:
        raise ValueError("a camera cannot look at its own position")
    forward /= norm
    right = np.cross(forward, WORLD_UP)
    if float(np.linalg.norm(right)) < 1e-9:
        raise ValueError("a camera looking straight up or down has no horizon to keep level")
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    return np.stack([right, up, -forward])


@dataclass(frozen=True)
class Camera:
    """One frame's camera: where it is, how it is turned, and its pixels."""

    position: FloatArray  # [3]
    rotation: FloatArray  # [3, 3] world -> camera, rows right, up, back
    focal_px: float
    width: int
    height: int

    def to_camera(self, points: FloatArray) -> FloatArray:
        """[N, 3] world points in camera coordinates (x right, y up, -z forward)."""
        return (np.asarray(points, float) - self.position) @ self.rotation.T

    def project(self, points: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Raster (x, y) [N, 2] and planar depth [N] of world points; points at or behind the
        camera's plane get NaN positions (and their depth, which is not positive)."""
        pc = self.to_camera(points)
        depth = -pc[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            x = self.width / 2.0 + self.focal_px * pc[:, 0] / depth
            y = self.height / 2.0 - self.focal_px * pc[:, 1] / depth
        xy = np.stack([x, y], axis=1)
        xy[depth <= 0] = np.nan
        return xy, depth

    def ray(self, xy: FloatArray) -> FloatArray:
        """[N, 3] world directions through raster points, scaled to unit planar depth (a point
        at planar depth d along the ray is position + d * ray)."""
        xy = np.asarray(xy, float)
        local = np.stack(
            [
                (xy[:, 0] - self.width / 2.0) / self.focal_px,
                -(xy[:, 1] - self.height / 2.0) / self.focal_px,
                -np.ones(len(xy)),
            ],
            axis=1,
        )
        out: FloatArray = local @ self.rotation
        return out

    def depth_slope(self, points: FloatArray, normals: FloatArray) -> FloatArray:
        """[N] how fast planar depth changes per pixel across the image, on the plane through
        each point with its normal: |grad d| = d^2 * sqrt(1 - n_z^2) / (f * |n . (p - c)|),
        with n_z the normal's component along the viewing axis (infinite edge-on)."""
        offset = np.asarray(points, float) - self.position
        normals = np.asarray(normals, float)
        depth = offset @ -self.rotation[2]
        along_axis = normals @ self.rotation[2]
        facing = np.abs(np.sum(normals * offset, axis=1))
        with np.errstate(divide="ignore"):
            slope: FloatArray = (
                depth**2
                * np.sqrt(np.clip(1.0 - along_axis**2, 0.0, 1.0))
                / (self.focal_px * facing)
            )
        return slope

    def to_world_matrix(self) -> FloatArray:
        """4 x 4 camera -> world matrix, what Blender's ``matrix_world`` of the camera holds."""
        m = np.eye(4)
        m[:3, :3] = self.rotation.T
        m[:3, 3] = self.position
        return m


def rigid_matrix(rotation: FloatArray, centre: FloatArray, scale: FloatArray) -> FloatArray:
    """4 x 4 local -> world matrix of an object: scale, then rotate, then move to ``centre``."""
    m = np.eye(4)
    m[:3, :3] = np.asarray(rotation, float) * np.asarray(scale, float)[None, :]
    m[:3, 3] = centre
    return m


def linear_to_srgb8(linear: NDArray[np.floating[Any]]) -> NDArray[np.uint8]:
    """Scene-linear RGB to 8-bit sRGB, as Blender's "Standard" view transform encodes it."""
    v = np.clip(np.asarray(linear, np.float64), 0.0, 1.0)
    srgb = np.where(v <= 0.0031308, 12.92 * v, 1.055 * np.power(v, 1.0 / 2.4) - 0.055)
    return np.clip(np.rint(srgb * 255.0), 0, 255).astype(np.uint8)


def srgb8_to_linear(srgb: NDArray[np.integer[Any]]) -> FloatArray:
    """The inverse of ``linear_to_srgb8`` (up to its rounding)."""
    v = np.asarray(srgb, np.float64) / 255.0
    out: FloatArray = np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
    return out
