"""End to end: a tiny ITTO tree and prediction directories through ``evaluate_command``."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from tests.evaluation.itto_tree import write_prediction, write_video
from tracklabel.evaluation.command import EXIT_OK, EXIT_PARTIAL, EXIT_USAGE, evaluate_command
from tracklabel.metrics.partitions import PARTITIONS
from tracklabel.metrics.tapvid import compute_tapvid_metrics, rescale_points

ALPHA_T, BETA_T = 10, 8


def alpha() -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(ALPHA_T, dtype=np.float64)
    moving = np.stack([20 + 3 * t, np.full(ALPHA_T, 20.0)], axis=1)
    tracks = np.stack(
        [
            moving,
            moving + np.array([20.0, 0.0]),
            np.full((ALPHA_T, 2), 100.0),
            np.full((ALPHA_T, 2), 200.0),
        ]
    )
    visible = np.ones((4, ALPHA_T), bool)
    visible[1, 4:6] = False  # one reappearance
    visible[2, [2, 4, 6]] = False  # three reappearances
    return tracks, visible


def beta() -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(BETA_T, dtype=np.float64)
    tracks = np.stack(
        [
            np.stack([10 + 40 * t, np.full(BETA_T, 60.0)], axis=1),  # fast: 20 px/frame at 256
            np.stack([np.full(BETA_T, 300.0), 30 + 2 * t], axis=1),
            np.full((BETA_T, 2), 400.0),
        ]
    )
    visible = np.ones((3, BETA_T), bool)
    visible[1, 0] = False  # first visible at frame 1
    visible[2] = False  # never visible
    return tracks, visible


@pytest.fixture
def tree(tmp_path: Path) -> Path:
    root = tmp_path / "itto"
    a_tracks, a_vis = alpha()
    write_video(
        root,
        "alpha",
        a_tracks,
        a_vis,
        ["gradient", "gradient", "random", "background"],
        width=256,
        height=256,
        object_ids=[1, 1, 2, None],
        query_frames=[0, 0, 1, 0],
    )
    b_tracks, b_vis = beta()
    # No sidecar, no metadata: query frames from column 3 (track 0) or the first visible frame,
    # frame size from the first frame image.
    write_video(
        root,
        "beta",
        b_tracks,
        b_vis,
        ["gradient", "random", "background"],
        width=512,
        height=128,
        query_frames=[2, None, None],
        sidecar=False,
        metadata=False,
    )
    (root / "frames" / "beta").mkdir(parents=True)
    cv2.imwrite(str(root / "frames" / "beta" / "0.jpg"), np.zeros((128, 512, 3), np.uint8))
    return root


def predictions(tmp_path: Path, name: str, offset=(0.0, 0.0), flip=None) -> Path:
    out = tmp_path / name
    for video, (tracks, vis) in {"alpha": alpha(), "beta": beta()}.items():
        shown = vis.copy()
        if flip is not None:
            shown[0, flip] = ~shown[0, flip]
        prob = np.where(shown, 0.9, 0.1).astype(np.float32)
        write_prediction(out, video, tracks + np.asarray(offset), visibility=prob)
    return out


def run(capsys, *args, **kwargs) -> tuple[int, str, str]:
    code = evaluate_command(*args, **kwargs)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def expected_average(offset, flip) -> dict[str, float]:
    """The same figures straight from compute_tapvid_metrics, video by video."""
    per_video = []
    for (tracks, vis), q, (w, h) in (
        (alpha(), [0, 0, 1, 0], (256, 256)),
        (beta(), [2, 1, 0], (512, 128)),
    ):
        shown = vis.copy()
        shown[0, flip] = ~shown[0, flip]
        gt = rescale_points(tracks, w, h)[None]
        pred = rescale_points(tracks + np.asarray(offset), w, h)[None]
        qp = np.zeros((1, len(q), 3))
        qp[0, :, 0] = q
        per_video.append(compute_tapvid_metrics(qp, ~vis[None], gt, ~shown[None], pred, "first"))
    keys = {
        "AJ": "average_jaccard",
        "delta_avg": "average_pts_within_thresh",
        "OA": "occlusion_accuracy",
    }
    return {k: 100 * float(np.mean([m[v][0] for m in per_video])) for k, v in keys.items()}


def test_json_report(tree, tmp_path, capsys):
    perfect = predictions(tmp_path, "perfect")
    noisy = predictions(tmp_path, "noisy", offset=(3.0, 0.0), flip=[3, 5])
    code, out, _ = run(capsys, tree, [perfect, noisy], fmt="json")
    assert code == EXIT_OK
    report = json.loads(out)
    assert set(report["trackers"]) == {"perfect", "noisy"}
    p = report["trackers"]["perfect"]
    assert set(p) == {"average", "partitions"}
    assert p["average"] == {"AJ": 100.0, "delta_avg": 100.0, "OA": 100.0, "videos": 2}
    assert {k: list(v) for k, v in p["partitions"].items()} == {
        k: list(v) for k, v in PARTITIONS.items()
    }
    for part, buckets in p["partitions"].items():
        # Every track is in one bucket of each partition, except PDV (alpha's object 1 only).
        assert sum(b["tracks"] for b in buckets.values()) == (2 if part == "pdv" else 7)
        for b in buckets.values():
            assert set(b) == {"AJ", "delta_avg", "OA", "tracks"}
    parts = p["partitions"]
    # Motion at 256×256: alpha 0/1 move 3 px (0.83 %), beta 0 moves 20 px (5.5 %), beta 1 moves
    # 4 px (1.1 %), the rest (and the never-visible track) 0.
    assert [b["tracks"] for b in parts["motion"].values()] == [3, 3, 0, 1]
    assert [b["tracks"] for b in parts["reappearance"].values()] == [4, 2, 1]
    assert [b["tracks"] for b in parts["occlusion_rate"].values()] == [5, 1, 1]
    assert [b["tracks"] for b in parts["query_type"].values()] == [3, 2, 2, 0]
    assert parts["query_type"]["manual"] == {"AJ": None, "delta_avg": None, "OA": None, "tracks": 0}
    # Only alpha has object ids; object 2 has a single track: PDV covers alpha's tracks 0 and 1.
    assert parts["pdv"]["<0.05"]["tracks"] == 2 and parts["pdv"][">=0.05"]["tracks"] == 0
    # The never-visible track is the whole (72,100] tier: no AJ or δ to average, OA is defined.
    assert parts["occlusion_rate"]["(72,100]"] == {
        "AJ": None,
        "delta_avg": None,
        "OA": 100.0,
        "tracks": 1,
    }
    assert report["excluded"]["perfect"] == {
        "videos": {"AJ": 0, "delta_avg": 0, "OA": 0},
        "tracks": {"AJ": 1, "delta_avg": 1, "OA": 0},
    }
    assert report["errors"] == {"perfect": [], "noisy": []}
    assert report["ground_truth"]["videos"] == 2 and report["ground_truth"]["tracks"] == 7
    expected = expected_average((3.0, 0.0), [3, 5])
    got = report["trackers"]["noisy"]["average"]
    for key, value in expected.items():
        assert got[key] == pytest.approx(value)
    assert got["AJ"] < 100.0


def test_markdown_and_latex(tree, tmp_path, capsys):
    perfect = predictions(tmp_path, "perfect")
    code, out, _ = run(capsys, tree, [perfect], name=["my_tracker"], fmt="md")
    assert code == EXIT_OK
    assert "| Tracker | Average AJ | δ | OA | Track Motion [0,0.5) AJ | δ | OA |" in out
    assert "| my_tracker | 100.0 | 100.0 | 100.0 |" in out
    assert "## Track PDV" in out and "## Notes" in out
    assert "tracks with an empty denominator, left out of the mean: AJ 1, delta_avg 1" in out
    code, tex, _ = run(capsys, tree, [perfect], name=["my_tracker"], fmt="latex")
    assert code == EXIT_OK
    assert r"\multicolumn{3}{c|}{\textbf{Average}}" in tex
    assert r"\multicolumn{12}{c|}{\textbf{Track Motion}}" in tex
    assert r"my\_tracker & 100.0 & 100.0 & 100.0" in tex
    assert tex.count(r"\begin{tabular}") == 4


def test_validation_errors_are_reported_and_exit_non_zero(tree, tmp_path, capsys):
    broken = tmp_path / "broken"
    tracks, vis = alpha()
    write_prediction(broken, "alpha", tracks[:3], visibility=vis[:3])  # one track short
    nan = predictions(tmp_path, "nan")
    b_tracks, b_vis = beta()
    b_tracks[0, 3, 0] = np.nan
    write_prediction(nan, "beta", b_tracks, occluded=~b_vis)
    logits = tmp_path / "logits"
    write_prediction(logits, "alpha", tracks, visibility=np.where(vis, 3.0, -3.0))
    write_prediction(logits, "beta", beta()[0], occluded=~b_vis)
    write_prediction(logits, "gamma", beta()[0], occluded=~b_vis)
    code, out, err = run(capsys, tree, [broken, nan, logits], fmt="json")
    assert code == EXIT_PARTIAL
    assert "failed validation" in err
    report = json.loads(out)
    errors = report["errors"]
    assert errors["broken"] == [
        "alpha: 'tracks' has shape (3, 10, 2), expected (4, 10, 2) "
        "(N tracks × T frames × xy, in the ground-truth order)",
        "beta: missing prediction beta.npz",
    ]
    assert errors["nan"] == ["beta: 'tracks' contains 1 NaN/inf values"]
    assert errors["logits"] == [
        "alpha: 'visibility' values lie in [-3, 3], expected booleans or probabilities in [0, 1]"
    ]
    assert report["warnings"]["logits"] == [
        "1 prediction file(s) match no ground-truth video: gamma"
    ]
    assert report["trackers"]["broken"]["average"] == {
        "AJ": None,
        "delta_avg": None,
        "OA": None,
        "videos": 0,
    }
    assert report["trackers"]["nan"]["average"]["videos"] == 1


def test_strided_mode_and_plot(tree, tmp_path, capsys):
    noisy = predictions(tmp_path, "noisy", offset=(0.0, 1.5), flip=[0])
    plot = tmp_path / "out" / "curve.png"
    code, out, _ = run(capsys, tree, [noisy], query_mode="strided", fmt="json", plot=plot)
    assert code == EXIT_OK
    assert json.loads(out)["settings"] == {"query_mode": "strided", "vis_threshold": 0.5}
    assert plot.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"query_mode": "middle"}, "--query-mode"),
        ({"fmt": "html"}, "--format"),
        ({"vis_threshold": 1.5}, "--vis-threshold"),
        ({"name": ["a", "b"]}, "--name"),
    ],
)
def test_usage_errors(tree, tmp_path, capsys, kwargs, message):
    perfect = predictions(tmp_path, "perfect")
    code, out, err = run(capsys, tree, [perfect], **kwargs)
    assert code == EXIT_USAGE and out == "" and message in err


def test_missing_directories_and_duplicate_names(tree, tmp_path, capsys):
    perfect = predictions(tmp_path, "perfect")
    code, _, err = run(capsys, tree, [tmp_path / "nope"])
    assert code == EXIT_USAGE and "not a directory" in err
    code, _, err = run(capsys, tree, [perfect, perfect])
    assert code == EXIT_USAGE and "unique" in err
    code, _, err = run(capsys, tmp_path, [perfect])
    assert code == EXIT_USAGE and "no annotations/ directory" in err


def test_typer_commands(tree, tmp_path):
    import typer
    from typer.testing import CliRunner

    from tracklabel.evaluation.command import register

    app = typer.Typer()
    register(app)
    a, b = predictions(tmp_path, "a"), predictions(tmp_path, "b", offset=(9.0, 9.0))
    args = ["evaluate", "--gt", str(tree), "--pred", str(a), "--pred", str(b)]
    result = CliRunner().invoke(app, [*args, "--name", "A", "--name", "B", "--format", "json"])
    assert result.exit_code == 0, result.output
    assert list(json.loads(result.stdout)["trackers"]) == ["A", "B"]
    result = CliRunner().invoke(app, [*args, "--query-mode", "strided", "--vis-threshold", "0.3"])
    assert result.exit_code == 0 and "| a | 100.0 | 100.0 | 100.0 |" in result.stdout
    result = CliRunner().invoke(app, ["stats", str(tree), "--format", "json"])
    assert result.exit_code == 0 and json.loads(result.stdout)["num_videos"] == 2
