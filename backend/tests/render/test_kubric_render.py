"""`tracklabel kubric-render`: the pure geometry always, the Blender render where bpy is.

The render tests run Blender in the Python named by TRACKLABEL_RENDER_PYTHON (a venv with
`pip install 'tracklabel[render]'`: bpy pins its own numpy, so it lives apart from the dev venv),
or in this interpreter when bpy is importable here. Elsewhere they are skipped, saying so, and
cost nothing. Every expected value comes from tests/render/oracle.py, which rebuilds the camera,
the poses and the occlusions by hand.
"""

from __future__ import annotations

import importlib.util
import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy import func, select
from typer.testing import CliRunner

import tracklabel
from tests.render import oracle
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.gold.kubric import read_gold
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.render.geometry import Camera, linear_to_srgb8, look_at, srgb8_to_linear
from tracklabel.render.scene import (
    ANCHOR,
    SLIDER,
    Scene,
    make_scene,
    segment_distance,
    surface_points,
)
from tracklabel.render.tracks import Rendered, kubric_arrays, track_points
from tracklabel.synth.io import save_npz

SEED, FRAMES, SIZE = 3, 12, 128
# Metres by which a line of sight must clear (or enter) a cube for the oracle to call it.
MARGIN = 0.1


# --- the pure part: no Blender ------------------------------------------------------------


def test_projection_matches_a_hand_projection() -> None:
    """Camera on the -y axis looking at the origin: right is +x, up is +z, depth is y + 10."""
    cam = Camera(
        np.array([0.0, -10.0, 0.0]), look_at(np.array([0, -10.0, 0]), np.zeros(3)), 140.0, 128, 96
    )
    xy, depth = cam.project(np.array([[1.0, 0.0, 0.5], [-2.0, 5.0, -1.0], [0.0, -10.0, 3.0]]))
    assert (
        abs(xy[0, 0] - (64 + 140 * 1 / 10)) <= 1e-9
        and abs(xy[0, 1] - (48 - 140 * 0.5 / 10)) <= 1e-9
    )
    assert (
        abs(xy[1, 0] - (64 - 140 * 2 / 15)) <= 1e-9 and abs(xy[1, 1] - (48 + 140 * 1 / 15)) <= 1e-9
    )
    assert depth.tolist() == pytest.approx([10.0, 15.0, 0.0], abs=1e-12)
    assert np.isnan(xy[2]).all()  # on the camera's plane: no image position
    # A ray through a projected point leads back to it, at its depth.
    back = cam.position + depth[1] * cam.ray(xy[1:2])[0]
    assert np.abs(back - [-2.0, 5.0, -1.0]).max() <= 1e-9


def test_scene_projection_agrees_with_the_oracle_to_a_nanopixel() -> None:
    scene = make_scene(SEED, FRAMES, SIZE, SIZE)
    points = surface_points(scene)
    for k in (0, scene.crossing_frame, FRAMES - 1):
        pos, _ = scene.world_points(points, k)
        xy, depth = scene.camera(k).project(pos)
        for i in range(0, len(pos), 7):
            cube = next((c for c in scene.cubes if c.id == points.object_ids[i]), None)
            if cube is None:
                world = points.local[i]
            else:
                rotation, centre = oracle.pose(cube, k / scene.fps)
                world = centre + rotation @ (cube.half * points.local[i])
            x, y, d = oracle.project(scene, k, world)
            assert (
                abs(xy[i, 0] - x) <= 1e-9
                and abs(xy[i, 1] - y) <= 1e-9
                and abs(depth[i] - d) <= 1e-9
            )


def test_srgb_round_trip() -> None:
    v = np.arange(256)
    assert (linear_to_srgb8(srgb8_to_linear(v)) == v).all()
    assert linear_to_srgb8(np.array([-1.0, 0.0, 0.5, 1.0, 7.0])).tolist() == [0, 0, 188, 255, 255]


@pytest.mark.parametrize("seed", range(6))
def test_scenes_are_deterministic_and_cubes_never_meet(seed: int) -> None:
    scene = make_scene(seed, 24, 256, 256, num_objects=6)
    assert scene == make_scene(seed, 24, 256, 256, num_objects=6)
    assert scene != make_scene(seed + 100, 24, 256, 256, num_objects=6)
    assert [c.id for c in scene.cubes][:2] == [ANCHOR, SLIDER] and len(scene.cubes) >= 3
    for t in np.linspace(0.0, scene.duration, 97):
        placed = [oracle.pose(c, float(t))[1] for c in scene.cubes]
        for i, a in enumerate(scene.cubes):
            assert placed[i][2] >= a.half - 1e-12  # never below the floor
            for j in range(i):
                b = scene.cubes[j]
                gap = np.linalg.norm(placed[i][:2] - placed[j][:2]) - a.radius - b.radius
                assert gap > 0, (seed, t, a.id, b.id)


def test_motion_is_closed_form() -> None:
    scene = make_scene(1, 24, 256, 256, num_objects=8)
    for cube in scene.cubes:
        for t in (0.0, 0.3, scene.duration, 10 * scene.duration):
            rot, centre = cube.pose(t)
            hand_rot, hand_centre = oracle.pose(cube, t)
            assert (
                np.abs(rot - hand_rot).max() <= 1e-12
                and np.abs(centre - hand_centre).max() <= 1e-12
            )
    slider = scene.cube(SLIDER)
    assert slider.kind == "slide" and slider.slid(scene.duration) > 0
    assert slider.slid(100.0) == slider.slid(200.0)  # friction stops it
    assert (
        segment_distance(np.zeros(2), np.array([1.0, 0]), np.array([0.5, -1]), np.array([0.5, 1]))
        == 0
    )
    assert segment_distance(
        np.zeros(2), np.array([1.0, 0]), np.array([2.0, 1]), np.array([3.0, 1])
    ) == pytest.approx(math.sqrt(2))


@pytest.mark.parametrize("seed", range(8))
def test_slider_hides_the_anchor_face_at_the_crossing(seed: int) -> None:
    scene = make_scene(seed, FRAMES, SIZE, SIZE)
    k = scene.crossing_frame
    _n, point = oracle.face_centre(scene, scene.cube(ANCHOR), k)
    c = oracle.camera(scene, k)[0]
    assert oracle.segment_enters(c, point, scene.cube(SLIDER), k / scene.fps, -MARGIN)
    # ... and at the first or the last frame, nothing hides it.
    clear = [
        not any(
            oracle.segment_enters(
                oracle.camera(scene, f)[0],
                oracle.face_centre(scene, scene.cube(ANCHOR), k)[1],
                cube,
                f / scene.fps,
                MARGIN,
            )
            for cube in scene.cubes[1:]
        )
        for f in (0, FRAMES - 1)
    ]
    assert any(clear), seed


@pytest.mark.parametrize(
    ("frames", "width", "height", "message"),
    [
        (1, 128, 128, "frames must be 2..240"),
        (241, 128, 128, "frames must be 2..240"),
        (12, 16, 128, "each side must be 32..1024 px"),
        (12, 128, 99999, "each side must be 32..1024 px"),
    ],
)
def test_bad_scene_arguments_are_refused(
    frames: int, width: int, height: int, message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        make_scene(1, frames, width, height)
    with pytest.raises(ValueError, match=r"objects must be 2\.\.8"):
        make_scene(1, 12, 128, 128, num_objects=1)
    with pytest.raises(ValueError, match="fps must be"):
        make_scene(1, 12, 128, 128, fps=float("nan"))


@dataclass
class Expectation:
    visible: np.ndarray  # [N, T] what the oracle is sure of ...
    sure: np.ndarray  # [N, T] ... where it is sure


def oracle_visibility(
    scene: Scene, points_world: list[np.ndarray], ids: np.ndarray, normals: list[np.ndarray]
) -> Expectation:
    """Visibility by segment-box tests; frames within MARGIN of an edge are left undecided."""
    n, t = len(ids), scene.num_frames
    visible = np.zeros((n, t), bool)
    sure = np.zeros((n, t), bool)
    for k in range(t):
        c = oracle.camera(scene, k)[0]
        for i in range(n):
            p = points_world[k][i]
            x, y, _d = oracle.project(scene, k, p)
            inside = 1 <= x < scene.width - 1 and 1 <= y < scene.height - 1
            outside = not (-1 <= x < scene.width + 1 and -1 <= y < scene.height + 1)
            facing = float(normals[k][i] @ (c - p)) / np.linalg.norm(c - p)
            others = [cube for cube in scene.cubes if cube.id != ids[i]]
            hit = any(oracle.segment_enters(c, p, cube, k / scene.fps, -MARGIN) for cube in others)
            near = any(oracle.segment_enters(c, p, cube, k / scene.fps, MARGIN) for cube in others)
            if outside or facing < -0.05 or hit:
                sure[i, k], visible[i, k] = True, False
            elif inside and facing > 0.2 and not near:
                sure[i, k], visible[i, k] = True, True
    return Expectation(visible, sure)


def test_tracks_from_an_exact_depth_map_agree_with_the_oracle(tmp_path: Path) -> None:
    """The depth test on a ray-cast depth map gives the oracle's visibility wherever it is
    sure, and the arrays written are what `import-kubric` reads."""
    scene = make_scene(SEED, FRAMES, 96, 80)
    points = surface_points(scene)
    depth = oracle.depth_map(scene)
    tracks = track_points(scene, points, depth)
    worlds = [scene.world_points(points, k) for k in range(FRAMES)]
    expect = oracle_visibility(
        scene, [w[0] for w in worlds], points.object_ids, [w[1] for w in worlds]
    )
    assert expect.sure.mean() > 0.7
    assert (tracks.visible[expect.sure] == expect.visible[expect.sure]).all()
    assert 0.15 < tracks.visible.mean() < 0.85  # something seen, something hidden

    blank = np.zeros((FRAMES, 80, 96), np.uint8)
    rendered = Rendered(np.zeros((FRAMES, 80, 96, 3), np.uint8), depth.astype(np.float32), blank)
    arrays = kubric_arrays(scene, points, rendered)
    seen = tracks.visible.any(axis=1)
    assert arrays["target_points"].shape == (int(seen.sum()), FRAMES, 2)
    assert (arrays["occluded"] == ~tracks.visible[seen]).all()
    save_npz(tmp_path / "scene.npz", arrays)
    (src,) = read_gold(tmp_path / "scene.npz")
    assert (
        src.visible.shape == arrays["occluded"].shape and (src.visible == ~arrays["occluded"]).all()
    )
    q = arrays["query_points"]
    assert (arrays["occluded"][np.arange(len(q)), q[:, 0].astype(int)] == False).all()  # noqa: E712
    assert (src.query_frames == q[:, 0]).all()


def test_depth_map_with_the_wrong_shape_is_refused() -> None:
    scene = make_scene(SEED, FRAMES, 96, 80)
    with pytest.raises(ValueError, match=r"depth must be \[12, 80, 96\]"):
        track_points(scene, surface_points(scene), np.zeros((12, 96, 80)))


# --- the command, without and with Blender -----------------------------------------------


def _bpy_here() -> bool:
    return importlib.util.find_spec("bpy") is not None


@pytest.mark.skipif(_bpy_here(), reason="bpy is installed here: the render tests below run instead")
def test_without_bpy_the_command_says_what_to_install(tmp_path: Path) -> None:
    out = tmp_path / "scene.npz"
    result = CliRunner().invoke(
        cli.app, ["kubric-render", str(out), "--frames", "4", "--size", "64x64"]
    )
    assert result.exit_code == 1
    assert "pip install 'tracklabel[render]'" in result.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--size", "big"], "--size must look like 256x256"),
        (["--frames", "1"], "frames must be 2..240"),
        (["--objects", "9"], "objects must be 2..8"),
        (["--seed", "-1"], "seed must be 0..2^63-1"),
        (["--samples", "0"], "--samples must be 1..4096"),
    ],
)
def test_bad_arguments_are_refused_before_anything_runs(
    tmp_path: Path, args: list[str], message: str
) -> None:
    result = CliRunner().invoke(cli.app, ["kubric-render", str(tmp_path / "s.npz"), *args])
    assert result.exit_code == 1 and message in result.stderr, result.stderr
    assert list(tmp_path.iterdir()) == []
    result = CliRunner().invoke(cli.app, ["kubric-render", str(tmp_path / "s.png")])
    assert result.exit_code == 1 and "OUT must be a .npz file name" in result.stderr
    result = CliRunner().invoke(cli.app, ["kubric-render", str(tmp_path / "nope" / "s.npz")])
    assert result.exit_code == 1 and "is not a folder" in result.stderr


def _render_python() -> str | None:
    named = os.environ.get("TRACKLABEL_RENDER_PYTHON")
    if named:
        return named
    return sys.executable if _bpy_here() else None


@dataclass(frozen=True)
class Render:
    path: Path
    arrays: dict[str, np.ndarray]
    scene: Scene
    log: str


# Marked, not skipped from the fixture: without bpy these tests set nothing up (no database).
needs_blender = pytest.mark.skipif(
    _render_python() is None,
    reason="bpy is not installed here: set TRACKLABEL_RENDER_PYTHON to a Python 3.11 with "
    "`pip install 'tracklabel[render]'` (bpy 5.0 pins numpy 1.26: give it its own venv) "
    "to run the Blender render tests",
)


@pytest.fixture(scope="module")
def render(tmp_path_factory: pytest.TempPathFactory) -> Render:
    python = _render_python()
    assert python is not None
    out = tmp_path_factory.mktemp("render") / "scene.npz"
    backend = Path(tracklabel.__file__).resolve().parents[1]
    env = {**os.environ, "PYTHONPATH": str(backend)}
    args = [
        "--seed",
        str(SEED),
        "--frames",
        str(FRAMES),
        "--size",
        f"{SIZE}x{SIZE}",
        "--samples",
        "8",
    ]
    done = subprocess.run(
        [python, "-m", "tracklabel.cli", "kubric-render", str(out), *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    with np.load(out) as f:
        arrays = {k: f[k] for k in f.files}
    return Render(out, arrays, make_scene(SEED, FRAMES, SIZE, SIZE), done.stderr)


def _anchor_row(r: Render) -> tuple[int, list[tuple[float, float, float]]]:
    """The track of the anchor's face centre (the face that looks at the camera at the
    crossing), found by its hand projection in every frame."""
    scene = r.scene
    _n, point = oracle.face_centre(scene, scene.cube(ANCHOR), scene.crossing_frame)
    hand = [oracle.project(scene, k, point) for k in range(FRAMES)]
    expected = np.array([[x, y] for x, y, _d in hand])
    error = np.abs(r.arrays["target_points"] - expected[None]).max(axis=(1, 2))
    row = int(np.argmin(error))
    assert error[row] <= 1e-3, (
        f"no track within 1e-3 px of the hand projection (best {error[row]:.2e} px)"
    )
    return row, hand


@needs_blender
def test_anchor_face_track_is_the_hand_projection_and_is_hidden_by_the_slider(
    render: Render,
) -> None:
    r, scene = render, render.scene
    row, hand = _anchor_row(r)
    assert r.arrays["point_object_ids"][row] == ANCHOR
    _n, point = oracle.face_centre(scene, scene.cube(ANCHOR), scene.crossing_frame)
    occluded = r.arrays["occluded"][row]
    slider = scene.cube(SLIDER)
    for k in range(FRAMES):
        c = oracle.camera(scene, k)[0]
        hidden = oracle.segment_enters(c, point, slider, k / scene.fps, -MARGIN)
        clear = not any(
            oracle.segment_enters(c, point, cube, k / scene.fps, MARGIN) for cube in scene.cubes[1:]
        )
        if hidden:
            assert occluded[k], f"frame {k}: the slider is in front, the track says visible"
        if clear:
            assert not occluded[k], f"frame {k}: nothing in front, the track says occluded"
    k = scene.crossing_frame
    assert occluded[k]
    # The rendered pixel there is the slider's: its id, and its colour rather than the anchor's.
    x, y, _d = hand[k]
    pixel = (k, int(y), int(x))
    assert r.arrays["segmentations"][pixel] == SLIDER
    rgb = srgb8_to_linear(r.arrays["video"][pixel])
    chroma = rgb / rgb.sum()

    def off(cube_id: int) -> float:
        colour = np.array(scene.cube(cube_id).colour)
        return float(np.abs(chroma - colour / colour.sum()).sum())

    assert off(SLIDER) < off(ANCHOR), (r.arrays["video"][pixel], off(SLIDER), off(ANCHOR))
    # Where the track is visible, Blender drew the anchor at its pixel.
    for k in np.flatnonzero(~occluded):
        x, y, _d = hand[k]
        assert r.arrays["segmentations"][k, int(y), int(x)] == ANCHOR


def _hull_mask(corners: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixels whose centre lies inside the convex hull of the 2-D ``corners``."""
    pts = sorted(map(tuple, corners))

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in points:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    poly = np.array(half(pts) + half(pts[::-1]))  # counter-clockwise (Andrew's monotone chain)
    gx, gy = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    inside = np.ones(gx.shape, bool)
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        inside &= (b[0] - a[0]) * (gy - a[1]) - (b[1] - a[1]) * (gx - a[0]) >= 0
    return inside


def _corners(scene: Scene, cube_id: int, k: int) -> np.ndarray:
    """The hand projections [8, 3] (x, y, depth) of a cube's corners at frame k."""
    cube = scene.cube(cube_id)
    rotation, centre = oracle.pose(cube, k / scene.fps)
    signs = [2 * np.array(s, float) - 1 for s in np.ndindex(2, 2, 2)]
    return np.array([oracle.project(scene, k, centre + rotation @ (cube.half * s)) for s in signs])


@needs_blender
def test_blender_draws_the_anchor_where_the_hand_projection_puts_it(render: Render) -> None:
    """Cycles' camera is the hand camera: in every frame where no nearer cube comes near it on
    screen, the anchor's silhouette in the object-index pass (sampled at pixel centres) is the
    set of pixel centres inside the hull of its hand-projected corners, to the pixel (a
    half-pixel slip, a flipped axis or another focal length would miss dozens)."""
    scene = render.scene
    checked = []
    for k in range(FRAMES):
        with_depth = _corners(scene, ANCHOR, k)
        corners = with_depth[:, :2]
        lo, hi = corners.min(axis=0) - 2, corners.max(axis=0) + 2
        near = False
        for cube in scene.cubes[1:]:
            other = _corners(scene, cube.id, k)
            overlaps = (other[:, :2].max(axis=0) >= lo).all() and (
                other[:, :2].min(axis=0) <= hi
            ).all()
            near |= bool(overlaps and other[:, 2].min() < with_depth[:, 2].max())
        if near or lo.min() < 0 or hi.max() > SIZE:
            continue
        hand = _hull_mask(corners, SIZE, SIZE)
        drawn = render.arrays["segmentations"][k] == ANCHOR
        # A pixel centre within the pass's 0.005 px filter of an edge may go either way.
        assert (hand != drawn).sum() <= 2, (k, int((hand != drawn).sum()), int(hand.sum()))
        checked.append(k)
    assert len(checked) >= 3, checked


@needs_blender
def test_every_rendered_track_agrees_with_the_oracle(render: Render) -> None:
    """Each track is the hand projection of one of the scene's surface points (1e-3 px, every
    frame), and its visibility is the oracle's wherever the oracle is sure."""
    scene = render.scene
    points = surface_points(scene)
    worlds = []
    for k in range(FRAMES):
        world = points.local.copy()
        normals = points.normals.copy()
        for cube in scene.cubes:
            sel = points.object_ids == cube.id
            rotation, centre = oracle.pose(cube, k / scene.fps)
            world[sel] = centre + (cube.half * points.local[sel]) @ rotation.T
            normals[sel] = points.normals[sel] @ rotation.T
        worlds.append((world, normals))
    hand = np.array(
        [[oracle.project(scene, k, p)[:2] for k in range(FRAMES)] for p in worlds[0][0]]
    )
    hand = np.array(
        [
            [oracle.project(scene, k, worlds[k][0][i])[:2] for k in range(FRAMES)]
            for i in range(len(points.object_ids))
        ]
    )
    target = render.arrays["target_points"]
    error = np.abs(target[:, None] - hand[None]).max(axis=(2, 3))  # [rows, points]
    match = error.argmin(axis=1)
    assert error[np.arange(len(target)), match].max() <= 1e-3
    assert len(set(match.tolist())) == len(target)  # one point each
    assert (render.arrays["point_object_ids"] == points.object_ids[match]).all()
    expect = oracle_visibility(
        scene,
        [w[0][match] for w in worlds],
        points.object_ids[match],
        [w[1][match] for w in worlds],
    )
    visible = ~render.arrays["occluded"]
    assert expect.sure.mean() > 0.6
    wrong = np.argwhere(expect.sure & (visible != expect.visible))
    assert len(wrong) == 0, wrong[:10]


# Run in the render Python: Blender's depth pass against the geometry, as JSON.
DEPTH_PROBE = """
import json, numpy as np
from tracklabel.render import blender
from tracklabel.render.scene import make_scene, surface_points
from tracklabel.render.tracks import track_points
scene = make_scene(5, 3, 96, 96)
rendered, _ = blender.render(scene, samples=1)
points = surface_points(scene)
tracks = track_points(scene, points, rendered.depth)
plane, euclid = [], []
for k in range(scene.num_frames):
    cam = scene.camera(k)
    pos, nrm = scene.world_points(points, k)
    for i in np.flatnonzero(tracks.visible[:, k]):
        x, y = tracks.xy[i, k]
        rd = float(rendered.depth[k, int(y), int(x)])
        ray = cam.ray(np.array([[np.floor(x) + 0.5, np.floor(y) + 0.5]]))[0]
        plane.append(rd - float(nrm[i] @ (pos[i] - cam.position)) / float(nrm[i] @ ray))
        euclid.append(rd - float(np.linalg.norm(pos[i] - cam.position)))
print(json.dumps({"plane": plane, "euclid": euclid}))
"""


@needs_blender
def test_cycles_depth_is_planar_and_taken_at_the_pixel_centre() -> None:
    """What tracks.py rests on: at a visible point's pixel, the depth pass holds the planar
    depth of the point's own face along the ray through the pixel's centre (not the distance
    to the camera, not from a jittered sample)."""
    python = _render_python()
    assert python is not None
    backend = Path(tracklabel.__file__).resolve().parents[1]
    done = subprocess.run(
        [python, "-c", DEPTH_PROBE],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(backend)},
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-3000:]
    probe = json.loads(done.stdout.strip().splitlines()[-1])
    plane, euclid = np.abs(probe["plane"]), np.abs(probe["euclid"])
    assert len(plane) > 100
    assert np.median(plane) < 1e-4 and (plane < 1e-3).mean() > 0.95, np.percentile(plane, [50, 95])
    assert np.median(euclid) > 0.05  # the distance to the camera is another number


@needs_blender
def test_rendered_scene_imports_as_gold(render: Render, cli_env: None, db: Database) -> None:
    result = CliRunner().invoke(
        cli.app, ["import-kubric", str(render.path), "--dataset", "rendered"]
    )
    assert result.exit_code == 0, result.stderr
    n = render.arrays["target_points"].shape[0]
    assert f"scene (id 1): {FRAMES} frames, {n} tracks" in result.stdout
    with db.session() as s:
        assert s.scalar(select(func.count()).select_from(GoldVideo)) == 1
        assert s.scalar(select(func.count()).select_from(GoldTrack)) == n
    assert "rendered 12 frames" in render.log
