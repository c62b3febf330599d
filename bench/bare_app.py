"""The saturation benchmark's yardstick: a bare FastAPI endpoint that inserts one row.

It runs under the same uvicorn settings as ``tracklabel serve`` and on an engine made by
Tracklabel's own ``Database`` (same SQLite pragmas, WAL, pool), so the only difference from the
real save endpoint is everything the real one does besides inserting: session and CSRF checks,
the lease and assignment lookup, validation of the answers, idempotency. Start it with
``BARE_DATABASE_URL=… uvicorn bare_app:app`` from this folder.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from fastapi import FastAPI
from pydantic import BaseModel
from sqlalchemy import text

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "backend"))
from tracklabel.db import Database

db = Database(os.environ["BARE_DATABASE_URL"])
postgres = db.engine.dialect.name == "postgresql"
ID = "id BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY" if postgres else "id INTEGER PRIMARY KEY"
with db.engine.begin() as c:
    c.execute(
        text(
            f"CREATE TABLE IF NOT EXISTS bare_rows ({ID},"
            " idempotency_key VARCHAR(64) NOT NULL UNIQUE,"
            " frame INTEGER NOT NULL, x FLOAT, y FLOAT, visible BOOLEAN NOT NULL)"
        )
    )
INSERT = text(
    "INSERT INTO bare_rows (idempotency_key, frame, x, y, visible) VALUES (:k, :f, :x, :y, :v)"
)

app = FastAPI()


class Row(BaseModel):
    idempotency_key: str
    frame: int
    visible: bool
    x: float | None = None
    y: float | None = None


class Rows(BaseModel):
    answers: list[Row]


@app.get("/healthz")
def healthz() -> dict[str, str]:
    return {"status": "ok"}


@app.post("/rows")
def insert_row(body: Rows) -> dict[str, int]:
    row = body.answers[0]
    values = {"k": row.idempotency_key, "f": row.frame, "x": row.x, "y": row.y, "v": row.visible}
    with db.engine.begin() as c:
        c.execute(INSERT, values)
    return {"stored": 1}
