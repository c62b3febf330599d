"""Dataset statistics on generated tracks with known motion, reappearance and occlusion."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tracklabel.metrics.stats import (
    VideoTracks,
    compute_dataset_stats,
    frame_to_start_displacement,
    render_stats_markdown,
)


def known_videos() -> list[VideoTracks]:
    t = 5
    # Video 1, 100×100: A moves +1 px/frame always visible; B sits still, visible 1,0,1,1,0.
    a = np.stack([10.0 + np.arange(t), np.full(t, 20.0)], axis=1)
    b = np.full((t, 2), 50.0)
    v1 = VideoTracks(
        name="v1",
        tracks=np.stack([a, b]),
        visible=np.array([[1] * 5, [1, 0, 1, 1, 0]], bool),
        width=100,
        height=100,
        kinds=["gradient", "background"],
        object_ids=[4, None],
    )
    # Video 2, 200×100, 4 frames: C moves 10 px/frame in x; masks give two objects.
    c = np.stack([10.0 * np.arange(4), np.full(4, 5.0)], axis=1)
    mask = np.zeros((100, 200), np.uint8)
    mask[0:10, 0:10] = 1
    mask[5:15, 5:15] = 2
    v2 = VideoTracks(
        name="v2",
        tracks=c[None],
        visible=np.ones((1, 4), bool),
        width=200,
        height=100,
        kinds=["random"],
        masks=iter([mask, np.zeros_like(mask)]),
    )
    return [v1, v2]


def test_known_statistics():
    s = compute_dataset_stats(known_videos())
    assert (s.num_videos, s.num_tracks, s.total_frames) == (2, 3, 9)
    assert s.mean_track_duration == pytest.approx((5 + 5 + 4) / 3)
    assert s.reappearance_mean == pytest.approx(1 / 3)  # only B reappears, once
    assert s.occlusion_rate_mean == pytest.approx(40 / 3)  # B is hidden 2 of 5 frames
    # Frame-to-frame: A 1 px (0.707 % of 141.4), B 0 (its only visible pair is still), C 10 px
    # of a 223.6 px diagonal (4.47 %): A and B are static, C is not.
    assert s.static_share == pytest.approx(200 / 3)
    f2f = s.frame_to_frame
    assert f2f is not None
    assert f2f.pixels_mean == pytest.approx(11 / 3)
    assert f2f.pixels_std == pytest.approx(np.std([1.0, 0.0, 10.0]))
    norm = [100 / math.hypot(100, 100), 0.0, 1000 / math.hypot(200, 100)]
    assert f2f.normalised_mean == pytest.approx(np.mean(norm))
    # Frame-to-start: A 1, 2, 3, 4 → 2.5; B 0; C 10, 20, 30 → 20.
    f2s = s.frame_to_start
    assert f2s is not None and f2s.pixels_mean == pytest.approx((2.5 + 0 + 20) / 3)
    # At 256×256: A 2.56/362 = 0.707 %, B 0, C 12.8/362 = 3.54 %.
    assert s.motion_buckets == pytest.approx(
        {"[0,0.5)": 100 / 3, "[0.5,1.5)": 100 / 3, "[1.5,5)": 100 / 3, "[5,100]": 0.0}
    )
    # Objects: v1 from its ids (one object), v2 from its masks (two).
    assert s.objects_per_video == pytest.approx(1.5)
    assert s.objects_source == "masks+object_ids"
    # BOR of v2: boxes 100 px each, overlap 5×5 = 25, union 175; the empty frame is skipped.
    assert s.bor is not None and s.bor.videos == 1
    assert s.bor.video_mean == pytest.approx(25 / 175) and s.bor.video_std == 0.0
    assert s.bor.object_mean == pytest.approx(0.25)
    assert s.tracks_per_kind == {"gradient": 1, "background": 1, "random": 1}


def test_frame_to_start_starts_at_first_visible_frame():
    track = np.array([[[99.0, 99.0], [0.0, 0.0], [3.0, 4.0], [50.0, 50.0]]])
    visible = np.array([[False, True, True, False]])
    assert frame_to_start_displacement(track, visible).tolist() == [5.0]


def test_json_and_markdown():
    s = compute_dataset_stats(known_videos())
    data = json.loads(json.dumps(s.to_json_dict()))
    assert data["num_tracks"] == 3 and data["bor"]["videos"] == 1
    assert set(data["frame_to_frame"]) == {
        "normalised_mean",
        "normalised_std",
        "pixels_mean",
        "pixels_std",
    }
    md = render_stats_markdown(s, title="tiny")
    assert "| tiny | 3 | 66.7% | 0.33 | 1.5 | 4.7 | 2 | 13.3% | 9 |" in md
    assert "| tiny | 0.14 | 0.00 | 0.25 | 0.00 | 1.50 |" in md


def test_empty_dataset():
    s = compute_dataset_stats([])
    assert s.num_tracks == 0 and s.static_share is None and s.frame_to_frame is None
    assert s.motion_buckets["[0,0.5)"] is None
    assert "–" in render_stats_markdown(s)
