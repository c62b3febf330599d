"""Sign-in brute force (issue 9 item 8): wrong passwords are throttled per account and per
client address (auth.throttle: 5 per account, 50 per address, within 15 minutes), answered with
429 and Retry-After, logged; the right password during a lockout is refused too.

On main before the throttle, each of these sequences got 401 after 401 and then 200."""

from __future__ import annotations

import datetime as dt
import time

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from tests.conftest import ADMIN_PASSWORD, REFINER_PASSWORD
from tracklabel.auth.models import LoginFailure
from tracklabel.db import Database

WINDOW = 900


def attempt(c: TestClient, username: str, password: str) -> tuple[int, str | None]:
    r = c.post("/api/auth/login", json={"username": username, "password": password})
    return r.status_code, r.headers.get("Retry-After")


def age_failures(db: Database, seconds: float) -> None:
    """Move every recorded failure ``seconds`` into the past (time passing, without waiting)."""
    with db.session() as s:
        for failure in s.scalars(select(LoginFailure)):
            failure.created_at -= dt.timedelta(seconds=seconds)


def from_address(app, address: str) -> TestClient:  # type: ignore[no-untyped-def]
    return TestClient(app, client=(address, 40000))


def test_250_wrong_passwords_then_the_right_one_is_still_refused(
    client: TestClient, admin: int, caplog: pytest.LogCaptureFixture
) -> None:
    statuses = [attempt(client, "admin", f"wrong-{i:04d}")[0] for i in range(250)]
    # the probe's sequence: 5 checked and refused, then every further try throttled
    assert statuses[:5] == [401] * 5
    assert set(statuses[5:]) == {429}
    status, retry_after = attempt(client, "admin", ADMIN_PASSWORD)
    assert status == 429
    assert retry_after is not None and 1 <= int(retry_after) <= WINDOW
    r = client.post("/api/auth/login", json={"username": "admin", "password": ADMIN_PASSWORD})
    body = r.json()
    assert body["error"] == "login_throttled"
    assert body["retry_after"] == int(r.headers["Retry-After"])
    assert "set-cookie" not in r.headers
    # every failure and every refusal is logged with the username and the address
    lines = [{"msg": rec.getMessage(), **getattr(rec, "fields", {})} for rec in caplog.records]
    failed = [x for x in lines if x["msg"] == "auth.login.failed"]
    throttled = [x for x in lines if x["msg"] == "auth.login.throttled"]
    assert len(failed) == 5 and len(throttled) == 247
    assert {(x["username"], x["address"]) for x in failed} == {("admin", "testclient")}
    assert {x["by"] for x in throttled} == {"account"}


def test_the_lockout_ends_with_the_window_and_other_accounts_are_not_locked(
    client: TestClient, admin: int, refiner: int, db: Database
) -> None:
    for i in range(5):
        assert attempt(client, "admin", f"wrong-{i}")[0] == 401
    assert attempt(client, "admin", ADMIN_PASSWORD)[0] == 429
    # the same address signs in to another account: only 5 failures came from it
    assert attempt(client, "refiner", REFINER_PASSWORD)[0] == 200
    # 15 minutes later (the failures moved back in time), the right password works...
    age_failures(db, WINDOW + 1)
    assert attempt(client, "admin", ADMIN_PASSWORD)[0] == 200
    # ...and a success clears the account's count: 4 new failures do not lock it
    for i in range(4):
        assert attempt(client, "admin", f"again-{i}")[0] == 401
    assert attempt(client, "admin", ADMIN_PASSWORD)[0] == 200


def test_retry_after_counts_down_to_when_the_oldest_failure_leaves_the_window(
    client: TestClient, admin: int, db: Database
) -> None:
    started = time.monotonic()
    for i in range(5):
        attempt(client, "admin", f"wrong-{i}")
    age_failures(db, 600)  # as if the failures were made 10 minutes ago
    status, retry_after = attempt(client, "admin", ADMIN_PASSWORD)
    took = time.monotonic() - started
    assert status == 429 and retry_after is not None
    # the first failure leaves the 15-minute window 5 minutes after it was made
    assert 300 - took - 1 <= int(retry_after) <= 300


def test_one_address_guessing_over_many_accounts_is_throttled(app, admin: int) -> None:  # type: ignore[no-untyped-def]
    attacker = from_address(app, "203.0.113.7")
    # 50 failures spread over 25 usernames (2 each: no account reaches its own limit)
    statuses = [attempt(attacker, f"user{i // 2}", "guess-guess")[0] for i in range(50)]
    assert statuses == [401] * 50
    status, retry_after = attempt(attacker, "admin", ADMIN_PASSWORD)
    assert status == 429 and retry_after is not None
    # the admin, from another address, is not locked out by it
    assert attempt(from_address(app, "198.51.100.2"), "admin", ADMIN_PASSWORD)[0] == 200
