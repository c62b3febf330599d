"""The sign-in throttle: wrong passwords are counted per account and per client address.

Policy (settings ``login_*``; defaults): within any ``login_window_seconds`` (15 minutes),
5 failures for one username, or 50 from one client address, and every further sign-in for that
username (or from that address) is refused with 429 and Retry-After (the seconds until the
oldest counted failure leaves the window) — the right password included, so guessing on
cannot tell when it hit. Refused attempts are not counted (they check no password), so a lockout
ends on time. A successful sign-in clears its username's failures (not its address's).
Unknown usernames count like known ones: the throttle does not tell which names exist.

Failures live in the database (``login_failures``), so every server process counts the same
ones. Counting and recording are not one atomic step: requests racing in parallel can each
pass the check, so at most (requests in flight) extra guesses get through, never more.
"""

from __future__ import annotations

import datetime as dt
import logging
import math
from dataclasses import dataclass

from sqlalchemy.orm import Session

from tracklabel.auth import repository
from tracklabel.db import utcnow
from tracklabel.errors import TooManyRequests

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LoginPolicy:
    per_account: int = 5
    per_address: int = 50
    window_seconds: int = 900


def retry_after(oldest_counted: dt.datetime, window: dt.timedelta, now: dt.datetime) -> int:
    """Seconds until ``oldest_counted`` (the event whose leaving the window brings a count
    below its limit) leaves it: the Retry-After of a sliding-window throttle."""
    return max(1, math.ceil((oldest_counted + window - now).total_seconds()))


def check(session: Session, policy: LoginPolicy, username: str, address: str) -> None:
    """Raise TooManyRequests when ``username`` or ``address`` has used up its failures."""
    now = utcnow()
    window = dt.timedelta(seconds=policy.window_seconds)
    since = now - window
    for kind, key, limit in (
        ("account", username, policy.per_account),
        ("address", address, policy.per_address),
    ):
        # The failure whose leaving the window brings the count below the limit.
        nth = repository.nth_newest_failure(session, kind, key, since, limit)
        if nth is not None:
            wait = retry_after(nth, window, now)
            log.warning(
                "auth.login.throttled",
                extra={
                    "fields": {
                        "by": kind,
                        "username": username,
                        "address": address,
                        "retry_after": wait,
                    }
                },
            )
            what = "this account" if kind == "account" else "your network address"
            raise TooManyRequests(
                f"too many failed sign-ins for {what}; try again in {wait} s",
                retry_after=wait,
                code="login_throttled",
            )


def record_failure(session: Session, policy: LoginPolicy, username: str, address: str) -> None:
    now = utcnow()
    repository.add_login_failure(session, username, address, now)
    repository.delete_login_failures_before(
        session, now - dt.timedelta(seconds=policy.window_seconds)
    )
    log.warning("auth.login.failed", extra={"fields": {"username": username, "address": address}})


def clear_account(session: Session, username: str) -> None:
    repository.delete_login_failures_of(session, username)
