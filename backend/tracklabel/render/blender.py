"""Render a scene (scene.py) with Blender's Cycles on the CPU, through the ``bpy`` module.

The only module that imports bpy (and OpenEXR, which reads Blender's passes back): both come
with the optional extra ``tracklabel[render]``. Each frame is rendered as a still after every
object and the camera are put where scene.py says they are at that frame (no keyframes, so no
interpolation stands between the closed-form motion and the image). Blender writes multilayer
EXRs, read back here. Two stills per frame: the image, with ``samples`` samples under the
usual antialiasing filter; then the Depth and object index passes from one sample per pixel
through a filter so narrow that it lands on the pixel's centre. Cycles writes those passes from
a pixel's first sample only, which under the wide filter may fall 1.25 px from the centre: at
the centre, the occlusion test of tracks.py needs a tolerance of only 0.7 px of depth slope.
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tracklabel.render.geometry import linear_to_srgb8
from tracklabel.render.scene import FLOOR_HALF_SIZE, Cube, Scene
from tracklabel.render.tracks import DEPTH_FILTER_WIDTH_PX, Rendered

MISSING = (
    "kubric-render needs Blender as a Python module and OpenEXR: "
    "pip install 'tracklabel[render]' (on Python 3.11 that is bpy 4.2 to 5.0)"
)
CHECKER_SCALE = 3.0
# Blackman-Harris at Blender's default width: the image is antialiased like MOVi's.
IMAGE_FILTER_WIDTH_PX = 1.5
_CUBE_VERTS = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
_CUBE_FACES = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]


class RenderUnavailable(RuntimeError):
    """bpy or OpenEXR is not installed here."""


class RenderFailed(RuntimeError):
    """Blender raised while building or rendering the scene (its output says why)."""


@dataclass(frozen=True)
class Timing:
    setup_s: float
    render_s: float


def _modules() -> tuple[Any, Any]:
    try:
        import bpy
        import OpenEXR
    except ImportError as exc:
        raise RenderUnavailable(f"{MISSING} ({exc})") from exc
    return bpy, OpenEXR


def load() -> float:
    """Import bpy and OpenEXR (RenderUnavailable if they are not installed); the seconds the
    imports took."""
    started = time.perf_counter()
    _modules()
    return time.perf_counter() - started


def _matrix(m: NDArray[np.float64]) -> Any:
    from mathutils import Matrix

    return Matrix([[float(v) for v in row] for row in m])


def _checker_material(
    bpy: Any,
    name: str,
    light: tuple[float, float, float],
    dark_factor: float,
    coords: str,
    scale: float,
) -> Any:
    """A checker of ``light`` and ``light * dark_factor`` in the object's own (or the world's)
    coordinates, so the texture moves with the object."""
    mat = bpy.data.materials.new(name)
    if hasattr(mat, "use_nodes"):
        mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = next(n for n in nodes if n.type == "BSDF_PRINCIPLED")
    bsdf.inputs["Roughness"].default_value = 0.6
    coord = nodes.new("ShaderNodeTexCoord")
    checker = nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = scale
    checker.inputs["Color1"].default_value = (*light, 1.0)
    checker.inputs["Color2"].default_value = (*(v * dark_factor for v in light), 1.0)
    links.new(coord.outputs[coords], checker.inputs["Vector"])
    links.new(checker.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def _mesh_object(bpy: Any, name: str, verts: list[Any], faces: list[Any], material: Any) -> Any:
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    mesh.materials.append(material)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _build(bpy: Any, scene: Scene, samples: int) -> tuple[Any, Any, dict[int, Any]]:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bs = bpy.context.scene
    bs.render.engine = "CYCLES"
    bs.cycles.device = "CPU"
    bs.cycles.samples = samples
    bs.cycles.use_denoising = False
    bs.cycles.use_adaptive_sampling = False
    bs.cycles.seed = scene.seed
    bs.cycles.max_bounces = 4
    bs.render.use_persistent_data = True  # keep the scene's BVH between the frames' stills
    bs.render.resolution_x = scene.width
    bs.render.resolution_y = scene.height
    bs.render.resolution_percentage = 100
    bs.render.pixel_aspect_x = bs.render.pixel_aspect_y = 1.0
    bs.render.use_motion_blur = False
    bs.render.film_transparent = False
    bs.view_settings.view_transform = "Standard"
    bs.view_settings.look = "None"
    settings = bs.render.image_settings
    if hasattr(settings, "media_type"):  # Blender 5: images, multilayer images or videos
        settings.media_type = "MULTI_LAYER_IMAGE"
    settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth = "32"
    settings.exr_codec = "ZIP"
    layer = bs.view_layers[0]
    layer.use_pass_z = True
    layer.use_pass_object_index = True

    world = bpy.data.worlds.new("world")
    if hasattr(world, "use_nodes"):
        world.use_nodes = True
    background = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (0.6, 0.65, 0.7, 1.0)
    background.inputs["Strength"].default_value = 0.7
    bs.world = world

    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.energy = 3.0
    sun_data.angle = 0.1
    sun = bpy.data.objects.new("sun", sun_data)
    bs.collection.objects.link(sun)
    direction = np.array(scene.sun_direction, float)
    sun.rotation_mode = "QUATERNION"
    from mathutils import Vector

    sun.rotation_quaternion = Vector([float(v) for v in direction]).to_track_quat("-Z", "Y")

    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = scene.camera_path.lens_mm
    cam_data.sensor_width = scene.camera_path.sensor_mm
    cam_data.sensor_fit = "HORIZONTAL"
    cam_data.shift_x = cam_data.shift_y = 0.0
    cam_data.clip_start = 0.05
    cam_data.clip_end = 1000.0
    camera = bpy.data.objects.new("camera", cam_data)
    bs.collection.objects.link(camera)
    bs.camera = camera

    f = FLOOR_HALF_SIZE
    floor_mat = _checker_material(bpy, "floor", (0.5, 0.5, 0.5), 0.45, "Object", 0.5)
    floor = _mesh_object(
        bpy, "floor", [(-f, -f, 0), (f, -f, 0), (f, f, 0), (-f, f, 0)], [(0, 1, 2, 3)], floor_mat
    )
    floor.pass_index = 0
    cubes: dict[int, Any] = {}
    for cube in scene.cubes:
        mat = _checker_material(bpy, f"cube{cube.id}", cube.colour, 0.35, "Object", CHECKER_SCALE)
        obj = _mesh_object(bpy, f"cube{cube.id}", _CUBE_VERTS, _CUBE_FACES, mat)
        obj.pass_index = cube.id
        cubes[cube.id] = obj
    return bs, camera, cubes


def _channel(channels: dict[str, Any], suffixes: tuple[str, ...], path: Path) -> NDArray[Any]:
    names = [name for name in channels if name.endswith(suffixes)]
    if len(names) != 1:
        raise RuntimeError(
            f"{path.name}: expected one channel *{suffixes[0]}, found {sorted(channels)}"
        )
    return np.asarray(channels[names[0]].pixels)


def _read_exr(openexr: Any, path: Path) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """(linear RGB, depth, object index) of a multilayer EXR: one part per pass (Blender 5)
    or one part with every pass."""
    with openexr.File(str(path), separate_channels=True) as f:
        channels = {name: c for part in f.parts for name, c in part.channels.items()}
        rgb = np.stack([_channel(channels, (f"Combined.{c}",), path) for c in "RGB"], axis=-1)
        depth = _channel(channels, ("Depth.Z",), path)
        # "IndexOB" before Blender 5
        index = _channel(channels, ("Object Index.X", "IndexOB.X"), path)
    return rgb, depth, index


def _place(scene: Scene, frame: int, camera: Any, cubes: dict[int, Any]) -> None:
    camera.matrix_world = _matrix(scene.camera(frame).to_world_matrix())
    cube: Cube
    for cube in scene.cubes:
        cubes[cube.id].matrix_world = _matrix(scene.object_matrix(cube, frame))


def _still(
    bpy: Any, openexr: Any, bs: Any, path: Path, samples: int, filter_width: float
) -> tuple[NDArray[Any], NDArray[Any], NDArray[Any]]:
    """Render the current frame to ``path``: (linear RGB, depth, object index)."""
    bs.cycles.samples = samples
    bs.cycles.filter_width = filter_width
    bs.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return _read_exr(openexr, path)


@contextmanager
def _blender_output_to(log: Path) -> Iterator[None]:
    """Blender prints its progress on the process's stdout (file descriptor 1), which is the
    CLI's data channel: send it to ``log`` meanwhile."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    with log.open("wb") as f:
        os.dup2(f.fileno(), 1)
        try:
            yield
        finally:
            libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)


def render(
    scene: Scene, samples: int = 16, progress: Callable[[int, int], None] | None = None
) -> tuple[Rendered, Timing]:
    """Every frame of ``scene``: sRGB image, planar depth and object index."""
    bpy, openexr = _modules()
    shape = (scene.num_frames, scene.height, scene.width)
    rgb = np.empty((*shape, 3), np.uint8)
    depth = np.empty(shape, np.float32)
    index = np.empty(shape, np.uint8)
    with tempfile.TemporaryDirectory(prefix="tracklabel-render-") as tmp:
        log = Path(tmp) / "blender.log"
        try:
            with _blender_output_to(log):
                started = time.perf_counter()
                bs, camera, cubes = _build(bpy, scene, samples)
                setup_s = time.perf_counter() - started
                started = time.perf_counter()
                for k in range(scene.num_frames):
                    _place(scene, k, camera, cubes)
                    bs.frame_current = k
                    image = Path(tmp) / f"{k}.exr"
                    linear = _still(bpy, openexr, bs, image, samples, IMAGE_FILTER_WIDTH_PX)[0]
                    rgb[k] = linear_to_srgb8(linear)
                    data = Path(tmp) / f"{k}-passes.exr"
                    _rgb, z, ob = _still(bpy, openexr, bs, data, 1, DEPTH_FILTER_WIDTH_PX)
                    depth[k] = z
                    index[k] = np.rint(ob).astype(np.uint8)
                    if progress is not None:
                        progress(k + 1, scene.num_frames)
                render_s = time.perf_counter() - started
        except RuntimeError as exc:  # what bpy's operators raise
            tail = log.read_text(errors="replace")[-2000:] if log.exists() else ""
            raise RenderFailed(f"Blender failed: {exc}; its last output: {tail}") from exc
    return Rendered(rgb, depth, index), Timing(setup_s, render_s)
