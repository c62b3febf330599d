"""A MOVi-like scene whose every motion is a closed-form function of time (pure numpy, no bpy).

Textured cubes on a floor: one rests (the anchor), one slides across in front of it as the
camera sees it (the slider), and the others fall onto the floor or slide to a stop. Falling is
z(t) = max(h, z0 - g t^2 / 2) with a spin about the vertical that stops on landing; sliding is
friction's constant deceleration, d(t) = v0 tau - a tau^2 / 2 with tau = min(t, v0 / a), and the
cube turns in proportion to the distance it has slid. Cubes only ever turn about the vertical, so
they stay flat on the floor, and their footprints (and swept paths) are kept apart, so they never
pass through each other. The camera moves on an arc around the scene's centre, looking at it.

So the world position of every surface point is known exactly at every frame, which is what the
tracks are computed from (tracks.py). The slider is placed so that it hides the centre of the
anchor's face that looks at the camera at a known frame, ``crossing_frame``: every scene has an
occlusion of a known point at a known time, which its test checks against the render.
"""

from __future__ import annotations

import colorsys
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from tracklabel.render.geometry import (
    Camera,
    FloatArray,
    look_at,
    rigid_matrix,
    rotation_z,
    srgb8_to_linear,
)

GENERATOR_VERSION = "tracklabel-kubric-render/1"
GRAVITY = 9.81
# Kubric's default camera: a 35 mm lens on a 32 mm wide sensor.
LENS_MM, SENSOR_MM = 35.0, 32.0
MIN_FRAMES, MAX_FRAMES = 2, 240
MIN_SIDE, MAX_SIDE = 32, 1024
MIN_OBJECTS, MAX_OBJECTS = 2, 8
FLOOR_HALF_SIZE = 30.0
FACE_GRID = 3  # points per face side: a 3 x 3 grid, its centre the face's centre
FLOOR_POINTS = 48
ANCHOR, SLIDER = 1, 2
SCENE_RADIUS = 2.5  # the extra cubes start within this distance of the centre
CLEARANCE = 0.12  # metres between any two cubes' bounding circles, whenever they move
CORRIDOR_HALF_WIDTH = 0.6  # metres beside the anchor's line of sight kept free of the others
_TRIES = 200

Kind = Literal["static", "slide", "fall"]


@dataclass(frozen=True)
class Cube:
    """A cube of half-size ``half`` (object id ``id``) and its closed-form motion."""

    id: int
    half: float
    colour: tuple[float, float, float]  # scene-linear RGB of its checker's light squares
    kind: Kind
    start: tuple[float, float, float]  # centre at t = 0
    direction: tuple[float, float, float] = (0.0, 0.0, 0.0)  # slide: unit, horizontal
    speed: float = 0.0  # slide: v0 in m/s
    decel: float = 0.0  # slide: a in m/s^2
    yaw0: float = 0.0
    spin: float = 0.0  # fall: rad/s until it lands; slide: rad per metre slid

    @property
    def radius(self) -> float:
        """Of the footprint's bounding circle, whatever the cube's turn."""
        return self.half * math.sqrt(2.0)

    def slid(self, t: float) -> float:
        """Distance slid by time t (s)."""
        if self.kind != "slide":
            return 0.0
        tau = min(t, self.speed / self.decel) if self.decel > 0 else t
        return self.speed * tau - 0.5 * self.decel * tau * tau

    def landing_time(self) -> float:
        return math.sqrt(2.0 * max(self.start[2] - self.half, 0.0) / GRAVITY)

    def pose(self, t: float) -> tuple[FloatArray, FloatArray]:
        """(rotation [3, 3], centre [3]) at time t (s)."""
        centre = np.array(self.start, float)
        yaw = self.yaw0
        if self.kind == "slide":
            d = self.slid(t)
            centre = centre + d * np.array(self.direction, float)
            yaw += self.spin * d
        elif self.kind == "fall":
            centre[2] = max(self.half, self.start[2] - 0.5 * GRAVITY * t * t)
            yaw += self.spin * min(t, self.landing_time())
        return rotation_z(yaw), centre

    def path(self, duration: float) -> tuple[FloatArray, FloatArray]:
        """The footprint centre's path on the floor over the clip: a segment (2-D ends)."""
        a = np.array(self.start[:2], float)
        if self.kind != "slide":
            return a, a
        return a, a + self.slid(duration) * np.array(self.direction[:2], float)


@dataclass(frozen=True)
class CameraPath:
    """An arc at ``height`` and ``radius`` around ``target``, azimuth azimuth0 -> +sweep."""

    target: tuple[float, float, float]
    radius: float
    height: float
    azimuth0: float
    sweep: float  # radians over the clip
    lens_mm: float = LENS_MM
    sensor_mm: float = SENSOR_MM

    def position(self, progress: float) -> FloatArray:
        """World position at ``progress`` in [0, 1] of the clip."""
        az = self.azimuth0 + self.sweep * progress
        t = self.target
        return np.array(
            [t[0] + self.radius * math.cos(az), t[1] + self.radius * math.sin(az), self.height]
        )


@dataclass(frozen=True)
class SurfacePoints:
    """Points tracked: on a cube's surface (object-local, the cube spans [-1, 1]^3) or on the
    floor (object 0, world coordinates)."""

    object_ids: NDArray[np.int64]  # [N]
    local: FloatArray  # [N, 3]
    normals: FloatArray  # [N, 3], local


@dataclass(frozen=True)
class Scene:
    seed: int
    width: int
    height: int
    num_frames: int
    fps: float
    camera_path: CameraPath
    cubes: tuple[Cube, ...]
    crossing_frame: int  # the slider hides the anchor's camera-facing face centre here
    sun_direction: tuple[float, float, float]  # the way the sunlight travels

    @property
    def duration(self) -> float:
        return (self.num_frames - 1) / self.fps

    def time(self, frame: int) -> float:
        return frame / self.fps

    def progress(self, frame: int) -> float:
        return frame / (self.num_frames - 1) if self.num_frames > 1 else 0.0

    @property
    def focal_px(self) -> float:
        return self.camera_path.lens_mm / self.camera_path.sensor_mm * self.width

    def camera(self, frame: int) -> Camera:
        position = self.camera_path.position(self.progress(frame))
        rotation = look_at(position, np.array(self.camera_path.target, float))
        return Camera(position, rotation, self.focal_px, self.width, self.height)

    def cube(self, object_id: int) -> Cube:
        return next(c for c in self.cubes if c.id == object_id)

    def object_matrix(self, cube: Cube, frame: int) -> FloatArray:
        """4 x 4 local -> world matrix of ``cube`` at ``frame`` (what Blender's matrix_world
        holds for a mesh spanning [-1, 1]^3)."""
        rotation, centre = cube.pose(self.time(frame))
        return rigid_matrix(rotation, centre, np.full(3, cube.half))

    def world_points(self, points: SurfacePoints, frame: int) -> tuple[FloatArray, FloatArray]:
        """World positions and unit normals [N, 3] of ``points`` at ``frame``."""
        pos = points.local.copy()
        nrm = points.normals.copy()
        for cube in self.cubes:
            sel = points.object_ids == cube.id
            if not sel.any():
                continue
            rotation, centre = cube.pose(self.time(frame))
            pos[sel] = centre + (points.local[sel] * cube.half) @ rotation.T
            nrm[sel] = points.normals[sel] @ rotation.T
        return pos, nrm


def facing_face(scene: Scene, object_id: int, frame: int) -> FloatArray:
    """The local normal of the side face of a cube that looks most directly at the camera at
    ``frame``; on the cube [-1, 1]^3 it is also the face's centre."""
    cube = scene.cube(object_id)
    rotation, centre = cube.pose(scene.time(frame))
    to_camera = scene.camera(frame).position - centre
    sides = [np.array(v, float) for v in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))]
    return max(sides, key=lambda n: float((rotation @ n) @ to_camera))


def validate(
    seed: int, num_frames: int, width: int, height: int, num_objects: int, fps: float
) -> None:
    if not 0 <= seed < 2**63:
        raise ValueError(f"seed must be 0..2^63-1, got {seed}")
    if not MIN_FRAMES <= num_frames <= MAX_FRAMES:
        raise ValueError(f"frames must be {MIN_FRAMES}..{MAX_FRAMES}, got {num_frames}")
    if not (MIN_SIDE <= width <= MAX_SIDE and MIN_SIDE <= height <= MAX_SIDE):
        raise ValueError(f"each side must be {MIN_SIDE}..{MAX_SIDE} px, got {width}x{height}")
    if not MIN_OBJECTS <= num_objects <= MAX_OBJECTS:
        raise ValueError(f"objects must be {MIN_OBJECTS}..{MAX_OBJECTS}, got {num_objects}")
    if not (math.isfinite(fps) and 1.0 <= fps <= 120.0):
        raise ValueError(f"fps must be 1..120, got {fps:g}")


def _colours(rng: np.random.Generator, n: int) -> list[tuple[float, float, float]]:
    """Hues spread evenly around the wheel (so every cube's colour tells it apart), linear."""
    h0 = float(rng.uniform())
    out: list[tuple[float, float, float]] = []
    for k in rng.permutation(n):
        rgb = colorsys.hsv_to_rgb((h0 + int(k) / n) % 1.0, 0.75, 0.85)
        r, g, b = (float(v) for v in srgb8_to_linear(np.rint(np.array(rgb) * 255.0)))
        out.append((r, g, b))
    return out


def _point_segment(p: FloatArray, a: FloatArray, b: FloatArray) -> float:
    ab = b - a
    denom = float(ab @ ab)
    s = 0.0 if denom == 0.0 else float(np.clip((p - a) @ ab / denom, 0.0, 1.0))
    return float(np.linalg.norm(p - (a + s * ab)))


def segment_distance(a: FloatArray, b: FloatArray, c: FloatArray, d: FloatArray) -> float:
    """Shortest distance between 2-D segments ab and cd (0 where they cross)."""

    def orient(p: FloatArray, q: FloatArray, r: FloatArray) -> float:
        return float((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))

    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return 0.0
    return min(
        _point_segment(a, c, d),
        _point_segment(b, c, d),
        _point_segment(c, a, b),
        _point_segment(d, a, b),
    )


def _apart(
    cube: Cube, others: list[Cube], corridors: list[tuple[FloatArray, FloatArray]], duration: float
) -> bool:
    a, b = cube.path(duration)
    for other in others:
        c, d = other.path(duration)
        if segment_distance(a, b, c, d) < cube.radius + other.radius + CLEARANCE:
            return False
    # The anchor's face points lie up to its half-size beside the line to its centre.
    margin = cube.radius + CORRIDOR_HALF_WIDTH
    return all(segment_distance(a, b, c, d) >= margin for c, d in corridors)


def _box_hit(
    origin: FloatArray, end: FloatArray, rotation: FloatArray, centre: FloatArray, half: float
) -> float:
    """How deep (m) the segment origin -> end runs inside the cube: the largest margin by which a
    point of the segment lies inside all six faces (negative: it misses)."""
    o = (origin - centre) @ rotation
    e = (end - centre) @ rotation
    s = np.linspace(0.0, 1.0, 801)[:, None]
    inside = half - np.abs(o + s * (e - o))
    return float(inside.min(axis=1).max())


def _slider(
    rng: np.random.Generator, scene: Scene, anchor: Cube, colour: tuple[float, float, float]
) -> Cube:
    """A cube sliding across in front of the anchor, over its camera-facing face's centre at
    the crossing frame."""
    k = scene.crossing_frame
    t_cross = scene.time(k)
    cam = scene.camera_path.position(scene.progress(k))
    towards = cam[:2] - np.array(anchor.start[:2])
    towards /= np.linalg.norm(towards)
    half = float(rng.uniform(0.55, 0.7))
    gap = float(rng.uniform(0.1, 0.4))
    dist = anchor.radius + half * math.sqrt(2.0) + CLEARANCE + gap
    at_cross = np.array(anchor.start[:2]) + dist * towards
    across = np.array([-towards[1], towards[0]]) * (1.0 if rng.uniform() < 0.5 else -1.0)
    duration = max(scene.duration, 1.0 / scene.fps)
    travel = 8.0 * half
    # Decelerating like friction: a quarter of its first speed left at the clip's end.
    v0 = 8.0 * travel / (5.0 * duration)
    decel = 3.0 * v0 / (4.0 * duration)
    probe = Cube(SLIDER, half, colour, "slide", (0, 0, half), (1, 0, 0), v0, decel)
    before = probe.slid(t_cross)
    start = at_cross - before * across
    return Cube(
        SLIDER,
        half,
        colour,
        "slide",
        (float(start[0]), float(start[1]), half),
        (float(across[0]), float(across[1]), 0.0),
        v0,
        decel,
        yaw0=float(rng.uniform(0, 2 * math.pi)),
        spin=float(rng.uniform(-0.25, 0.25)),
    )


def _hides_anchor(scene: Scene) -> bool:
    """The slider's box covers the anchor's facing face centre, by 15 cm, at the crossing."""
    k = scene.crossing_frame
    local = facing_face(scene, ANCHOR, k)
    points = SurfacePoints(np.array([ANCHOR]), local[None, :], local[None, :])
    target = scene.world_points(points, k)[0][0]
    slider = scene.cube(SLIDER)
    rotation, centre = slider.pose(scene.time(k))
    return _box_hit(scene.camera(k).position, target, rotation, centre, slider.half) > 0.15


def _extra(
    rng: np.random.Generator,
    object_id: int,
    colour: tuple[float, float, float],
    placed: list[Cube],
    corridors: list[tuple[FloatArray, FloatArray]],
    duration: float,
) -> Cube | None:
    for _ in range(_TRIES):
        half = float(rng.uniform(0.25, 0.5))
        r = SCENE_RADIUS * math.sqrt(float(rng.uniform()))
        phi = float(rng.uniform(0, 2 * math.pi))
        x, y = r * math.cos(phi), r * math.sin(phi)
        yaw0 = float(rng.uniform(0, 2 * math.pi))
        if rng.uniform() < 0.5:
            z0 = half + float(rng.uniform(1.0, 3.0))
            cube = Cube(
                object_id,
                half,
                colour,
                "fall",
                (x, y, z0),
                yaw0=yaw0,
                spin=float(rng.uniform(-4, 4)),
            )
        else:
            heading = float(rng.uniform(0, 2 * math.pi))
            travel = float(rng.uniform(1.0, 3.0))
            stop = float(rng.uniform(0.6, 1.0)) * max(duration, 1e-3)
            v0 = 2.0 * travel / stop
            cube = Cube(
                object_id,
                half,
                colour,
                "slide",
                (x, y, half),
                (math.cos(heading), math.sin(heading), 0.0),
                v0,
                v0 / stop,
                yaw0=yaw0,
                spin=float(rng.uniform(-1.5, 1.5)),
            )
        if _apart(cube, placed, corridors, duration):
            return cube
    return None


def make_scene(
    seed: int, num_frames: int, width: int, height: int, num_objects: int = 4, fps: float = 12.0
) -> Scene:
    """The scene of ``seed``: the same arguments give the same scene, everywhere."""
    validate(seed, num_frames, width, height, num_objects, fps)
    rng = np.random.default_rng([seed, 0])
    colours = _colours(rng, num_objects)
    for _ in range(_TRIES):
        path = CameraPath(
            target=(0.0, 0.0, 0.4),
            radius=float(rng.uniform(7.0, 8.5)),
            height=float(rng.uniform(2.2, 3.0)),
            azimuth0=float(rng.uniform(0, 2 * math.pi)),
            sweep=float(rng.choice([-1.0, 1.0]) * rng.uniform(0.25, 0.5)),
        )
        half = float(rng.uniform(0.3, 0.4))
        anchor = Cube(
            ANCHOR,
            half,
            colours[0],
            "static",
            (float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3)), half),
            yaw0=float(rng.uniform(0, 2 * math.pi)),
        )
        crossing = round(float(rng.uniform(0.35, 0.65)) * (num_frames - 1))
        sun = (float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), -1.0)
        scene = Scene(seed, width, height, num_frames, fps, path, (anchor,), crossing, sun)
        slider = _slider(rng, scene, anchor, colours[1])
        scene = Scene(seed, width, height, num_frames, fps, path, (anchor, slider), crossing, sun)
        if _hides_anchor(scene):
            break
    else:  # pragma: no cover - the draw above succeeds within a few tries for every seed
        raise ValueError(f"seed {seed}: no scene with the slider in front of the anchor")
    duration = max(scene.duration, 1.0 / fps)
    # Nothing else comes between the anchor and the camera, at any time.
    a = np.array(anchor.start[:2])
    corridors = [(a, path.position(p)[:2]) for p in np.linspace(0.0, 1.0, 9)]
    placed = [anchor, slider]
    for object_id in range(3, num_objects + 1):
        cube = _extra(rng, object_id, colours[object_id - 1], placed, corridors, duration)
        if cube is not None:
            placed.append(cube)
    return Scene(seed, width, height, num_frames, fps, path, tuple(placed), crossing, sun)


def surface_points(scene: Scene, floor_points: int = FLOOR_POINTS) -> SurfacePoints:
    """A FACE_GRID x FACE_GRID grid on every face of every cube, and ``floor_points`` floor
    points under random pixels of random frames (where their rays meet the floor)."""
    ids, local, normals = [], [], []
    ticks = (np.arange(FACE_GRID) + 0.5) / FACE_GRID * 2.0 - 1.0
    for cube in scene.cubes:
        for axis in range(3):
            for sign in (1.0, -1.0):
                n = np.zeros(3)
                n[axis] = sign
                u, v = (a for a in range(3) if a != axis)
                for s in ticks:
                    for t in ticks:
                        p = n.copy()
                        p[u], p[v] = s, t
                        ids.append(cube.id)
                        local.append(p)
                        normals.append(n)
    rng = np.random.default_rng([scene.seed, 1])
    found = tries = 0
    while found < floor_points and tries < 1000 * max(floor_points, 1):
        tries += 1
        frame = int(rng.integers(scene.num_frames))
        cam = scene.camera(frame)
        xy = rng.uniform([0, 0], [scene.width, scene.height])[None, :]
        ray = cam.ray(xy)[0]
        if ray[2] >= -1e-6:
            continue
        p = cam.position + (-cam.position[2] / ray[2]) * ray
        if np.abs(p[:2]).max() > FLOOR_HALF_SIZE:
            continue
        p[2] = 0.0
        ids.append(0)
        local.append(p)
        normals.append(np.array([0.0, 0.0, 1.0]))
        found += 1
    return SurfacePoints(np.array(ids, np.int64), np.array(local), np.array(normals))
