"""The server's logging: one JSON object per line on stderr (or plain text, for reading by eye).

Records are formatted where they are logged and written by a thread of their own: a request
never waits for a slow reader of stderr (a pipe to a log shipper that falls behind).
Structured fields travel in ``extra={"fields": {...}}``.
"""

from __future__ import annotations

import atexit
import datetime as dt
import json
import logging
import logging.handlers
import queue
import sys
import threading
from typing import Any, Literal

LogFormat = Literal["json", "text"]

_configured: logging.Handler | None = None
_guard = threading.Lock()


class JsonFormatter(logging.Formatter):
    """``{"ts", "level", "logger", "msg", ...fields, "exc"?}`` on one line."""

    def format(self, record: logging.LogRecord) -> str:
        out: dict[str, Any] = {
            "ts": dt.datetime.fromtimestamp(record.created, dt.UTC).isoformat(
                timespec="milliseconds"
            ),
            "level": record.levelname.lower(),
            "logger": record.name,
            "msg": record.getMessage(),
        }
        fields = getattr(record, "fields", None)
        if isinstance(fields, dict):
            out.update(fields)
        if record.exc_info:
            out["exc"] = self.formatException(record.exc_info)
        return json.dumps(out, default=str, separators=(",", ":"))


class TextFormatter(logging.Formatter):
    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        line = super().format(record)
        fields = getattr(record, "fields", None)
        if isinstance(fields, dict):
            line += "".join(f" {k}={v}" for k, v in fields.items())
        return line


def formatter(kind: LogFormat) -> logging.Formatter:
    return JsonFormatter() if kind == "json" else TextFormatter()


class _FormattingQueueHandler(logging.handlers.QueueHandler):
    """Formats in the caller's thread (so the record's fields are read as they were), writes
    from the listener's."""

    def prepare(self, record: logging.LogRecord) -> logging.LogRecord:
        line = self.format(record)
        prepared = logging.makeLogRecord({"msg": line, "levelno": record.levelno})
        return prepared


def configure(
    kind: LogFormat = "json", level: int = logging.INFO, *, background: bool = True
) -> None:
    """Send every log record to stderr in ``kind`` format, written by a thread of its own
    unless ``background`` is false; once per process (later calls only change the format)."""
    global _configured
    with _guard:
        if _configured is not None:
            _configured.setFormatter(formatter(kind))
            return
        writer = logging.StreamHandler(sys.stderr)
        handler: logging.Handler
        if background:
            q: queue.SimpleQueue[logging.LogRecord] = queue.SimpleQueue()
            handler = _FormattingQueueHandler(q)
            writer.setFormatter(logging.Formatter("%(message)s"))
            listener = logging.handlers.QueueListener(q, writer)
            listener.start()
            atexit.register(listener.stop)  # writes out what is queued
        else:
            handler = writer
        handler.setFormatter(formatter(kind))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(level)
        _configured = handler


def uvicorn_log_config() -> dict[str, Any]:
    """Uvicorn's loggers without handlers of their own: their records reach the root logger
    and come out in the same format as the application's."""
    return {
        "version": 1,
        "disable_existing_loggers": False,
        "loggers": {
            "uvicorn": {"level": "INFO", "handlers": [], "propagate": True},
            "uvicorn.error": {"level": "INFO", "handlers": [], "propagate": True},
            "uvicorn.access": {"level": "WARNING", "handlers": [], "propagate": True},
        },
    }
