"""The ground truth is exact: checked against an independent re-derivation (oracle.py)."""

from __future__ import annotations

from typing import Any

import cv2
import numpy as np
from hypothesis import given, settings

from tests.synth import oracle
from tests.synth.conftest import video_args
from tracklabel.synth import SynthVideo, generate, render_frame
from tracklabel.synth.motion import MIN_OBJECT_SCALE


def visible_samples(video: SynthVideo) -> tuple[np.ndarray, np.ndarray]:
    n, t = np.nonzero(~video.occluded)
    return n, t


def check_visible_points_show_their_texel(video: SynthVideo) -> None:
    n, t = visible_samples(video)
    assert len(n) > 0
    rows, cols = oracle.pixel_of(video.target_points[n, t])
    centres = np.stack([cols + 0.5, rows + 0.5], axis=1)
    for object_id in np.unique(video.point_object_ids):
        sel = video.point_object_ids[n] == object_id
        layer = video.scene.layer(int(object_id))
        uv = oracle.to_texture(layer, t[sel], centres[sel])
        texel = np.floor(uv[:, ::-1]).astype(np.int64)
        expected = video.point_texels[n[sel]]
        # Exact identity, not a tolerance: the pixel centre lands inside the point's own texel.
        np.testing.assert_array_equal(texel, expected)
        # ... and by the margin motion.py proves: at most 0.5 * sqrt(2) / scale from its centre.
        scale = np.sqrt(np.abs(np.linalg.det(layer.poses[t[sel], :, :2])))
        offset = np.abs(uv - (expected[:, ::-1] + 0.5)).max(axis=1)
        assert np.all(offset <= 0.5 * np.sqrt(2.0) / scale + 1e-3)
        colours = video.frames[t[sel], rows[sel], cols[sel]]
        np.testing.assert_array_equal(colours, layer.texture[expected[:, 0], expected[:, 1]])
        np.testing.assert_array_equal(video.masks[t[sel], rows[sel], cols[sel]], object_id)


def check_tracks_are_texel_centres_mapped_forward(video: SynthVideo) -> None:
    for n in range(len(video.point_object_ids)):
        layer = video.scene.layer(int(video.point_object_ids[n]))
        centre = video.point_texels[n, ::-1].astype(np.float64) + 0.5
        expected = np.einsum("tij,j->ti", layer.poses[:, :, :2], centre) + layer.poses[:, :, 2]
        np.testing.assert_allclose(video.target_points[n], expected, rtol=0, atol=1e-3)


def check_occlusion_follows_depth_order(video: SynthVideo) -> None:
    num_points, num_frames = video.occluded.shape
    grid = np.meshgrid(np.arange(num_points), np.arange(num_frames), indexing="ij")
    n, t = grid[0].ravel(), grid[1].ravel()
    points = video.target_points[n, t]
    rows, cols = oracle.pixel_of(points)
    inside = oracle.in_frame(points, video.width, video.height)
    front = oracle.front_object(video.scene, t, np.stack([cols + 0.5, rows + 0.5], axis=1))
    own = video.point_object_ids[n]
    visible = inside & (front == own) & ~oracle.under_stamp(video.scene, rows, cols)
    np.testing.assert_array_equal(video.occluded[n, t], ~visible)


def check_masks_are_front_most_objects(video: SynthVideo, stride: int = 1) -> None:
    rows, cols = np.mgrid[0 : video.height : stride, 0 : video.width : stride]
    centres = np.stack([cols.ravel() + 0.5, rows.ravel() + 0.5], axis=1)
    stamp = oracle.under_stamp(video.scene, rows, cols)
    for t in range(video.num_frames):
        front = oracle.front_object(video.scene, np.full(rows.size, t), centres).reshape(rows.shape)
        front[stamp] = 0
        np.testing.assert_array_equal(video.masks[t, ::stride, ::stride], front)


def check_frames_show_the_texels_of_the_mask(video: SynthVideo) -> None:
    stamp = oracle.under_stamp(video.scene, *np.mgrid[0 : video.height, 0 : video.width])
    for t in range(video.num_frames):
        rendered = render_frame(video.scene, t)
        np.testing.assert_array_equal(rendered.rgb, video.frames[t])
        np.testing.assert_array_equal(rendered.mask, video.masks[t])
        for object_id in range(video.num_objects + 1):
            sel = (video.masks[t] == object_id) & ~stamp
            shown = rendered.texel[sel]
            texture = video.scene.layer(object_id).texture
            np.testing.assert_array_equal(video.frames[t][sel], texture[shown[:, 0], shown[:, 1]])


@settings(max_examples=12, deadline=None)
@given(video_args)
def test_ground_truth_is_exact(args: dict[str, Any]) -> None:
    video = generate(**args)
    check_visible_points_show_their_texel(video)
    check_tracks_are_texel_centres_mapped_forward(video)
    check_occlusion_follows_depth_order(video)
    check_masks_are_front_most_objects(video)
    check_frames_show_the_texels_of_the_mask(video)


def test_ground_truth_is_exact_at_demo_size(demo_video: SynthVideo) -> None:
    check_visible_points_show_their_texel(demo_video)
    check_tracks_are_texel_centres_mapped_forward(demo_video)
    check_occlusion_follows_depth_order(demo_video)


def test_ground_truth_is_exact_at_1080p() -> None:
    video = generate(11, 2, 1920, 1080, num_objects=4, stamp=True)
    check_visible_points_show_their_texel(video)
    check_occlusion_follows_depth_order(video)
    check_masks_are_front_most_objects(video, stride=5)


def test_object_scales_keep_nearest_sampling_unambiguous(demo_video: SynthVideo) -> None:
    linear = demo_video.poses[:, :, :, :2]
    scale = np.sqrt(np.linalg.det(linear))
    assert scale.min() >= MIN_OBJECT_SCALE > np.sqrt(2.0)
    # Similarity transforms: rotation times isotropic scale, no shear or mirror.
    gram = linear @ np.swapaxes(linear, -1, -2)
    np.testing.assert_allclose(gram, scale[..., None, None] ** 2 * np.eye(2), atol=1e-9)


def test_query_points_are_first_visible_frames(demo_video: SynthVideo) -> None:
    q = demo_video.query_points
    t = q[:, 0].astype(int)
    np.testing.assert_array_equal(q[:, 0], t)
    np.testing.assert_array_equal(t, np.argmax(~demo_video.occluded, axis=1))
    assert not demo_video.occluded[np.arange(len(t)), t].any()
    np.testing.assert_array_equal(q[:, 1:], demo_video.target_points[np.arange(len(t)), t, ::-1])


def test_textures_have_real_gradients(small_video: SynthVideo) -> None:
    gray = cv2.cvtColor(small_video.frames[0], cv2.COLOR_RGB2GRAY).astype(np.float32)
    magnitude = np.hypot(cv2.Sobel(gray, cv2.CV_32F, 1, 0), cv2.Sobel(gray, cv2.CV_32F, 0, 1))
    kernel = np.ones((7, 7), np.uint8)
    for object_id in range(small_video.num_objects + 1):
        region = (small_video.masks[0] == object_id).astype(np.uint8)
        core = cv2.erode(region, kernel, borderType=cv2.BORDER_CONSTANT, borderValue=0) > 0
        if core.sum() < 50:
            continue
        assert (magnitude[core] > 20).mean() > 0.5, f"object {object_id} looks flat"
