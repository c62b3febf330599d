"""The payment sheet (issue 10 item 4): one row per platform assignment with the platform's ids
under its own column names, the work, the too-fast check on both clocks, Approve for clean
submitted work, and no live formula from a worker-controlled id."""

from __future__ import annotations

import csv
import datetime as dt
import io
import uuid
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests.phase1.test_api import make_campaign, next_
from tracklabel.db import Database
from tracklabel.metrics.accuracy import Accuracy
from tracklabel.phase1.payments import COLUMNS, Assessment, EntryWork, Rules, assess
from tracklabel.tasks.models import Lease

MTURK = {"workerId": "AW1", "assignmentId": "3ASSIGN", "hitId": "3HIT"}
PROLIFIC = {"PROLIFIC_PID": "5f0prolific", "SESSION_ID": "sess-77", "STUDY_ID": "study-9"}


def enter(admin: TestClient, camp: dict[str, Any], params: dict[str, str]) -> TestClient:
    c = TestClient(admin.app)
    token = camp["link"].rsplit("/c/", 1)[1]
    r = c.post(f"/api/phase1/enter/{token}", json={"params": params})
    assert r.status_code == 200, r.text
    c.headers["X-CSRF-Token"] = r.json()["csrf_token"]
    c.campaign_id = camp["id"]  # type: ignore[attr-defined]
    return c


def do_segment(w: TestClient, duration_ms: int | None, submit: bool = True) -> dict[str, Any]:
    r = next_(w)
    assert r.status_code == 200, r.text
    a: dict[str, Any] = r.json()
    items = [
        {
            "idempotency_key": uuid.uuid4().hex,
            "frame": f,
            "visible": True,
            "x": 20.0 + f,
            "y": 30.0,
            "duration_ms": duration_ms,
        }
        for f in a["frames"]
    ]
    r = w.post(f"/api/phase1/assignments/{a['id']}/answers", json={"answers": items})
    assert r.status_code == 200, r.text
    if submit:
        assert w.post(f"/api/phase1/assignments/{a['id']}/submit").status_code == 200
    return a


def claimed_an_hour_ago(db: Database, lease_id: int) -> None:
    """The worker took their time (by the server's clock too)."""
    with db.session() as s:
        lease = s.get(Lease, lease_id)
        assert lease is not None
        lease.acquired_at = lease.acquired_at - dt.timedelta(hours=1)


def sheet(admin: TestClient, camp: dict[str, Any], **params: str) -> list[dict[str, str]]:
    r = admin.get(f"/api/campaigns/{camp['id']}/payments.csv", params=params)
    assert r.status_code == 200, r.text
    assert r.headers["content-type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == COLUMNS
    return [dict(zip(rows[0], row, strict=True)) for row in rows[1:]]


def test_mturk_and_prolific_entries_carry_their_platforms_ids(
    admin_client: TestClient, db: Database, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, redundancy=2, min_seconds_per_frame=1.0)
    turk = enter(admin_client, camp, MTURK)
    prol = enter(admin_client, camp, PROLIFIC)
    for w in (turk, prol):
        a = do_segment(w, 2500)
        claimed_an_hour_ago(db, a["id"])
    rows = sheet(admin_client, camp)
    assert len(rows) == 2
    by = {r["platform"]: r for r in rows}
    m, p = by["mturk"], by["prolific"]
    assert (m["AssignmentId"], m["HITId"], m["WorkerId"]) == ("3ASSIGN", "3HIT", "AW1")
    assert (m["PROLIFIC_PID"], m["SESSION_ID"], m["STUDY_ID"]) == ("", "", "")
    assert (p["PROLIFIC_PID"], p["SESSION_ID"], p["STUDY_ID"]) == (
        "5f0prolific",
        "sess-77",
        "study-9",
    )
    assert (p["AssignmentId"], p["HITId"], p["WorkerId"]) == ("", "", "")
    for r in (m, p):
        assert r["status"] == "submitted"
        assert r["completion_code"] == camp["completion_code"]
        assert r["segments_submitted"] == "1"
        assert int(r["frames"]) == int(r["answers"]) > 0
        assert float(r["seconds_per_frame"]) == 2.5
        assert float(r["active_seconds"]) == pytest.approx(2.5 * int(r["frames"]))
        assert float(r["server_seconds_per_frame"]) > 3600 / int(r["frames"]) - 1
        assert (r["flags"], r["Approve"], r["Reject"]) == ("", "x", "")
    # The file for MTurk's upload: its rows only.
    assert [r["platform"] for r in sheet(admin_client, camp, platform="mturk")] == ["mturk"]
    assert [r["platform"] for r in sheet(admin_client, camp, platform="prolific")] == ["prolific"]
    r = admin_client.get(f"/api/campaigns/{camp['id']}/payments.csv", params={"platform": "x"})
    assert r.status_code == 422


def test_one_row_per_assignment_and_unfinished_work_is_not_approved(
    admin_client: TestClient, db: Database, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid)
    first = enter(admin_client, camp, MTURK)
    a = do_segment(first, 3000)
    claimed_an_hour_ago(db, a["id"])
    # The same worker on a second HIT of the campaign: a new row, with its own assignment.
    second = enter(admin_client, camp, {**MTURK, "assignmentId": "3OTHER"})
    do_segment(second, 3000, submit=False)
    enter(admin_client, camp, {"workerId": "AW2", "assignmentId": "3IDLE", "hitId": "3HIT"})
    rows = sheet(admin_client, camp)
    assert [(r["AssignmentId"], r["status"], r["Approve"]) for r in rows] == [
        ("3ASSIGN", "submitted", "x"),
        ("3OTHER", "not submitted", ""),
        ("3IDLE", "not started", ""),
    ]
    assert rows[1]["completion_code"] == rows[2]["completion_code"] == ""
    assert rows[2]["answers"] == rows[2]["frames"] == "0"


def test_a_worker_answering_faster_than_the_minimum_is_flagged_and_not_approved(
    admin_client: TestClient, db: Database, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, redundancy=3, min_seconds_per_frame=2.0)
    # The browser says 0.4 s per frame.
    quick = enter(admin_client, camp, {"workerId": "QUICK", "assignmentId": "AQ", "hitId": "H"})
    claimed_an_hour_ago(db, do_segment(quick, 400)["id"])
    # The browser claims 9 s per frame, but every answer reached the server at once.
    liar = enter(admin_client, camp, {"workerId": "LIAR", "assignmentId": "AL", "hitId": "H"})
    do_segment(liar, 9000)
    honest = enter(admin_client, camp, {"workerId": "FINE", "assignmentId": "AF", "hitId": "H"})
    claimed_an_hour_ago(db, do_segment(honest, 3000)["id"])
    rows = {r["WorkerId"]: r for r in sheet(admin_client, camp)}
    q, liar_row, ok = rows["QUICK"], rows["LIAR"], rows["FINE"]
    assert q["flags"] == "too fast: 0.4 s per frame by the browser (minimum 2 s)"
    assert liar_row["flags"].startswith("too fast: ")
    assert liar_row["flags"].endswith(" s per frame by the server clock (minimum 2 s)")
    assert "by the browser" not in liar_row["flags"]
    for r in (q, liar_row):
        assert r["status"] == "submitted" and r["Approve"] == "" and r["Reject"] == ""
    assert ok["flags"] == "" and ok["Approve"] == "x"


def test_ids_that_would_start_a_formula_are_neutralised(
    admin_client: TestClient, video_with_tracks: tuple[int, list[int]]
) -> None:
    vid, _ = video_with_tracks
    camp = make_campaign(admin_client, vid, redundancy=2)
    enter(
        admin_client,
        camp,
        {
            "workerId": '=HYPERLINK("http://evil.example/?"&A1,"pay")',
            "assignmentId": "+1+cmd|' /C calc'!A0",
            "hitId": "@SUM(1+1)",
        },
    )
    enter(
        admin_client,
        camp,
        {"PROLIFIC_PID": "-2+3", "SESSION_ID": "=1+1", "STUDY_ID": "+A1"},
    )
    rows = sheet(admin_client, camp)
    cells = [c for r in rows for c in r.values()]
    assert not [c for c in cells if c[:1] in ("=", "+", "-", "@")], cells
    m, p = rows
    assert m["WorkerId"] == "'" + '=HYPERLINK("http://evil.example/?"&A1,"pay")'
    assert (m["AssignmentId"], m["HITId"]) == ("'+1+cmd|' /C calc'!A0", "'@SUM(1+1)")
    assert (p["PROLIFIC_PID"], p["SESSION_ID"], p["STUDY_ID"]) == ("'-2+3", "'=1+1", "'+A1")
    assert m["display_name"].startswith("mturk:")


def test_unknown_campaign_is_a_404(admin_client: TestClient) -> None:
    r = admin_client.get("/api/campaigns/999999/payments.csv")
    assert r.status_code == 404 and r.json()["error"] == "not_found"


def _work(seconds: list[float | None], wall: float, submitted: int = 1) -> EntryWork:
    return EntryWork(
        segments=1,
        segments_submitted=submitted,
        answers=len(seconds),
        frame_seconds={(1, f): s for f, s in enumerate(seconds)},
        wall_seconds={1: wall},
    )


@pytest.mark.parametrize(
    ("seconds", "wall", "minimum", "submitted", "per_frame", "server", "flagged", "approve"),
    [
        ([3.0, 1.0, 2.0], 60.0, 2.0, 1, 2.0, 20.0, False, True),  # median exactly the minimum
        ([3.0, 1.0, 1.5], 60.0, 2.0, 1, 1.5, 20.0, True, False),  # browser median under it
        ([3.0, 3.0, 3.0], 3.0, 2.0, 1, 3.0, 1.0, True, False),  # the server saw 1 s per frame
        ([0.1, 0.1, 0.1], 0.3, 0.0, 1, 0.1, 0.1, False, True),  # no minimum: no check
        ([None, None], 1.0, 2.0, 1, None, 0.5, True, False),  # no browser times: server only
        ([3.0, 3.0], 60.0, 2.0, 0, 3.0, 30.0, False, False),  # not submitted: not approved
        ([], 0.0, 2.0, 1, None, None, False, True),  # nothing to time
    ],
)
def test_assess_table(
    seconds: list[float | None],
    wall: float,
    minimum: float,
    submitted: int,
    per_frame: float | None,
    server: float | None,
    flagged: bool,
    approve: bool,
) -> None:
    a = assess(_work(seconds, wall, submitted), Rules(minimum), None)
    assert a.seconds_per_frame == per_frame and a.server_seconds_per_frame == server
    assert bool(a.flags) is flagged and a.approve is approve
    assert a.frames == len(seconds)


def _gold(frames: int, visible: int, within_16: int) -> Accuracy:
    return Accuracy(frames=frames, gt_visible=visible, within=(0, 0, 0, 0, within_16))


@pytest.mark.parametrize(
    ("has_gold", "gold", "flag"),
    [
        (True, _gold(10, 10, 5), None),  # 50 % within 16 px: at the threshold, passes
        (True, _gold(10, 10, 4), "gold: 40% of visible gold frames within 16 px (minimum 50%)"),
        (True, _gold(10, 0, 0), None),  # no visible gold frame: nothing to judge
        (True, None, None),  # not scored on gold (yet)
        (False, _gold(10, 10, 0), None),  # no gold in the campaign
    ],
)
def test_assess_gold(has_gold: bool, gold: Accuracy | None, flag: str | None) -> None:
    a: Assessment = assess(_work([3.0], 60.0), Rules(0.0, has_gold), gold)
    assert a.flags == (() if flag is None else (flag,))
    assert a.approve is (flag is None)
