"""Simulated crowd workers with a known click noise answer gold segments through the real API;
the quality report must find the noise they were given.

A worker clicks the ground truth plus isotropic Gaussian noise of σ px per axis, so the error is
Rayleigh distributed: P(r < 2) = 1 − exp(−2² / (2σ²)), mean = σ·√(π/2). A visible point is called
hidden with probability f. So, pooled over their frames: within 2 px of the visible ones (both
visible) = P(r < 2); within 2 px as METRICS.md counts it (over ground-truth-visible frames) =
(1 − f)·P(r < 2); mean error = σ·√(π/2); visibility accuracy = 1 − f·(share of visible frames).
Tolerances are 4.5 standard errors of each estimate.
"""

from __future__ import annotations

import math
import uuid
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from tests import factories
from tests.phase1.test_api import next_, worker
from tracklabel.db import Database
from tracklabel.gold.importer import GoldOptions, import_kubric
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.media import service as media_service
from tracklabel.media.storage import MediaStore
from tracklabel.synth import generate
from tracklabel.tracks.points import decode_points

W, H, T = 256, 192, 24
MARGIN = 16  # no visible point nearer the edge: clicks are never cut off by the frame
FLIP = 0.1


def _gold_npz(tmp_path: Path) -> Path:
    """A Kubric file of synth tracks that stay MARGIN px inside the frame when visible."""
    v = generate(77, T, W, H, num_objects=3, points_per_object=60, background_points=60)
    vis = ~v.occluded
    x, y = v.target_points[..., 0], v.target_points[..., 1]
    inside = (x >= MARGIN) & (x < W - MARGIN) & (y >= MARGIN) & (y < H - MARGIN)
    keep = np.flatnonzero((~vis | inside).all(axis=1))
    path = tmp_path / "gold.npz"
    np.savez(
        path,
        video=v.frames,
        target_points=v.target_points[keep],
        occluded=v.occluded[keep],
        query_points=v.query_points[keep],
    )
    return path


@pytest.fixture
def setup(db: Database, store: MediaStore, tmp_path: Path) -> tuple[list[int], int]:
    reals = []
    for i in range(2):
        vid, _v, _p = factories.synth_video(
            db, store, tmp_path, frames=T, name=f"real{i}", dataset="real"
        )
        # One real track per simulated worker: each stops at its first real segment.
        points = [(0, 40.5 + 30 * k, 80.5) for k in range(6)]
        factories.manual_queries(db, store, vid, points)
        reals.append(vid)
    with db.session() as s:
        result = import_kubric(
            s,
            store,
            _gold_npz(tmp_path),
            media_service.IngestOptions(95, 10**9),
            "kubric",
            GoldOptions(fps=30.0),
        )
        gold = result.videos[0][0].id
    return reals, gold


def _truths(db: Database, video_id: int) -> dict[int, np.ndarray]:
    with db.session() as s:
        rows = s.scalars(select(GoldTrack).where(GoldTrack.video_id == video_id))
        return {g.track_id: decode_points(g.points, g.num_frames) for g in rows}


def _simulate(
    admin: TestClient, db: Database, real: int, gold: int, sigma: float, seed: int
) -> dict:  # type: ignore[type-arg]
    body = {
        "name": f"sim-{sigma}",
        "video_ids": [real],
        "gold_video_ids": [gold],
        "gold_share": 1.0,
    }
    r = admin.post("/api/campaigns", json=body)
    assert r.status_code == 201, r.text
    c = r.json()
    rng = np.random.default_rng(seed)
    # The world's truth, for the simulated workers (they are told nothing else).
    with db.session() as s:
        copies = s.scalars(select(GoldVideo.video_id).where(GoldVideo.campaign_id == c["id"]))
        copy_ids = list(copies)
    truth: dict[int, np.ndarray] = {}
    for copy in copy_ids:
        truth.update(_truths(db, copy))
    segments = 0
    for n in range(4):
        w = worker(admin.app, c["link"], f"sim-{sigma}-{n}")
        while True:
            r = next_(w)
            assert r.status_code == 200, "real work is left, so gold is given"
            a = r.json()
            task_track = _task_track(db, a["task_id"])
            if task_track not in truth:
                break  # a real segment: the gold has run out for this worker
            gt = truth[task_track]
            answers = []
            for f in a["frames"]:
                x, y, v = gt[f]
                visible = bool(v > 0.5) and rng.random() >= FLIP
                if visible:
                    dx, dy = rng.normal(0.0, sigma, 2)
                    answers.append(_answer(f, True, float(x + dx), float(y + dy)))
                else:
                    answers.append(_answer(f, False))
            r = w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": answers})
            assert r.status_code == 200, r.text
            assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
            segments += 1
    assert segments == len(truth)  # every gold segment answered once (k = 1)
    r = admin.get(f"/api/quality/campaigns/{c['id']}")
    assert r.status_code == 200, r.text
    report: dict = r.json()  # type: ignore[type-arg]
    return report


def _task_track(db: Database, task_id: int) -> int:
    from tracklabel.tasks.models import Task

    with db.session() as s:
        task = s.get(Task, task_id)
        assert task is not None
        return task.track_id


def _answer(frame: int, visible: bool, x: float | None = None, y: float | None = None) -> dict:  # type: ignore[type-arg]
    return {
        "idempotency_key": uuid.uuid4().hex,
        "frame": frame,
        "visible": visible,
        "x": x,
        "y": y,
        "duration_ms": 900,
    }


@pytest.mark.parametrize(("sigma", "seed"), [(1.0, 1), (3.0, 2)])
def test_reported_accuracy_matches_the_click_noise(
    admin_client: TestClient,
    db: Database,
    setup: tuple[list[int], int],
    sigma: float,
    seed: int,
) -> None:
    reals, gold = setup
    report = _simulate(admin_client, db, reals[0], gold, sigma, seed)
    p2 = 1 - math.exp(-(2**2) / (2 * sigma**2))
    mean = sigma * math.sqrt(math.pi / 2)
    [phase1] = [p for p in report["phases"] if p["phase"] == 1]
    o = report["overall"]
    print(
        f"\nsigma={sigma}: within 2 px of visible {o['within_of_visible']['2']:.2f} % "
        f"(Rayleigh {100 * p2:.2f} %), within 2 px {o['within']['2']:.2f} % "
        f"(expected {100 * (1 - FLIP) * p2:.2f} %), mean {o['mean_error']:.3f} px "
        f"(Rayleigh {mean:.3f}), visibility {o['visibility_accuracy']:.2f} %, "
        f"{o['both_visible']} both-visible frames of {o['frames']}"
    )
    for acc in (report["overall"], phase1["accuracy"]):  # k = 1: the consensus is the answers
        n_vis, n_both, n_all = acc["gt_visible"], acc["both_visible"], acc["frames"]
        assert n_both > 1000
        tol_p = 4.5 * math.sqrt(p2 * (1 - p2) / n_both)
        assert acc["within_of_visible"]["2"] / 100 == pytest.approx(p2, abs=tol_p)
        q = (1 - FLIP) * p2
        assert acc["within"]["2"] / 100 == pytest.approx(
            q, abs=4.5 * math.sqrt(q * (1 - q) / n_vis)
        )
        sd = sigma * math.sqrt((4 - math.pi) / 2)
        assert acc["mean_error"] == pytest.approx(mean, abs=4.5 * sd / math.sqrt(n_both))
        flips = FLIP * n_vis / n_all
        assert acc["visibility_accuracy"] / 100 == pytest.approx(
            1 - flips, abs=4.5 * math.sqrt(flips * (1 - flips) / n_all)
        )
        assert acc["false_visible_rate"] == 0.0
        assert acc["false_hidden_rate"] / 100 == pytest.approx(
            FLIP, abs=4.5 * math.sqrt(FLIP * (1 - FLIP) / n_vis)
        )
    # The figures per worker pool into the overall ones.
    assert (
        sum(a["accuracy"]["both_visible"] for a in report["annotators"])
        == (report["overall"]["both_visible"])
    )
    # The same worker scores on the campaign's progress page.
    progress = admin_client.get(f"/api/campaigns/{report['scope']['id']}/progress").json()
    by_id = {a["user_id"]: a for a in report["annotators"]}
    for wp in progress["workers"]:
        if wp["user_id"] in by_id:
            acc = by_id[wp["user_id"]]["accuracy"]
            assert wp["gold_within_2"] == acc["within"]["2"]
            assert wp["gold_mean_error"] == acc["mean_error"]
