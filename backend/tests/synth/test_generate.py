"""Shapes, determinism, argument checks and the motion the scene promises."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.synth import oracle
from tests.synth.conftest import video_args
from tracklabel.synth import SynthVideo, generate
from tracklabel.synth.motion import BACKGROUND_SCALE, MAX_OBJECT_SCALE


def pose_parameters(poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    scale = np.sqrt(np.linalg.det(poses[..., :2]))
    angle = np.unwrap(np.arctan2(poses[..., 1, 0], poses[..., 0, 0]), axis=-1)
    return scale, angle


def footprint_outside(video: SynthVideo, object_id: int, t: int) -> bool:
    """Every texel of the silhouette, corners included, maps outside the frame."""
    layer = video.scene.layer(object_id)
    rows, cols = np.nonzero(layer.alpha)
    corners = np.concatenate(
        [np.stack([cols + dx, rows + dy], axis=1) for dx in (0, 1) for dy in (0, 1)]
    ).astype(np.float64)
    image = corners @ layer.poses[t, :, :2].T + layer.poses[t, :, 2]
    x, y = image[:, 0], image[:, 1]
    return bool(
        np.all(x <= 0) or np.all(x >= video.width) or np.all(y <= 0) or np.all(y >= video.height)
    )


def test_arrays_follow_the_kubric_layout(small_video: SynthVideo) -> None:
    v = small_video
    n = 3 * 32 + 16
    assert v.frames.shape == (24, 120, 160, 3) and v.frames.dtype == np.uint8
    assert v.masks.shape == (24, 120, 160) and v.masks.dtype == np.uint8
    assert v.target_points.shape == (n, 24, 2) and v.target_points.dtype == np.float32
    assert v.occluded.shape == (n, 24) and v.occluded.dtype == np.bool_
    assert v.query_points.shape == (n, 3) and v.query_points.dtype == np.float32
    assert v.point_object_ids.shape == (n,)
    assert v.poses.shape == (3, 24, 2, 3)
    np.testing.assert_array_equal(np.bincount(v.point_object_ids), [16, 32, 32, 32])
    # Objects in id order, background last (the ITTO export order).
    assert np.all(np.diff(np.where(v.point_object_ids == 0, 99, v.point_object_ids)) >= 0)
    assert set(np.unique(v.masks)) <= {0, 1, 2, 3}
    assert v.seed == 5 and v.fps == 12.0


def test_same_seed_same_video_other_seed_other_video() -> None:
    a, b = generate(9, 6, 96, 80), generate(9, 6, 96, 80)
    for field in ("frames", "masks", "target_points", "occluded", "query_points"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    c = generate(10, 6, 96, 80)
    assert not np.array_equal(a.frames, c.frames)


def test_stamp_changes_only_its_corner() -> None:
    plain, stamped = generate(4, 5, 128, 96), generate(4, 5, 128, 96, stamp=True)
    x0, y0, x1, y1 = stamped.stamp_rect or (0, 0, 0, 0)
    assert (x1, y1) == (48, 48)
    outside = np.ones((96, 128), bool)
    outside[y0:y1, x0:x1] = False
    np.testing.assert_array_equal(plain.frames[:, outside], stamped.frames[:, outside])
    np.testing.assert_array_equal(plain.masks[:, outside], stamped.masks[:, outside])
    assert not stamped.masks[:, y0:y1, x0:x1].any()


@settings(max_examples=10, deadline=None)
@given(video_args.filter(lambda a: a["num_objects"] >= 1 and a["num_frames"] >= 12))
def test_an_object_leaves_the_frame_and_comes_back(args: dict[str, Any]) -> None:
    video = generate(**args)
    last = video.num_frames - 1
    leavers = [
        i
        for i in range(1, video.num_objects + 1)
        if not footprint_outside(video, i, 0)
        and not footprint_outside(video, i, last)
        and any(footprint_outside(video, i, t) for t in range(1, last))
    ]
    assert leavers
    for i in leavers:
        gone = [t for t in range(video.num_frames) if footprint_outside(video, i, t)]
        assert not (video.masks[gone] == i).any()
        assert video.occluded[video.point_object_ids == i][:, gone].all()


def overlap_promised(args: dict[str, Any]) -> bool:
    # On frames under 144 px the stamp (48 px) can cover the centre, where the objects meet.
    small = min(args["width"], args["height"]) < 144
    return args["num_objects"] >= 2 and args["num_frames"] >= 12 and not (args["stamp"] and small)


@settings(max_examples=10, deadline=None)
@given(video_args.filter(overlap_promised))
def test_objects_occlude_each_other(args: dict[str, Any]) -> None:
    video = generate(**args)
    points = video.target_points
    rows, cols = oracle.pixel_of(points)
    in_view = oracle.in_frame(points, video.width, video.height)
    in_view &= ~oracle.under_stamp(video.scene, rows, cols)
    hidden = video.occluded & in_view & (video.point_object_ids > 0)[:, None]
    assert hidden.any(), "no object point is ever behind another object"


def test_objects_rotate_scale_and_translate(demo_video: SynthVideo) -> None:
    scale, angle = pose_parameters(demo_video.poses)
    centre = demo_video.poses[..., 2]
    assert np.all(scale.max(axis=1) / scale.min(axis=1) > 1.1)
    assert np.all(np.ptp(angle, axis=1) > np.pi / 4)
    assert np.all(np.ptp(centre, axis=1).max(axis=1) > 100)
    assert scale.max() <= MAX_OBJECT_SCALE + 1e-9
    # Smooth: no jumps in angle or scale between consecutive frames.
    assert np.abs(np.diff(angle, axis=1)).max() < 0.15
    assert np.abs(np.diff(scale, axis=1)).max() < 0.05


def test_background_pans_slowly(demo_video: SynthVideo) -> None:
    poses = demo_video.scene.background.poses
    np.testing.assert_array_equal(
        poses[:, :, :2], np.broadcast_to(BACKGROUND_SCALE * np.eye(2), (96, 2, 2))
    )
    step = np.linalg.norm(np.diff(poses[:, :, 2], axis=0), axis=1)
    assert step.min() >= 0.25 - 1e-9 and step.max() <= 0.8 + 1e-9
    np.testing.assert_allclose(step, step[0])


def test_zero_objects_gives_a_background_only_video() -> None:
    video = generate(1, 4, 64, 64, num_objects=0, background_points=5)
    assert not video.masks.any()
    assert video.target_points.shape == (5, 4, 2)
    assert np.all(video.point_object_ids == 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"seed": -1}, "seed must be in"),
        ({"seed": 1.5}, "seed must be an integer"),
        ({"num_frames": 0}, "num_frames must be in 1..500"),
        ({"num_frames": 501}, "num_frames must be in 1..500"),
        ({"width": 63}, "width must be in 64..4096"),
        ({"height": True}, "height must be an integer"),
        ({"num_objects": 21}, "num_objects must be in 0..20"),
        ({"points_per_object": -1}, "points_per_object must be in"),
        ({"num_objects": 0, "background_points": 0}, "no points requested"),
        ({"fps": 0}, r"fps must be in \(0, 240\]"),
        ({"fps": float("nan")}, "fps must be a finite number"),
    ],
)
def test_bad_arguments_are_refused(kwargs: dict[str, object], message: str) -> None:
    args: dict[str, object] = {"seed": 0, "num_frames": 4, "width": 64, "height": 64, **kwargs}
    with pytest.raises(ValueError, match=message):
        generate(**args)  # type: ignore[arg-type]


@settings(max_examples=5, deadline=None)
@given(st.integers(0, 2**32))
def test_every_point_is_visible_somewhere(seed: int) -> None:
    video = generate(seed, 8, 96, 96, num_objects=3, stamp=True)
    assert not video.occluded.all(axis=1).any()
    # "up to" 32 per object: in a crowded 96 px frame an object may hide almost throughout
    assert 16 <= video.target_points.shape[0] <= 3 * 32 + 16
