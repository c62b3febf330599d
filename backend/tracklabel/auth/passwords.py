"""Argon2id password hashing."""

from __future__ import annotations

from argon2 import Parameters, PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError

# argon2-cffi's defaults (RFC 9106's low-memory profile: t=3, m=64 MiB, p=4), ~0.1 s a hash.
_hasher = PasswordHasher()


def use_parameters(parameters: Parameters) -> None:
    """Hash new passwords with other argon2 parameters (the test suite's cheap ones). A hash
    carries its own parameters, so hashes made before still verify."""
    global _hasher
    _hasher = PasswordHasher.from_parameters(parameters)


MIN_PASSWORD_LENGTH = 8


def hash_password(password: str) -> str:
    return _hasher.hash(password)


def verify_password(password_hash: str, password: str) -> bool:
    try:
        return _hasher.verify(password_hash, password)
    except (VerificationError, InvalidHashError):
        return False
