"""Issue 9 item 9: no cell of a CSV Tracklabel writes is a live formula (OWASP escaping)."""

from __future__ import annotations

import csv
import io
import zipfile
from pathlib import Path

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import update

from tests.export.builder import build_dataset
from tests.phase1.test_api import make_campaign, worker
from tracklabel.db import Database
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.spreadsheet import safe_cell

ATTACKS = [
    '=HYPERLINK("http://evil.example/?"&A1,"click")',
    "+1+cmd|' /C calc'!A0",
    "-2+3",
    "@SUM(1+1)*cmd|' /C calc'!A0",
    "\t=1+1",
    "\r=1+1",
]


def _live(cell: str) -> bool:
    return cell[:1] in ("=", "+", "-", "@", "\t", "\r")


@pytest.mark.parametrize("value", ATTACKS)
def test_cells_that_would_start_a_formula_are_quoted(value: str) -> None:
    out = safe_cell(value)
    assert out == "'" + value and not _live(str(out))


def test_numbers_and_plain_text_are_left_alone() -> None:
    assert [safe_cell(v) for v in (-1.5, -3, 0, "alpha", "a=b", "")] == [
        -1.5,
        -3,
        0,
        "alpha",
        "a=b",
        "",
    ]


def test_payment_csv_has_no_live_formula(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    from tests import factories

    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=6)
    factories.manual_queries(db, store, vid, [(0, 50.5, 60.5)])
    camp = make_campaign(admin_client, vid, redundancy=len(ATTACKS))
    for i, attack in enumerate(ATTACKS):
        w = worker(
            admin_client.app, camp["link"], attack.replace("\t", "").replace("\r", "") + str(i)
        )
        assert w.post(f"/api/phase1/campaigns/{camp['id']}/next").status_code == 200
    r = admin_client.get(f"/api/campaigns/{camp['id']}/workers.csv")
    assert r.status_code == 200
    rows = list(csv.reader(io.StringIO(r.text)))
    cells = [c for row in rows[1:] for c in row]
    assert len(rows) == 1 + len(ATTACKS)
    assert not [c for c in cells if _live(c)], cells
    assert any(c.startswith("'=HYPERLINK") for c in cells)


def test_export_csv_has_no_live_formula(
    admin_client: TestClient, db: Database, store: MediaStore, tmp_path: Path
) -> None:
    built = build_dataset(db, store, tmp_path)
    with db.session() as s:
        s.execute(update(Video).where(Video.name == "alpha").values(name=ATTACKS[0]))
    r = admin_client.get(f"/api/datasets/{built.dataset_id}/export?format=csv&revision=phase1")
    assert r.status_code == 200
    with zipfile.ZipFile(io.BytesIO(r.content)) as z:
        rows = list(csv.reader(io.StringIO(z.read("synth.csv").decode())))
    cells = [c for row in rows[1:] for c in row]
    assert not [c for c in cells if _live(c) and not _is_number(c)]
    assert "'" + ATTACKS[0] in {row[0] for row in rows[1:]}


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True
