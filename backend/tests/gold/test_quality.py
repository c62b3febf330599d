"""The gold quality report from real answers: exact figures for exact clicks, the CLI in its
three formats, the API's plots, and who may read it."""

from __future__ import annotations

import json
import uuid
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import select
from typer.testing import CliRunner

from tests.conftest import REFINER_PASSWORD, login
from tests.gold.conftest import GoldSetup
from tests.phase1.test_api import next_, worker
from tracklabel import cli
from tracklabel.db import Database
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.tasks.models import Task
from tracklabel.tracks.points import decode_points


def _label(db: Database, w: TestClient, offset: float, hide_all: bool = False) -> dict[str, Any]:
    """Answer one gold segment: the truth shifted by ``offset`` px in x (a hidden point where the
    truth is hidden); returns the assignment."""
    a: dict[str, Any] = next_(w).json()
    with db.session() as s:
        task = s.get(Task, a["task_id"])
        assert task is not None
        g = s.get(GoldTrack, task.track_id)
        assert g is not None, "gold_share 1: the first segment is gold"
        gt = decode_points(g.points, g.num_frames)
    answers = []
    for f in a["frames"]:
        x, y, v = (float(c) for c in gt[f])
        visible = bool(v > 0.5) and not hide_all
        answers.append(
            {
                "idempotency_key": uuid.uuid4().hex,
                "frame": f,
                "visible": visible,
                # shifted inwards at the right edge: the error is ``offset`` either way
                "x": (x + offset if x + offset < 256 else x - offset) if visible else None,
                "y": float(y) if visible else None,
            }
        )
    url = f"/api/phase1/assignments/{a['id']}"
    assert w.post(f"{url}/answers", json={"answers": answers}).status_code == 200
    assert w.post(f"{url}/submit").status_code == 200
    return a


def _campaign(admin: TestClient, setup: GoldSetup, name: str = "qc") -> dict[str, Any]:
    r = admin.post(
        "/api/campaigns",
        json={
            "name": name,
            "video_ids": [setup.real_video],
            "gold_video_ids": [setup.gold_video],
            "gold_share": 1.0,
        },
    )
    assert r.status_code == 201, r.text
    out: dict[str, Any] = r.json()
    return out


def test_exact_and_shifted_clicks_give_exact_figures(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = _campaign(admin_client, gold_setup)
    exact = worker(admin_client.app, c["link"], "EXACT")
    shifted = worker(admin_client.app, c["link"], "SHIFT3")
    hider = worker(admin_client.app, c["link"], "HIDER")
    _label(db, exact, 0.0)
    _label(db, shifted, 3.0)
    _label(db, hider, 0.0, hide_all=True)
    r = admin_client.get(f"/api/quality/campaigns/{c['id']}").json()
    by_name = {a["name"]: a for a in r["annotators"]}
    e = by_name["mturk:EXACT"]["accuracy"]
    assert e["within"] == {"1": 100.0, "2": 100.0, "4": 100.0, "8": 100.0, "16": 100.0}
    assert e["mean_error"] == 0.0 and e["visibility_accuracy"] == 100.0
    s = by_name["mturk:SHIFT3"]["accuracy"]
    assert s["within"]["2"] == 0.0 and s["within"]["4"] == 100.0
    assert abs(s["mean_error"] - 3.0) < 1e-3 and abs(s["p90_error"] - 3.0) < 1e-3
    h = by_name["mturk:HIDER"]["accuracy"]
    assert h["within"]["2"] == 0.0 and h["mean_error"] is None and h["false_hidden_rate"] == 100.0
    assert h["confusion"]["gt_visible"]["visible"] == 0
    # k = 1: each segment's consensus is its worker's answers; the phase pools all three.
    [p1] = r["phases"]
    assert p1["phase"] == 1 and p1["tracks"] == 3
    assert p1["accuracy"]["gt_visible"] == e["gt_visible"] + s["gt_visible"] + h["gt_visible"]
    assert r["paper_table"][0]["paper_within_2"] == 18.25
    assert r["paper_table"][1] == {
        "phase": 2,
        "name": "Phase 2 (refined)",
        "within_2": None,
        "mean_error": None,
        "paper_within_2": 88.3,
        "paper_mean_error": 1.32,
    }
    assert sum(p1["histogram"]) == p1["accuracy"]["both_visible"]
    # Per gold video: the imported one (its campaign copy's tracks counted under it).
    assert [(v["video_id"], v["phase"]) for v in r["videos"]] == [(gold_setup.gold_video, 1)]
    # The dataset's report covers the same campaign.
    with db.session() as sess:
        copy = sess.scalar(select(GoldVideo).where(GoldVideo.campaign_id == c["id"]))
        assert copy is not None
    ds = admin_client.get("/api/datasets").json()
    gold_ds = next(d for d in ds if d["name"] == "gold")
    rd = admin_client.get(f"/api/quality/datasets/{gold_ds['id']}").json()
    assert rd["overall"] == r["overall"]
    # Progress: each worker's gold score.
    progress = admin_client.get(f"/api/campaigns/{c['id']}/progress").json()
    scores = {w["display_name"]: w for w in progress["workers"]}
    assert scores["mturk:EXACT"]["gold_within_2"] == 100.0
    assert scores["mturk:SHIFT3"]["gold_within_2"] == 0.0
    assert scores["mturk:EXACT"]["gold_frames"] == e["frames"]
    # Plots.
    svg = admin_client.get(f"/api/quality/campaigns/{c['id']}/plots/histogram.svg")
    assert svg.status_code == 200 and svg.text.startswith("<svg")
    assert svg.headers["content-type"].startswith("image/svg+xml")
    assert admin_client.get(f"/api/quality/campaigns/{c['id']}/plots/nope.svg").status_code == 404


def test_cli_quality_in_three_formats(
    cli_env: None, admin_client: TestClient, gold_setup: GoldSetup, db: Database, tmp_path: Any
) -> None:
    c = _campaign(admin_client, gold_setup, name="cli-qc")
    _label(db, worker(admin_client.app, c["link"], "W1"), 1.5)
    run = CliRunner()
    md = run.invoke(cli.app, ["quality", "cli-qc"])
    assert md.exit_code == 0, md.stderr
    assert "| Phase 1 (crowd) | 100.00 | 1.50 | 18.25 | 9.75 |" in md.stdout
    js = run.invoke(cli.app, ["quality", "campaign:cli-qc", "--format", "json"])
    data = json.loads(js.stdout)
    assert data["scope"]["kind"] == "campaign" and data["overall"]["within"]["2"] == 100.0
    out = tmp_path / "q.html"
    h = run.invoke(cli.app, ["quality", "gold", "--format", "html", "--out", str(out)])
    assert h.exit_code == 0, h.stderr
    page = out.read_text()
    assert "<svg" in page and "Phase 1 vs phase 2" in page and "mturk:W1" in page
    bad = run.invoke(cli.app, ["quality", "nothing-like-it"])
    assert bad.exit_code == 1 and "no campaign or dataset is named" in bad.stderr


def test_only_admins_read_quality(
    client: TestClient, admin: int, refiner: int, gold_setup: GoldSetup
) -> None:
    assert client.get("/api/quality/campaigns/1").status_code == 401
    login(client, "refiner", REFINER_PASSWORD)
    assert client.get("/api/quality/campaigns/1").status_code == 403
    assert client.get("/api/quality/datasets/1").status_code == 403
