"""The route class every API router uses."""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from typing import Any

from fastapi.routing import APIRoute
from sqlalchemy.orm import Session


def _commit_when_done(endpoint: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(endpoint)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        result = endpoint(*args, **kwargs)
        for value in kwargs.values():
            if isinstance(value, Session):
                value.commit()
        return result

    return wrapper


class TransactionalRoute(APIRoute):
    """A sync endpoint commits the request's session in its own thread, as it returns.

    FastAPI serialises a sync endpoint's response in another pool thread, and only then
    closes the request's dependencies. Were the commit left to the session dependency, a
    SQLite transaction would keep the write lock while waiting for a free thread, and when
    every thread is waiting for that lock, nobody moves: committing here releases the lock
    first. The dependency still rolls back if the endpoint raises. (functools.wraps keeps
    the signature FastAPI reads the parameters from.)
    """

    def __init__(self, path: str, endpoint: Callable[..., Any], **kwargs: Any) -> None:
        if not inspect.iscoroutinefunction(endpoint):
            endpoint = _commit_when_done(endpoint)
        super().__init__(path, endpoint, **kwargs)
