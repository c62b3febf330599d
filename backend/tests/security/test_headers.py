"""Issue 9 item 10: security headers, Secure cookies in production."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.conftest import ADMIN_PASSWORD
from tracklabel.api.app import create_app
from tracklabel.db import Database
from tracklabel.settings import Settings

PROD_SECRET = "a-production-secret-that-is-long-enough-0123456789"


def test_every_response_carries_the_security_headers(client: TestClient, admin: int) -> None:
    for r in [
        client.get("/healthz"),
        client.get("/api/auth/me"),  # 401
        client.post("/api/auth/login", json={"username": "admin", "password": ADMIN_PASSWORD}),
        client.get("/api/openapi.json"),
        client.get("/anything"),  # the SPA (not built here: 503)
    ]:
        h = r.headers
        assert h["x-content-type-options"] == "nosniff"
        assert h["referrer-policy"] == "no-referrer"
        assert h["x-frame-options"] == "DENY"
        csp = h["content-security-policy"]
        assert "default-src 'self'" in csp and "script-src 'self'" in csp
        assert "frame-ancestors 'none'" in csp and "object-src 'none'" in csp
        assert "unsafe-inline" not in csp and "unsafe-eval" not in csp


def test_crowd_pages_may_be_framed_by_the_crowd_platform_only(client: TestClient) -> None:
    for path in ["/c/abc.def", "/w/abc.def", "/work/3"]:
        h = client.get(path).headers
        assert "x-frame-options" not in h
        assert "frame-ancestors 'self' https://worker.mturk.com" in h["content-security-policy"]
    assert client.get("/campaigns/3").headers["x-frame-options"] == "DENY"


def test_cookies_are_secure_by_default_in_production(settings: Settings, db: Database) -> None:
    prod = settings.model_copy(update={"env": "production", "secret_key": PROD_SECRET})
    assert prod.secure_cookies and not settings.secure_cookies
    assert Settings(env="production", secret_key=PROD_SECRET).secure_cookies
    assert not Settings(
        env="production", secret_key=PROD_SECRET, cookie_secure=False
    ).secure_cookies
    from tracklabel.auth import service

    with db.session() as s:
        service.create_user(s, username="boss", password="boss-password", role=service.Role.admin)
    client = TestClient(create_app(prod, db=db), base_url="https://testserver")
    r = client.post("/api/auth/login", json={"username": "boss", "password": "boss-password"})
    assert r.status_code == 200
    cookie = r.headers["set-cookie"]
    assert "Secure" in cookie and "HttpOnly" in cookie and "SameSite=lax" in cookie
    assert r.headers["strict-transport-security"].startswith("max-age=")
