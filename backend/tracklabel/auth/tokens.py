"""Signed, URL-safe tokens for crowd workers' personal links (HMAC-SHA256)."""

from __future__ import annotations

import base64
import hashlib
import hmac
import re
import secrets

# What sign() produces: URL-safe base64 (no padding), a dot, URL-safe base64.
_TOKEN_RE = re.compile(r"^[A-Za-z0-9_\-]+\.[A-Za-z0-9_\-]+$", re.ASCII)


def _b64(data: bytes) -> str:
    return base64.urlsafe_b64encode(data).rstrip(b"=").decode()


def _unb64(text: str) -> bytes:
    return base64.urlsafe_b64decode(text + "=" * (-len(text) % 4))


def _mac(secret: str, purpose: str, payload: str) -> str:
    key = hashlib.sha256(f"{purpose}:{secret}".encode()).digest()
    return _b64(hmac.new(key, payload.encode(), hashlib.sha256).digest()[:24])


def sign(secret: str, purpose: str, value: str) -> str:
    payload = _b64(value.encode())
    return f"{payload}.{_mac(secret, purpose, payload)}"


def unsign(secret: str, purpose: str, token: str) -> str | None:
    """The signed value, or None when the token was not made with this secret and purpose
    (including any text that is not in the token alphabet: compare_digest refuses non-ASCII
    strings with a TypeError)."""
    if len(token) > 2048 or not _TOKEN_RE.match(token):
        return None
    payload, _sep, mac = token.partition(".")
    if not hmac.compare_digest(mac, _mac(secret, purpose, payload)):
        return None
    try:
        return _unb64(payload).decode()
    except (ValueError, UnicodeDecodeError):
        return None


def random_token(nbytes: int = 32) -> str:
    return secrets.token_urlsafe(nbytes)


def digest(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()
