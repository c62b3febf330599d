"""Accounts in the admin UI: list, create staff, disable (ending sessions at once), re-enable."""

from __future__ import annotations

from fastapi.testclient import TestClient

from tests.conftest import ADMIN_PASSWORD, REFINER_PASSWORD, login
from tracklabel.auth.models import AuthSession
from tracklabel.db import Database


def _sessions_of(db: Database, user_id: int) -> int:
    with db.session() as s:
        return s.query(AuthSession).filter(AuthSession.user_id == user_id).count()


def test_admin_creates_a_refiner_who_can_log_in(
    admin_client: TestClient, app: object, db: Database
) -> None:
    r = admin_client.post(
        "/api/users",
        json={"username": "rita", "password": "rita-password-1", "role": "refiner"},
    )
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["role"] == "refiner" and body["is_active"] is True and body["link"] is None
    assert body["display_name"] == "rita"
    listed = admin_client.get("/api/users", params={"role": "refiner"}).json()
    assert [u["username"] for u in listed["items"]] == ["rita"] and listed["total"] == 1
    with TestClient(app) as other:  # type: ignore[arg-type]
        login(other, "rita", "rita-password-1")
        assert other.get("/api/auth/me").json()["user"]["role"] == "refiner"


def test_staff_creation_is_checked(admin_client: TestClient) -> None:
    bad = [
        ({"username": "w", "password": "long-enough-1", "role": "worker"}, 422),
        ({"username": "a b", "password": "long-enough-1", "role": "refiner"}, 400),
        ({"username": "short", "password": "x", "role": "refiner"}, 400),
        ({"username": "admin", "password": "long-enough-1", "role": "admin"}, 409),
    ]
    for body, code in bad:
        r = admin_client.post("/api/users", json=body)
        assert r.status_code == code, (body, r.text)
    users = admin_client.get("/api/users").json()
    assert users["total"] == 1  # only the admin: nothing partial was stored


def test_disabling_an_account_ends_its_sessions_at_once(
    admin_client: TestClient, app: object, db: Database, refiner: int
) -> None:
    with TestClient(app) as r1, TestClient(app) as r2:  # type: ignore[arg-type]
        login(r1, "refiner", REFINER_PASSWORD)
        login(r2, "refiner", REFINER_PASSWORD)
        assert r1.get("/api/refine/home").status_code == 200
        assert _sessions_of(db, refiner) == 2
        r = admin_client.patch(f"/api/users/{refiner}", json={"is_active": False})
        assert r.status_code == 200 and r.json()["is_active"] is False
        assert _sessions_of(db, refiner) == 0
        for c in (r1, r2):
            assert c.get("/api/refine/home").status_code == 401
        again = r1.post(
            "/api/auth/login", json={"username": "refiner", "password": REFINER_PASSWORD}
        )
        assert again.status_code == 403
        # Re-enabled: the same password works again.
        assert admin_client.patch(f"/api/users/{refiner}", json={"is_active": True}).json()[
            "is_active"
        ]
        login(r1, "refiner", REFINER_PASSWORD)
        assert r1.get("/api/refine/home").status_code == 200


def test_a_disabled_worker_link_stops_working(admin_client: TestClient, app: object) -> None:
    worker = admin_client.post("/api/workers", json={"display_name": "Ada"}).json()
    token = worker["link"].rsplit("/w/", 1)[1]
    with TestClient(app) as w:  # type: ignore[arg-type]
        assert w.post("/api/auth/worker-link", json={"token": token}).status_code == 200
        assert w.get("/api/auth/me").status_code == 200
        listed = admin_client.get("/api/users", params={"role": "worker"}).json()["items"]
        assert [u["link"] for u in listed] == [worker["link"]]
        admin_client.patch(f"/api/users/{worker['id']}", json={"is_active": False})
        assert w.get("/api/auth/me").status_code == 401
        assert w.post("/api/auth/worker-link", json={"token": token}).status_code == 403


def test_an_admin_cannot_disable_themselves(admin_client: TestClient, admin: int) -> None:
    r = admin_client.patch(f"/api/users/{admin}", json={"is_active": False})
    assert r.status_code == 409 and "your own account" in r.json()["detail"]
    assert admin_client.get("/api/auth/me").status_code == 200


def test_rename_search_and_paging(admin_client: TestClient) -> None:
    ids = [
        admin_client.post("/api/workers", json={"display_name": f"crowd {i}"}).json()["id"]
        for i in range(5)
    ]
    r = admin_client.patch(f"/api/users/{ids[0]}", json={"display_name": "  Grace  "})
    assert r.json()["display_name"] == "Grace"
    found = admin_client.get("/api/users", params={"search": "grace"}).json()
    assert [u["id"] for u in found["items"]] == [ids[0]]
    page = admin_client.get("/api/users", params={"role": "worker", "limit": 2, "offset": 2})
    assert page.json()["total"] == 5
    assert [u["id"] for u in page.json()["items"]] == [ids[2], ids[1]]
    # "%" and "_" are literal in a search, not wildcards.
    assert admin_client.get("/api/users", params={"search": "%"}).json()["total"] == 0


def test_accounts_are_for_admins_and_unknown_ids_are_404(
    client: TestClient, admin: int, refiner: int
) -> None:
    login(client, "refiner", REFINER_PASSWORD)
    assert client.get("/api/users").status_code == 403
    assert client.patch(f"/api/users/{admin}", json={"is_active": False}).status_code == 403
    assert (
        client.post(
            "/api/users", json={"username": "x1", "password": "long-enough-1", "role": "admin"}
        ).status_code
        == 403
    )
    login(client, "admin", ADMIN_PASSWORD)
    assert client.patch("/api/users/999999", json={"is_active": False}).status_code == 404
    assert client.patch(f"/api/users/{2**40}", json={"is_active": False}).status_code == 422
