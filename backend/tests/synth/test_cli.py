"""`tracklabel synth OUT --seed S --frames T --size WxH`."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
from typer.testing import CliRunner

from tracklabel import cli
from tracklabel.synth import load_kubric_npz, read_frame_stamp


def test_synth_writes_frames_masks_and_ground_truth(tmp_path: Path) -> None:
    out = tmp_path / "clip"
    r = CliRunner().invoke(
        cli.app,
        ["synth", str(out), "--seed", "3", "--frames", "10", "--size", "160x128", "--stamp"],
    )
    assert r.exit_code == 0, r.output
    assert sorted(int(p.stem) for p in (out / "frames").glob("*.png")) == list(range(10))
    assert sorted(int(p.stem) for p in (out / "masks").glob("*.png")) == list(range(10))
    frame7 = cv2.cvtColor(cv2.imread(str(out / "frames" / "7.png")), cv2.COLOR_BGR2RGB)
    assert frame7.shape == (128, 160, 3) and read_frame_stamp(frame7) == 7
    data = load_kubric_npz(out / "clip.npz")
    n = data["target_points"].shape[0]
    assert data["video"].shape == (10, 128, 160, 3)
    assert data["target_points"].shape == (n, 10, 2) and data["occluded"].shape == (n, 10)
    assert data["query_points"].shape == (n, 3)
    meta = json.loads((out / "meta.json").read_text())
    assert (meta["seed"], meta["num_frames"], meta["width"], meta["height"]) == (3, 10, 160, 128)
    assert np.isfinite(data["target_points"]).all()


def test_synth_refuses_a_bad_size(tmp_path: Path) -> None:
    r = CliRunner().invoke(cli.app, ["synth", str(tmp_path / "x"), "--size", "big"])
    assert r.exit_code == 1 and "--size must look like 640x480" in r.stderr
