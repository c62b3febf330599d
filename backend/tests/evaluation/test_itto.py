"""Reading the ITTO ground-truth layout, prediction files and masks; stats on a file tree."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from tests.evaluation.itto_tree import write_prediction, write_video
from tracklabel.evaluation.command import EXIT_OK, stats_command, stats_from_itto_root
from tracklabel.evaluation.itto import (
    IttoFormatError,
    iter_masks,
    load_itto_ground_truth,
    load_itto_video,
    sorted_frame_files,
)
from tracklabel.evaluation.predictions import PredictionError, load_prediction


def simple(n=3, t=6) -> tuple[np.ndarray, np.ndarray]:
    tracks = np.arange(n * t * 2, dtype=np.float64).reshape(n, t, 2)
    return tracks, np.ones((n, t), bool)


def test_query_frames_without_sidecar(tmp_path):
    tracks, vis = simple(4)
    vis[1, :2] = False
    vis[3] = False
    write_video(
        tmp_path,
        "v",
        tracks,
        vis,
        ["gradient", "random", "random", "background"],
        width=64,
        height=32,
        query_frames=[3, None, None, None],
        sidecar=False,
    )
    # A second marker on track 2 makes column 3 ambiguous: fall back to the first visible frame.
    path = tmp_path / "annotations" / "v" / "v_random.npy"
    data = np.load(path)
    data[1, [1, 4], 3] = 1.0
    np.save(path, data)
    video = load_itto_video(tmp_path, "v")
    assert video.query_frames.tolist() == [3, 2, 0, 0]
    assert video.kinds == ("gradient", "random", "random", "background")
    assert video.object_ids.tolist() == [-1] * 4 and not video.has_sidecar
    assert (video.width, video.height) == (64, 32)
    np.testing.assert_array_equal(video.tracks, tracks)


def test_sidecar_gives_kinds_objects_and_query_frames(tmp_path):
    tracks, vis = simple(3)
    write_video(
        tmp_path,
        "v",
        tracks,
        vis,
        ["gradient", "manual", "background"],
        width=64,
        height=32,
        object_ids=[7, 7, None],
        query_frames=[0, 4, 2],
    )
    video = load_itto_video(tmp_path, "v")
    assert video.kinds == ("gradient", "manual", "background")
    assert video.object_ids.tolist() == [7, 7, -1]
    assert video.query_frames.tolist() == [0, 4, 2]


def test_frame_size_sources(tmp_path):
    tracks, vis = simple(1)
    write_video(tmp_path, "meta", tracks, vis, ["random"], width=10, height=20, sidecar=False)
    write_video(tmp_path, "side", tracks, vis, ["random"], width=30, height=40, metadata=False)
    write_video(
        tmp_path, "img", tracks, vis, ["random"], width=0, height=0, sidecar=False, metadata=False
    )
    frames = tmp_path / "frames" / "img"
    frames.mkdir(parents=True)
    cv2.imwrite(str(frames / "0.jpg"), np.zeros((24, 48, 3), np.uint8))
    write_video(
        tmp_path, "none", tracks, vis, ["random"], width=0, height=0, sidecar=False, metadata=False
    )
    gt = load_itto_ground_truth(tmp_path)
    sizes = {v.name: (v.width, v.height) for v in gt.videos}
    assert sizes == {"meta": (10, 20), "side": (30, 40), "img": (48, 24)}
    assert gt.errors == [
        "none: frame size unknown (no metadata/none.json, no sidecar size, no frames)"
    ]


def test_broken_videos_are_collected(tmp_path):
    tracks, vis = simple(2)
    write_video(tmp_path, "nan", tracks, vis, ["gradient", "random"], width=8, height=8)
    path = tmp_path / "annotations" / "nan" / "nan_random.npy"
    data = np.load(path)
    data[0, 1, 0] = np.inf
    np.save(path, data)
    write_video(tmp_path, "count", tracks, vis, ["gradient", "random"], width=8, height=8)
    side = tmp_path / "annotations" / "count" / "count_tracks.json"
    doc = json.loads(side.read_text())
    doc["tracks"].pop()
    side.write_text(json.dumps(doc))
    write_video(tmp_path, "frames", tracks, vis, ["gradient", "random"], width=8, height=8)
    np.save(tmp_path / "annotations" / "frames" / "frames_random.npy", np.zeros((1, 5, 4)))
    (tmp_path / "annotations" / "empty").mkdir()
    write_video(tmp_path, "good", tracks, vis, ["gradient", "random"], width=8, height=8)
    gt = load_itto_ground_truth(tmp_path)
    assert [v.name for v in gt.videos] == ["good"]
    assert gt.errors == [
        "count: sidecar lists 1 tracks, the .npy files hold 2",
        "empty: no empty_{gradient,random,background}.npy files",
        "frames: the kind files disagree on the frame count {5, 6}",
        "nan: nan_random.npy contains 1 NaN/inf values",
    ]
    with pytest.raises(IttoFormatError, match="annotations"):
        load_itto_ground_truth(tmp_path / "missing")


def test_sorted_frame_files(tmp_path):
    for name in ("10.png", "9.png", "0.png", "x.png", "3.txt"):
        (tmp_path / name).write_bytes(b"")
    assert [p.name for p in sorted_frame_files(tmp_path, (".png",))] == ["0.png", "9.png", "10.png"]


def test_prediction_flags(tmp_path):
    tracks = np.zeros((2, 3, 2))
    vis = np.array([[0.5, 0.51, 1.0], [0.0, 0.2, 0.7]])
    write_prediction(tmp_path, "f", tracks, visibility=vis)
    assert load_prediction(tmp_path, "f", 2, 3).occluded.tolist() == [
        [True, False, False],
        [True, True, False],
    ]
    assert load_prediction(tmp_path, "f", 2, 3, vis_threshold=0.6).occluded[1, 2] == np.False_
    write_prediction(tmp_path, "i", tracks, occluded=np.array([[0, 1, 0], [1, 1, 0]], np.uint8))
    assert load_prediction(tmp_path, "i", 2, 3).occluded.tolist() == [
        [False, True, False],
        [True, True, False],
    ]
    both = {"visibility": np.ones((2, 3), bool), "occluded": np.ones((2, 3), bool)}
    write_prediction(tmp_path, "both", tracks, **both)
    assert not load_prediction(tmp_path, "both", 2, 3).occluded.any()


@pytest.mark.parametrize(
    ("arrays", "message"),
    [
        ({"tracks": np.zeros((2, 3, 2))}, "neither 'visibility' nor 'occluded'"),
        ({"visibility": np.ones((2, 3))}, "no 'tracks' array"),
        ({"tracks": np.zeros((2, 3, 3)), "occluded": np.ones((2, 3), bool)}, "'tracks' has shape"),
        (
            {"tracks": np.zeros((2, 3, 2)), "occluded": np.ones((3, 2), bool)},
            "'occluded' has shape",
        ),
        ({"tracks": np.zeros((2, 3, 2)), "occluded": np.full((2, 3), 2)}, "expected bool"),
        ({"tracks": np.zeros((2, 3, 2)), "visibility": np.full((2, 3), np.nan)}, "NaN"),
        ({"tracks": np.full((2, 3, 2), "a"), "occluded": np.ones((2, 3), bool)}, "dtype"),
    ],
)
def test_prediction_errors(tmp_path, arrays, message):
    np.savez(tmp_path / "v.npz", **arrays)
    with pytest.raises(PredictionError, match=message):
        load_prediction(tmp_path, "v", 2, 3)


def test_unreadable_prediction(tmp_path):
    (tmp_path / "v.npz").write_bytes(b"not a zip")
    with pytest.raises(PredictionError, match=r"v: cannot read v\.npz"):
        load_prediction(tmp_path, "v", 2, 3)


def test_masks_and_stats_from_tree(tmp_path, capsys):
    tracks, vis = simple(2, t=2)
    write_video(
        tmp_path, "v", tracks, vis, ["gradient", "random"], width=8, height=8, object_ids=[1, 2]
    )
    masks = tmp_path / "masks" / "v"
    masks.mkdir(parents=True)
    gray = np.zeros((8, 8), np.uint8)
    gray[0:4, 0:4], gray[2:6, 2:6] = 1, 2
    cv2.imwrite(str(masks / "0.png"), gray)
    colour = np.zeros((8, 8, 3), np.uint8)
    colour[0:2, 0:2] = (0, 0, 128)  # a palette-style colour mask: one object, no overlap
    cv2.imwrite(str(masks / "1.png"), colour)
    decoded = list(iter_masks(tmp_path, "v") or [])
    assert np.unique(decoded[0]).tolist() == [0, 1, 2]
    assert np.unique(decoded[1]).tolist() == [0, 128 << 16]
    assert iter_masks(tmp_path, "other") is None
    stats = stats_from_itto_root(tmp_path)
    assert stats.num_tracks == 2 and stats.objects_source == "masks"
    assert stats.objects_per_video == 3.0  # labels 1, 2 and the colour
    assert stats.bor is not None
    # Frame 0: boxes 16 px each, overlap 2×2 → 4/28; frame 1: a single object → 0.
    assert stats.bor.video_mean == pytest.approx((4 / 28 + 0) / 2)
    assert stats.bor.object_mean == pytest.approx((0.25 + 0.25 + 0) / 3)
    assert stats_command(tmp_path, "json") == EXIT_OK
    assert json.loads(capsys.readouterr().out)["bor"]["videos"] == 1
    assert stats_command(tmp_path, "md") == EXIT_OK
    assert "## Object complexity (Table 2)" in capsys.readouterr().out
    assert stats_command(tmp_path, "csv") == 2


def test_stats_command_reports_skipped_videos(tmp_path, capsys):
    tracks, vis = simple(1)
    write_video(tmp_path, "ok", tracks, vis, ["random"], width=8, height=8)
    (tmp_path / "annotations" / "bad").mkdir()
    assert stats_command(Path(tmp_path), "md") == 1
    assert "### Skipped videos" in capsys.readouterr().out


def test_sidecar_rows_must_follow_the_concatenated_order(tmp_path):
    tracks, vis = simple(2)
    write_video(tmp_path, "v", tracks, vis, ["gradient", "random"], width=8, height=8)
    side = tmp_path / "annotations" / "v" / "v_tracks.json"
    doc = json.loads(side.read_text())
    doc["tracks"].reverse()
    side.write_text(json.dumps(doc))
    with pytest.raises(IttoFormatError, match="sidecar track 0 says random row 0"):
        load_itto_video(tmp_path, "v")
