"""An independent check of a rendered scene, written out by hand from the scene's parameters.

Nothing here calls tracklabel.render's geometry: the camera is rebuilt from its arc (position,
look-at basis, focal length in pixels), the cubes' poses from their closed-form motion, and
occlusion is a segment-box (slab) test, not a depth test. A numpy ray caster gives the exact
depth at every pixel centre, standing in for Cycles where Blender is not installed.
"""

from __future__ import annotations

import math

import numpy as np

from tracklabel.render.scene import FLOOR_HALF_SIZE, GRAVITY, Cube, Scene


def camera(scene: Scene, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """(position, right, up, forward, focal length in px) at frame k."""
    p = scene.camera_path
    progress = k / (scene.num_frames - 1)
    az = p.azimuth0 + p.sweep * progress
    target = np.array(p.target)
    c = np.array(
        [target[0] + p.radius * math.cos(az), target[1] + p.radius * math.sin(az), p.height]
    )
    fwd = (target - c) / np.linalg.norm(target - c)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    return c, right, up, fwd, p.lens_mm / p.sensor_mm * scene.width


def project(scene: Scene, k: int, point: np.ndarray) -> tuple[float, float, float]:
    """Raster x, y (y down, pixel centres at +0.5) and planar depth of a world point."""
    c, right, up, fwd, f = camera(scene, k)
    v = point - c
    d = float(v @ fwd)
    return scene.width / 2 + f * float(v @ right) / d, scene.height / 2 - f * float(v @ up) / d, d


def pose(cube: Cube, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(rotation, centre) of a cube at t seconds, from its closed-form motion."""
    centre = np.array(cube.start, float)
    yaw = cube.yaw0
    if cube.kind == "slide":
        tau = min(t, cube.speed / cube.decel)
        d = cube.speed * tau - 0.5 * cube.decel * tau**2
        centre += d * np.array(cube.direction)
        yaw += cube.spin * d
    elif cube.kind == "fall":
        landing = math.sqrt(2 * (cube.start[2] - cube.half) / GRAVITY)
        centre[2] = cube.start[2] - 0.5 * GRAVITY * min(t, landing) ** 2
        yaw += cube.spin * min(t, landing)
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]), centre


def face_centre(scene: Scene, cube: Cube, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(local normal, world position) of the centre of the side face turned most to the camera
    at frame k."""
    rotation, centre = pose(cube, k / scene.fps)
    c = camera(scene, k)[0]
    sides = [np.array(n, float) for n in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))]
    n = max(sides, key=lambda n: float(rotation @ n @ (c - centre)))
    return n, centre + rotation @ (cube.half * n)


def segment_enters(a: np.ndarray, b: np.ndarray, cube: Cube, t: float, grow: float) -> bool:
    """Does the segment a -> b (b excluded by a hair) pass through the cube grown by ``grow``
    metres on every side (negative: shrunk)?"""
    rotation, centre = pose(cube, t)
    o = rotation.T @ (a - centre)
    d = rotation.T @ (b - a)
    h = cube.half + grow
    lo, hi = 0.0, 1.0 - 1e-6
    for i in range(3):
        if abs(d[i]) < 1e-12:
            if abs(o[i]) >= h:
                return False
            continue
        t1, t2 = sorted(((-h - o[i]) / d[i], (h - o[i]) / d[i]))
        lo, hi = max(lo, t1), min(hi, t2)
    return lo < hi


def depth_map(scene: Scene) -> np.ndarray:
    """[T, H, W] planar depth at every pixel centre: the nearest of the floor and the cubes."""
    out = np.empty((scene.num_frames, scene.height, scene.width))
    jj, ii = np.meshgrid(np.arange(scene.width) + 0.5, np.arange(scene.height) + 0.5)
    for k in range(scene.num_frames):
        c, right, up, fwd, f = camera(scene, k)
        rays = (
            fwd
            + ((jj - scene.width / 2) / f)[..., None] * right
            - ((ii - scene.height / 2) / f)[..., None] * up
        )  # planar depth 1 along each
        best = np.full(rays.shape[:2], np.inf)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = -c[2] / rays[..., 2]
            hit = c[:2] + s[..., None] * rays[..., :2]
            floor = (s > 0) & (np.abs(hit).max(axis=-1) <= FLOOR_HALF_SIZE)
            best = np.where(floor, s, best)
            for cube in scene.cubes:
                rotation, centre = pose(cube, k / scene.fps)
                o = rotation.T @ (c - centre)
                d = rays @ rotation
                t1 = (-cube.half - o) / d
                t2 = (cube.half - o) / d
                near = np.minimum(t1, t2).max(axis=-1)
                far = np.maximum(t1, t2).min(axis=-1)
                inside = (near <= far) & (near > 0)
                best = np.where(inside & (near < best), near, best)
        out[k] = best
    return out
