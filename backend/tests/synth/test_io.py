"""Files on disk: PNG frames and masks, the Kubric .npz, meta.json, and the Kubric loader."""

from __future__ import annotations

import json
import pickle
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pytest

from tracklabel.synth import (
    GENERATOR_VERSION,
    SynthVideo,
    generate,
    load_kubric_npz,
    write_synthetic,
)


def test_written_files_hold_the_video(small_video: SynthVideo, tmp_path: Path) -> None:
    paths = write_synthetic(small_video, tmp_path / "out", name="gold")
    stems = sorted(int(p.stem) for p in paths.frames_dir.glob("*.png"))
    assert stems == list(range(24))
    assert sorted(int(p.stem) for p in paths.masks_dir.glob("*.png")) == stems
    for t in (0, 9, 23):
        frame = cv2.imread(str(paths.frames_dir / f"{t}.png"), cv2.IMREAD_COLOR)
        assert frame is not None
        np.testing.assert_array_equal(frame[..., ::-1], small_video.frames[t])
        mask = cv2.imread(str(paths.masks_dir / f"{t}.png"), cv2.IMREAD_UNCHANGED)
        assert mask is not None
        assert mask.dtype == np.uint8 and mask.ndim == 2
        np.testing.assert_array_equal(mask, small_video.masks[t])

    assert paths.npz == tmp_path / "out" / "gold.npz"
    with np.load(paths.npz) as npz:
        assert set(npz.files) == {
            "video",
            "target_points",
            "occluded",
            "query_points",
            "point_object_ids",
        }
        np.testing.assert_array_equal(npz["video"], small_video.frames)
        np.testing.assert_array_equal(npz["query_points"], small_video.query_points)

    meta = json.loads(paths.meta.read_text())
    assert meta == {
        "seed": 5,
        "generator_version": GENERATOR_VERSION,
        "fps": 12.0,
        "width": 160,
        "height": 120,
        "num_frames": 24,
        "num_objects": 3,
        "num_points": 112,
        "stamp": False,
    }


def test_loader_reads_what_the_writer_wrote(small_video: SynthVideo, tmp_path: Path) -> None:
    paths = write_synthetic(small_video, tmp_path)
    data = load_kubric_npz(paths.npz)
    np.testing.assert_array_equal(data["video"], small_video.frames)
    np.testing.assert_array_equal(data["target_points"], small_video.target_points)
    np.testing.assert_array_equal(data["occluded"], small_video.occluded)
    np.testing.assert_array_equal(data["query_points"], small_video.query_points)
    np.testing.assert_array_equal(data["point_object_ids"], small_video.point_object_ids)


def test_loader_reads_a_pickle_with_a_float_video(small_video: SynthVideo, tmp_path: Path) -> None:
    path = tmp_path / "kubric.pkl"
    payload = {
        "video": small_video.frames.astype(np.float32) / 127.5 - 1.0,
        "target_points": small_video.target_points,
        "occluded": small_video.occluded,
        "query_points": small_video.query_points,
    }
    path.write_bytes(pickle.dumps(payload, protocol=4))
    data = load_kubric_npz(path)
    assert data["video"].dtype == np.uint8
    np.testing.assert_array_equal(data["video"], small_video.frames)
    assert "point_object_ids" not in data


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"query_points": None}, "missing Kubric key"),
        ({"occluded": np.zeros((3, 2), bool)}, r"occluded must be \[4, 5\]"),
        ({"query_points": np.zeros((4, 2), np.float32)}, r"query_points must be \[4, 3\]"),
        ({"video": np.full((5, 8, 8, 3), 3.0, np.float32)}, r"float video must hold values in"),
        ({"target_points": np.zeros((4, 6, 2), np.float32)}, r"target_points must be \[N, 5, 2\]"),
    ],
)
def test_loader_names_what_is_wrong(
    tmp_path: Path, change: dict[str, np.ndarray | None], message: str
) -> None:
    arrays: dict[str, np.ndarray | None] = {
        "video": np.zeros((5, 8, 8, 3), np.uint8),
        "target_points": np.zeros((4, 5, 2), np.float32),
        "occluded": np.zeros((4, 5), bool),
        "query_points": np.zeros((4, 3), np.float32),
        **change,
    }
    path = tmp_path / "bad.npz"
    savez: Any = np.savez  # numpy's stub types **kwds as its own keyword arguments
    savez(path, **{k: v for k, v in arrays.items() if v is not None})
    with pytest.raises(ValueError, match=message):
        load_kubric_npz(path)


def test_a_pickle_that_is_not_a_dict_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "list.pkl"
    path.write_bytes(pickle.dumps([1, 2, 3]))
    with pytest.raises(ValueError, match="expected a pickled dict"):
        load_kubric_npz(path)


@pytest.mark.parametrize("name", ["", "../x", "a/b", ".hidden"])
def test_unsafe_names_are_refused(small_video: SynthVideo, tmp_path: Path, name: str) -> None:
    with pytest.raises(ValueError, match="plain file name"):
        write_synthetic(small_video, tmp_path, name=name)


def test_writing_over_a_longer_video_leaves_no_stale_frames(tmp_path: Path) -> None:
    write_synthetic(generate(1, 6, 64, 64), tmp_path)
    paths = write_synthetic(generate(1, 3, 64, 64), tmp_path)
    for folder in (paths.frames_dir, paths.masks_dir):
        assert sorted(p.name for p in folder.iterdir()) == ["0.png", "1.png", "2.png"]
