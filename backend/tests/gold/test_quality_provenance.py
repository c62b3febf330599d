"""The gold quality report split by provenance (issue 12): a phase-2 revision whose frames are
partly a person's, partly confirmed and unconfirmed assist proposals, each group off the truth
by a known amount."""

from __future__ import annotations

from typing import Any

import numpy as np
from fastapi.testclient import TestClient
from sqlalchemy import select

from tests.gold.conftest import GoldSetup
from tests.gold.test_quality import _campaign
from tracklabel.db import Database
from tracklabel.gold.models import GoldTrack, GoldVideo
from tracklabel.gold.quality import quality_report
from tracklabel.gold.report import render_markdown
from tracklabel.tracks.models import Query, Track, TrackRevision
from tracklabel.tracks.points import decode_points, encode_points
from tracklabel.tracks.provenance import provenance_array, provenance_meta

SHIFT = {"human": 0.0, "confirmed": 3.0, "unconfirmed": 1.5}


def _refined_revision(db: Database, campaign_id: int) -> dict[str, list[int]]:
    """A phase-2 revision on the campaign's first gold track: truth + SHIFT[provenance] in x;
    returns the frames of each provenance (query frame left out)."""
    with db.session() as s:
        copy = s.scalar(select(GoldVideo).where(GoldVideo.campaign_id == campaign_id))
        assert copy is not None
        gold = s.scalars(
            select(GoldTrack)
            .where(GoldTrack.video_id == copy.video_id)
            .order_by(GoldTrack.track_id)
        ).first()
        assert gold is not None
        track = s.get(Track, gold.track_id)
        assert track is not None
        query = s.get(Query, track.query_id)
        assert query is not None
        gt = decode_points(gold.points, gold.num_frames)
        t = gold.num_frames
        others = [f for f in range(t) if f != query.frame]
        unconfirmed, confirmed = others[:3], others[3:6]
        codes = provenance_array(t, unconfirmed, confirmed)
        xy = gt[:, :2].astype(np.float64).copy()
        for f in range(t):
            xy[f, 0] += SHIFT[("human", "confirmed", "unconfirmed")[codes[f]]]
        s.add(
            TrackRevision(
                track_id=track.id,
                phase=2,
                num_frames=t,
                points=encode_points(xy, gt[:, 2] > 0.5),
                meta={"source": "refine", **provenance_meta(codes)},
            )
        )
        human = [f for f in others if codes[f] == 0]
        return {"human": human, "confirmed": confirmed, "unconfirmed": unconfirmed}


def test_quality_report_splits_phase_2_by_provenance(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = _campaign(admin_client, gold_setup)
    frames = _refined_revision(db, c["id"])
    r = admin_client.get(f"/api/quality/campaigns/{c['id']}").json()
    split: dict[str, Any] = {
        e["provenance"]: e["accuracy"] for e in r["provenance"] if e["phase"] == 2
    }
    assert set(split) == {"human", "confirmed", "unconfirmed"}
    for name, shift in SHIFT.items():
        acc = split[name]
        assert acc["frames"] == len(frames[name])
        if acc["both_visible"]:
            assert abs(acc["mean_error"] - shift) < 1e-3, (name, acc)
    assert split["human"]["within"]["1"] == 100.0
    if split["confirmed"]["gt_visible"]:
        assert (
            split["confirmed"]["within"]["2"] == 0.0 and split["confirmed"]["within"]["4"] == 100.0
        )
    # The phase's own figures pool the three.
    [p2] = [p for p in r["phases"] if p["phase"] == 2]
    assert p2["accuracy"]["frames"] == sum(len(v) for v in frames.values())

    with db.session() as s:
        report = quality_report(s, "campaign", c["id"], c["name"])
    md = render_markdown(report)
    assert "## Per phase and provenance" in md
    assert "| Phase 2 (refined) | unconfirmed |" in md


def test_without_assist_the_report_has_no_provenance_table(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = _campaign(admin_client, gold_setup, name="plain")
    with db.session() as s:
        report = quality_report(s, "campaign", c["id"], c["name"])
    assert "provenance" not in render_markdown(report)
