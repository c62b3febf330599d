"""Every response carries a request id; every request leaves one JSON log line with its id,
user, route template (never the path, which may hold a token), status and duration."""

from __future__ import annotations

import json
import logging
import re
from collections.abc import Iterator
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests import factories
from tests.conftest import ADMIN_PASSWORD, login
from tracklabel.db import Database
from tracklabel.logs import JsonFormatter
from tracklabel.media.storage import MediaStore


class Lines(logging.Handler):
    def __init__(self) -> None:
        super().__init__()
        self.setFormatter(JsonFormatter())
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(self.format(record))

    def requests(self) -> list[dict[str, object]]:
        rows = [json.loads(line) for line in self.lines]
        return [r for r in rows if r["msg"] == "http.request"]


@pytest.fixture
def captured() -> Iterator[Lines]:
    handler = Lines()
    for name in ("tracklabel.http", "tracklabel.api.errors"):
        logging.getLogger(name).addHandler(handler)
    yield handler
    for name in ("tracklabel.http", "tracklabel.api.errors"):
        logging.getLogger(name).removeHandler(handler)


def test_request_ids_are_returned_and_logged_with_user_route_status_and_duration(
    client: TestClient, admin: int, captured: Lines
) -> None:
    login(client, "admin", ADMIN_PASSWORD)
    r1 = client.get("/api/auth/me")
    r2 = client.get("/api/videos/999999")
    ids = [r.headers["X-Request-ID"] for r in (r1, r2)]
    assert all(re.fullmatch(r"[0-9a-f]{16}", i) for i in ids) and ids[0] != ids[1]
    assert "app;dur=" in r1.headers["Server-Timing"]
    rows = {row["request_id"]: row for row in captured.requests()}
    me, missing = rows[ids[0]], rows[ids[1]]
    assert me["route"] == "/api/auth/me" and me["status"] == 200 and me["method"] == "GET"
    assert me["user_id"] == admin
    assert isinstance(me["duration_ms"], float) and me["duration_ms"] >= 0
    assert missing["route"] == "/api/videos/{video_id}" and missing["status"] == 404
    assert missing["user_id"] == admin
    # the login itself is logged with the user who logged in
    logins = [row for row in rows.values() if row["route"] == "/api/auth/login"]
    assert [(row["status"], row["user_id"]) for row in logins] == [(200, admin)]
    # anonymous requests have no user
    anon = TestClient(client.app).get("/api/auth/me")
    assert anon.status_code == 401
    assert rows_by_id(captured, anon)["user_id"] is None


def rows_by_id(captured: Lines, response) -> dict[str, object]:  # type: ignore[no-untyped-def]
    rid = response.headers["X-Request-ID"]
    (row,) = [r for r in captured.requests() if r["request_id"] == rid]
    return row


def test_the_hot_paths_log_their_user(
    admin_client: TestClient,
    admin: int,
    db: Database,
    store: MediaStore,
    tmp_path: Path,
    captured: Lines,
) -> None:
    vid, _v, _p = factories.synth_video(db, store, tmp_path, frames=4)
    frame = admin_client.get(f"/api/videos/{vid}/frames/0")
    assert frame.status_code == 200
    row = rows_by_id(captured, frame)
    assert row["route"] == "/api/videos/{video_id}/frames/{t}" and row["user_id"] == admin


def test_tokens_in_paths_never_reach_the_log(client: TestClient, captured: Lines) -> None:
    secret_looking = "tok" + "x" * 40
    r = client.post(f"/api/phase1/enter/{secret_looking}", json={"params": {"workerId": "w"}})
    assert r.status_code == 404
    assert rows_by_id(captured, r)["route"] == "/api/phase1/enter/{token}"
    assert all(secret_looking not in line for line in captured.lines)


def test_a_plain_incoming_request_id_is_kept_and_an_odd_one_replaced(client: TestClient) -> None:
    kept = client.get("/healthz", headers={"X-Request-ID": "edge-1234abcd"})
    assert kept.headers["X-Request-ID"] == "edge-1234abcd"
    for odd in ("short", "x" * 65, "has space in it", "new\u00e9line-abcdef"):
        r = client.get("/healthz", headers={"X-Request-ID": odd.encode()})
        assert re.fullmatch(r"[0-9a-f]{16}", r.headers["X-Request-ID"]), odd


def test_an_unexpected_error_answers_with_its_request_id_and_is_logged(
    app: FastAPI, captured: Lines
) -> None:
    def boom() -> None:
        raise RuntimeError("a bug")

    app.add_api_route("/api/test-boom", boom, methods=["POST"])
    with TestClient(app, raise_server_exceptions=False) as c:
        r = c.post("/api/test-boom")
    assert r.status_code == 500 and r.json()["error"] == "internal_error"
    rid = r.headers["X-Request-ID"]
    assert rid in r.json()["detail"]
    rows = [json.loads(line) for line in captured.lines]
    error = next(row for row in rows if row["msg"] == "api.error.unexpected")
    assert error["request_id"] == rid and "RuntimeError: a bug" in error["exc"]
    request = next(row for row in rows if row.get("msg") == "http.request")
    assert request["request_id"] == rid and request["status"] == 500
