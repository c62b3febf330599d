from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from tests.conftest import ADMIN_PASSWORD, REFINER_PASSWORD, login
from tracklabel.auth import service
from tracklabel.db import Database
from tracklabel.settings import Settings


def test_login_sets_an_httponly_lax_cookie(client: TestClient, admin: int) -> None:
    r = client.post("/api/auth/login", json={"username": "admin", "password": ADMIN_PASSWORD})
    assert r.status_code == 200
    body = r.json()
    assert body["user"]["role"] == "admin" and body["user"]["username"] == "admin"
    assert len(body["csrf_token"]) >= 20
    cookie = r.headers["set-cookie"]
    assert cookie.startswith("tracklabel_session=")
    assert "HttpOnly" in cookie and "SameSite=lax" in cookie and "Path=/" in cookie
    me = client.get("/api/auth/me")
    assert me.status_code == 200 and me.json()["csrf_token"] == body["csrf_token"]


def test_wrong_password_and_unknown_user_look_the_same(client: TestClient, admin: int) -> None:
    a = client.post("/api/auth/login", json={"username": "admin", "password": "nope-nope"})
    b = client.post("/api/auth/login", json={"username": "ghost", "password": "nope-nope"})
    assert a.status_code == b.status_code == 401
    assert (
        a.json()
        == b.json()
        == {"error": "invalid_credentials", "detail": "wrong username or password"}
    )
    assert "set-cookie" not in a.headers


def test_passwords_are_argon2_hashed(db: Database, admin: int) -> None:
    from tracklabel.auth.models import User

    with db.session() as s:
        user = s.get(User, admin)
        assert user is not None and user.password_hash is not None
        assert user.password_hash.startswith("$argon2id$")
        assert ADMIN_PASSWORD not in user.password_hash


def test_unauthenticated_requests_get_401(client: TestClient) -> None:
    for path in ["/api/auth/me", "/api/datasets", "/api/videos/1", "/api/videos/1/frames/0"]:
        r = client.get(path)
        assert r.status_code == 401, path
        assert r.json()["error"] == "not_authenticated"


def test_unsafe_methods_need_the_csrf_token(client: TestClient, admin: int) -> None:
    csrf = login(client, "admin", ADMIN_PASSWORD)
    del client.headers["X-CSRF-Token"]
    r = client.post("/api/datasets", json={"name": "x"})
    assert r.status_code == 403 and r.json()["error"] == "csrf_failed"
    r = client.post("/api/datasets", json={"name": "x"}, headers={"X-CSRF-Token": "wrong"})
    assert r.status_code == 403
    r = client.post("/api/datasets", json={"name": "x"}, headers={"X-CSRF-Token": csrf})
    assert r.status_code == 201
    # reads need no token
    assert client.get("/api/datasets").status_code == 200


def test_logout_ends_the_session(client: TestClient, admin: int) -> None:
    login(client, "admin", ADMIN_PASSWORD)
    cookie = client.cookies.get("tracklabel_session")
    assert client.post("/api/auth/logout").status_code == 204
    client.cookies.set("tracklabel_session", cookie or "")
    assert client.get("/api/auth/me").status_code == 401


def test_roles_are_checked(client: TestClient, admin: int, refiner: int) -> None:
    login(client, "refiner", REFINER_PASSWORD)
    assert client.get("/api/refine/home").status_code == 200
    assert client.get("/api/datasets").status_code == 403
    r = client.post("/api/datasets", json={"name": "x"})
    assert r.status_code == 403 and "admin role" in r.json()["detail"]
    assert client.post("/api/workers", json={"display_name": "w"}).status_code == 403


def test_worker_signed_link(client: TestClient, admin: int, settings: Settings) -> None:
    login(client, "admin", ADMIN_PASSWORD)
    r = client.post("/api/workers", json={"display_name": "Ada"})
    assert r.status_code == 201
    link = r.json()["link"]
    token = link.rsplit("/w/", 1)[1]
    client.cookies.clear()
    del client.headers["X-CSRF-Token"]
    r = client.post("/api/auth/worker-link", json={"token": token})
    assert r.status_code == 200
    assert r.json()["user"]["role"] == "worker" and r.json()["user"]["display_name"] == "Ada"
    # a worker is not staff
    assert client.get("/api/datasets").status_code == 403
    # a tampered or foreign token is refused
    client.cookies.clear()
    bad = token[:-2] + ("AA" if not token.endswith("AA") else "BB")
    r = client.post("/api/auth/worker-link", json={"token": bad})
    assert r.status_code == 401 and r.json()["error"] == "invalid_link"
    other_secret = service.worker_link_token("another-secret", _fake_worker(r))
    assert client.post("/api/auth/worker-link", json={"token": other_secret}).status_code == 401


def _fake_worker(_r: object):  # type: ignore[no-untyped-def]
    from tracklabel.auth.models import Role, User

    return User(id=1, display_name="x", role=Role.worker)


def test_malformed_payloads_get_422_json(client: TestClient) -> None:
    r = client.post("/api/auth/login", json={"username": "a"})
    assert r.status_code == 422
    assert r.json()["error"] == "invalid_request" and "password" in r.json()["detail"]


def test_unknown_api_route_is_json_404(client: TestClient) -> None:
    r = client.get("/api/nothing-here")
    assert r.status_code == 404 and r.json()["error"] == "not_found"


def test_an_unexpected_error_is_json_500(
    app,
    admin: int,
    monkeypatch: pytest.MonkeyPatch,  # type: ignore[no-untyped-def]
) -> None:
    from tracklabel.media import repository

    def broken(_session: object) -> None:
        raise RuntimeError("a bug")

    monkeypatch.setattr(repository, "list_datasets_with_counts", broken)
    with TestClient(app, raise_server_exceptions=False) as c:
        login(c, "admin", ADMIN_PASSWORD)
        r = c.get("/api/datasets")
    assert r.status_code == 500
    rid = r.headers["X-Request-ID"]
    assert r.json() == {
        "error": "internal_error",
        "detail": f"something went wrong on the server; it was logged (request {rid})",
    }


def test_production_hashes_use_argon2s_default_cost() -> None:
    """The suite hashes at argon2's cheapest cost (conftest); the app itself, in a process of
    its own, hashes at RFC 9106's low-memory profile (64 MiB, 3 passes, 4 lanes)."""
    import subprocess
    import sys

    done = subprocess.run(
        [
            sys.executable,
            "-c",
            "from tracklabel.auth import passwords; print(passwords.hash_password('pw-pw-pw-pw'))",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stdout.startswith("$argon2id$v=19$m=65536,t=3,p=4$"), done.stdout
