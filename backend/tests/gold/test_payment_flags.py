"""The payment sheet flags workers who fail the campaign's gold (issue 10 item 4)."""

from __future__ import annotations

import csv
import io

from fastapi.testclient import TestClient

from tests.gold.conftest import GoldSetup
from tests.gold.test_quality import _campaign, _label
from tests.phase1.test_api import worker
from tracklabel.db import Database


def test_workers_below_the_gold_threshold_are_flagged_and_not_approved(
    admin_client: TestClient, gold_setup: GoldSetup, db: Database
) -> None:
    c = _campaign(admin_client, gold_setup)
    _label(db, worker(admin_client.app, c["link"], "EXACT"), 0.0)
    _label(db, worker(admin_client.app, c["link"], "FAR"), 40.0)
    _label(db, worker(admin_client.app, c["link"], "HIDER"), 0.0, hide_all=True)
    r = admin_client.get(f"/api/campaigns/{c['id']}/payments.csv")
    assert r.status_code == 200
    rows = {row["WorkerId"]: row for row in csv.DictReader(io.StringIO(r.text))}
    exact, far, hider = rows["EXACT"], rows["FAR"], rows["HIDER"]
    assert (exact["gold_within_16"], exact["flags"], exact["Approve"]) == ("100.0", "", "x")
    assert int(exact["gold_frames"]) > 0
    for row in (far, hider):
        assert row["status"] == "submitted" and row["gold_within_16"] == "0.0"
        assert row["flags"] == "gold: 0% of visible gold frames within 16 px (minimum 50%)"
        assert row["Approve"] == "" and row["Reject"] == ""
