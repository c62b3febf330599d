"""Smooth per-frame poses: texture coordinates -> image coordinates, as 2 x 3 affine matrices.

Texture coordinates follow the same raster convention as the image: texel (r, c) covers
[c, c + 1) x [r, r + 1) and its centre is (c + 0.5, r + 0.5).

Object scales never drop below MIN_OBJECT_SCALE. That is what makes the ground truth exact: a point
is a texel centre u mapped to x = A u; the centre of the pixel containing x is at most 0.5 px away
per axis, i.e. at most 0.5 * sqrt(2) / s texels away in texture space (per axis), which is below
0.5 texel for s > sqrt(2): at s >= 1.6 it is at most 0.442, a margin far above float32 rounding of
the stored positions. So nearest-texel rendering shows the point's own texel at the point's pixel,
with no tie to break. The background uses scale 2 and no rotation (0.25 texel at most).

Every object passes close to the frame centre in the middle frame (objects overlap there, so they
occlude each other), and the first object leaves the frame completely and returns, twice per cycle
of FRAMES_PER_CYCLE frames (the tests check it for every video of 12 frames or more).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

MIN_OBJECT_SCALE = 1.6
MAX_OBJECT_SCALE = 3.0
TYPICAL_SCALE = 2.25
BACKGROUND_SCALE = 2.0
FRAMES_PER_CYCLE = 96
# The leaver overshoots the distance it needs to be fully outside, so it stays out for a while.
LEAVER_OVERSHOOT = 1.2


@dataclass(frozen=True)
class ObjectMotion:
    centre: FloatArray
    """[T, 2] image position (x, y) of the texture centre."""
    angle: FloatArray
    """[T] rotation in radians (image y axis points down, so positive turns clockwise on screen)."""
    scale: FloatArray
    """[T] image pixels per texel."""


def normalised_time(num_frames: int) -> FloatArray:
    if num_frames == 1:
        return np.zeros(1)
    return np.linspace(0.0, 1.0, num_frames)


def cycles(num_frames: int) -> int:
    return max(1, round(num_frames / FRAMES_PER_CYCLE))


def object_poses(motion: ObjectMotion, tex_size: int) -> FloatArray:
    """[T, 2, 3] matrices A with image = A[:, :2] @ u + A[:, 2] for texture point u."""
    cos, sin = np.cos(motion.angle), np.sin(motion.angle)
    linear = motion.scale[:, None, None] * np.stack(
        [np.stack([cos, -sin], axis=1), np.stack([sin, cos], axis=1)], axis=1
    )
    half = np.full(2, tex_size / 2.0)
    offset = motion.centre - linear @ half
    return np.concatenate([linear, offset[:, :, None]], axis=2)


def _scale_and_angle(
    rng: np.random.Generator, tau: FloatArray, k: int
) -> tuple[FloatArray, FloatArray]:
    s0 = rng.uniform(TYPICAL_SCALE - 0.25, TYPICAL_SCALE + 0.25)
    scale = s0 * (1.0 + rng.uniform(0.08, 0.16) * np.sin(2 * np.pi * k * tau + rng.uniform(0, 7)))
    spin = rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 1.5) * np.pi * k
    angle = rng.uniform(0, 2 * np.pi) + spin * tau + 0.15 * np.sin(2 * np.pi * k * tau)
    return np.clip(scale, MIN_OBJECT_SCALE, MAX_OBJECT_SCALE), angle


def leaver_motion(
    rng: np.random.Generator,
    num_frames: int,
    width: int,
    height: int,
    tex_size: int,
    meet: FloatArray,
) -> ObjectMotion:
    """Out of the frame and back along a tilted axis; at ``meet`` at t = 0, mid-video, the end."""
    tau = normalised_time(num_frames)
    k = cycles(num_frames)
    scale, angle = _scale_and_angle(rng, tau, k)
    axis = int(rng.integers(0, 2))
    sign = rng.choice([-1.0, 1.0])
    tilt = rng.uniform(-0.45, 0.45)
    direction = np.array([np.cos(tilt), np.sin(tilt)]) * sign
    if axis == 1:
        direction = direction[::-1].copy()
    # The bounding circle of the whole texture at the largest scale must clear the frame edge.
    radius = MAX_OBJECT_SCALE * tex_size / np.sqrt(2.0) + 2.0
    extent = np.array([width, height], float)
    edge = extent[axis] if direction[axis] > 0 else 0.0
    needed = (edge - meet[axis] + np.sign(direction[axis]) * radius) / direction[axis]
    hump = np.sin(2 * np.pi * k * (tau - 0.5)) ** 2
    centre = meet[None, :] + (LEAVER_OVERSHOOT * needed * hump)[:, None] * direction[None, :]
    return ObjectMotion(centre=centre, angle=angle, scale=scale)


def wanderer_motion(
    rng: np.random.Generator,
    num_frames: int,
    width: int,
    height: int,
    meet: FloatArray,
) -> ObjectMotion:
    """A swing through ``meet`` at mid-video plus a sideways wobble (zero at mid-video)."""
    tau = normalised_time(num_frames)
    k = cycles(num_frames)
    scale, angle = _scale_and_angle(rng, tau, k)
    heading = rng.uniform(0, 2 * np.pi)
    along = np.array([np.cos(heading), np.sin(heading)])
    across = np.array([-along[1], along[0]])
    reach = rng.uniform(0.25, 0.4) * (width * abs(along[0]) + height * abs(along[1]))
    wobble = rng.uniform(0.04, 0.1) * min(width, height)
    f, g, psi = k * rng.uniform(0.5, 0.9), k * rng.uniform(0.7, 1.3), rng.uniform(0, 2 * np.pi)
    swing = reach * np.sin(2 * np.pi * f * (tau - 0.5))
    side = wobble * (np.sin(2 * np.pi * g * tau + psi) - np.sin(np.pi * g + psi))
    centre = meet[None, :] + swing[:, None] * along[None, :] + side[:, None] * across[None, :]
    return ObjectMotion(centre=centre, angle=angle, scale=scale)


@dataclass(frozen=True)
class BackgroundPan:
    offset: FloatArray
    """[T, 2] image offset o(t): background texel u is drawn at BACKGROUND_SCALE * u - o(t)."""
    tex_width: int
    tex_height: int

    def poses(self) -> FloatArray:
        poses = np.zeros((len(self.offset), 2, 3))
        poses[:, 0, 0] = poses[:, 1, 1] = BACKGROUND_SCALE
        poses[:, :, 2] = -self.offset
        return poses


def background_pan(
    rng: np.random.Generator, num_frames: int, width: int, height: int
) -> BackgroundPan:
    """A slow constant pan (0.25 to 0.8 px per frame) over a texture that covers every frame."""
    heading = rng.uniform(0, 2 * np.pi)
    velocity = rng.uniform(0.25, 0.8) * np.array([np.cos(heading), np.sin(heading)])
    travel = velocity[None, :] * np.arange(num_frames, dtype=float)[:, None]
    offset = travel - travel.min(axis=0) + BACKGROUND_SCALE
    span = offset.max(axis=0) + np.array([width, height]) + BACKGROUND_SCALE
    tex_w, tex_h = (int(np.ceil(v / BACKGROUND_SCALE)) + 1 for v in span)
    return BackgroundPan(offset=offset, tex_width=tex_w, tex_height=tex_h)
