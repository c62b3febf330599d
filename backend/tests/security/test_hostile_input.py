"""Issue 9 item 1: no request, however odd its ids, tokens or bytes, gets a 500.

Every route of the route table is tried, so a route added later is covered without an edit.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from tests.conftest import ADMIN_PASSWORD, login
from tracklabel.api.app import create_app
from tracklabel.auth import service as auth_service
from tracklabel.db import Database
from tracklabel.settings import Settings

HUGE = [2**31, 2**63, 10**30]
BAD_TOKENS = ["é", "caf\u00e9.abc", "abc.d\u00e9f", "\u2603\u2603", "a" * 3000 + ".b", "a.b.c"]


def _api_routes(app: FastAPI) -> list[tuple[str, str]]:
    """(method, path) of every operation in the route table (as the OpenAPI lists it)."""
    return [
        (method.upper(), path)
        for path, operations in app.openapi()["paths"].items()
        for method in operations
    ]


def _fill(path: str, value: object) -> str:
    return re.sub(r"\{[^}/]+\}", str(value), path)


def _assert_clean_4xx(r, what: str) -> None:  # type: ignore[no-untyped-def]
    assert 400 <= r.status_code < 500, f"{what}: {r.status_code} {r.text[:200]}"
    body = r.json()
    assert set(body) == {"error", "detail"} and body["detail"], what


def test_ids_beyond_the_database_range_in_every_path(admin_client: TestClient) -> None:
    routes = [(m, p) for m, p in _api_routes(admin_client.app) if "{" in p and "token" not in p]
    assert len(routes) >= 20
    for method, path in routes:
        for value in HUGE:
            r = admin_client.request(method, _fill(path, value), json={})
            _assert_clean_4xx(r, f"{method} {path} with {value}")


def test_ids_beyond_the_range_in_query_strings_and_bodies(admin_client: TestClient) -> None:
    cases = [
        ("GET", "/api/campaigns/1/answers?track_id={v}", None),
        ("POST", "/api/campaigns", {"name": "x", "video_ids": ["{v}"]}),
        ("POST", "/api/campaigns", {"name": "x", "video_ids": [1], "segment_length": "{v}"}),
        ("POST", "/api/videos/1/queries", {"frame": "{v}", "x": 1, "y": 1}),
        ("POST", "/api/videos/1/sampling", {"seed": "{v}"}),
        ("POST", "/api/videos/1/sampling", {"points_per_area": "{v}"}),
        ("POST", "/api/videos/1/sampling/boxes", {"n": 5, "query_frames": ["{v}"]}),
        (
            "POST",
            "/api/phase1/assignments/1/answers",
            {"answers": [{"idempotency_key": "k" * 10, "frame": "{v}", "visible": False}]},
        ),
    ]
    for method, path, body in cases:
        for value in HUGE:
            text = None if body is None else _sub(body, value)
            r = admin_client.request(method, path.format(v=value), json=text)
            _assert_clean_4xx(r, f"{method} {path} {body} with {value}")


def _sub(body: object, value: int) -> object:
    if body == "{v}":
        return value
    if isinstance(body, dict):
        return {k: _sub(v, value) for k, v in body.items()}
    if isinstance(body, list):
        return [_sub(v, value) for v in body]
    return body


def test_tokens_off_the_alphabet_on_every_token_route(admin_client: TestClient) -> None:
    routes = [(m, p) for m, p in _api_routes(admin_client.app) if "{token}" in p]
    assert len(routes) >= 2
    anonymous = TestClient(admin_client.app)
    for client in (admin_client, anonymous):
        for method, path in routes:
            for token in BAD_TOKENS:
                r = client.request(method, _fill(path, token), json={"params": {"workerId": "W"}})
                _assert_clean_4xx(r, f"{method} {path} with {token[:20]!r}")
        for token in BAD_TOKENS:
            r = client.post("/api/auth/worker-link", json={"token": token})
            _assert_clean_4xx(r, f"worker-link with {token[:20]!r}")


def test_odd_bytes_in_session_cookie_and_csrf_header(client: TestClient, admin: int) -> None:
    for value in ["\u00e9t\u00e9".encode(), b"a" * 5000, b"\x7f\xff"]:
        r = client.get("/api/auth/me", headers={"cookie": b"tracklabel_session=" + value})
        _assert_clean_4xx(r, f"cookie {value[:10]!r}")
    login(client, "admin", ADMIN_PASSWORD)
    r = client.post(
        "/api/datasets", json={"name": "x"}, headers={"X-CSRF-Token": "\u00e9".encode()}
    )
    _assert_clean_4xx(r, "csrf header")


@pytest.fixture
def built_app(settings: Settings, db: Database, tmp_path: Path) -> FastAPI:
    dist = tmp_path / "dist"
    (dist / "assets").mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html><title>t</title>")
    (dist / "assets" / "a.js").write_text("console.log(1)")
    return create_app(settings.model_copy(update={"frontend_dist": dist}), db=db)


def test_odd_bytes_in_static_paths(built_app: FastAPI) -> None:
    client = TestClient(built_app)
    for path in [
        "/%00",
        "/assets/a%00.js",
        "/a%00b/c",
        "/" + "x" * 5000,
        "/%ff%fe",
        "/\u00e9",
        "/assets/" + "../" * 30 + "etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
    ]:
        r = client.get(path)
        assert r.status_code < 500, (path, r.status_code)
        assert "root:" not in r.text
    assert client.get("/assets/a.js").text == "console.log(1)"


def test_a_repeated_crash_logs_one_traceback(
    client: TestClient, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    def explode(*_args: object) -> None:
        raise RuntimeError("a bug")

    monkeypatch.setattr(auth_service, "authenticate", explode)
    with caplog.at_level(logging.INFO):
        for _ in range(20):
            r = client.post("/api/auth/login", json={"username": "a", "password": "b"})
            assert r.status_code == 500 and r.json()["error"] == "internal_error"
    errors = [rec for rec in caplog.records if rec.levelno >= logging.ERROR]
    assert len(errors) == 20  # each one is still counted in the log...
    assert sum(1 for rec in errors if rec.exc_info) == 1  # ...with one traceback, not 20
    assert errors[-1].fields["repeat"] == 19  # type: ignore[attr-defined]
    assert errors[-1].fields["request_id"] in r.json()["detail"]  # type: ignore[attr-defined]
