"""Receiving an uploaded file under a hard size limit, without trusting its name."""

from __future__ import annotations

import math
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath, PureWindowsPath

from starlette.datastructures import UploadFile
from starlette.requests import Request

from tracklabel.api.limits import UPLOAD_MARK
from tracklabel.errors import InvalidInput, PayloadTooLarge, UnsupportedMedia
from tracklabel.media.decode import VIDEO_SUFFIXES
from tracklabel.media.storage import MediaStore

ACCEPTED_SUFFIXES = VIDEO_SUFFIXES | {".zip"}


@dataclass(frozen=True)
class Upload:
    path: Path
    filename: str
    name: str | None
    fps: float | None
    # Every text field of the form, stripped (empty ones left out).
    fields: dict[str, str]


def _too_large(limit: int) -> PayloadTooLarge:
    return PayloadTooLarge(f"the upload is over the limit of {limit / 1e6:.1f} MB")


def _clean_filename(raw: str | None) -> str:
    # Browsers send a bare name, but some tools send a path; keep only the last part.
    name = PureWindowsPath(PurePosixPath(raw or "").name).name.strip()
    return "".join(c for c in name if c.isprintable())[:255]


@asynccontextmanager
async def receive_upload(
    request: Request,
    store: MediaStore,
    limit: int,
    accepted: frozenset[str] | set[str] = ACCEPTED_SUFFIXES,
) -> AsyncIterator[Upload]:
    # The whole body is limited to ``limit + MULTIPART_OVERHEAD`` as it streams in
    # (api.limits, for the routes that declare multipart_body()); the file itself to ``limit``.
    form = await request.form(max_files=1, max_fields=10)
    target: Path | None = None
    try:
        file = form.get("file")
        if not isinstance(file, UploadFile):
            raise InvalidInput("send the video in a form field named 'file'", code="no_file")
        filename = _clean_filename(file.filename)
        suffix = Path(filename).suffix.lower()
        if suffix not in accepted:
            names = ", ".join(sorted(s.lstrip(".") for s in accepted))
            what = "a video or a frame archive" if accepted == ACCEPTED_SUFFIXES else "accepted"
            raise UnsupportedMedia(f"{filename or 'the file'} is not {what} (accepted: {names})")
        target = store.new_upload_path(suffix)
        written = 0
        with target.open("wb") as out:
            while chunk := await file.read(1 << 20):
                written += len(chunk)
                if written > limit:
                    raise _too_large(limit)
                out.write(chunk)
        if written == 0:
            raise InvalidInput(f"{filename} is empty", code="not_decodable")
        fields = {k: t for k, v in form.multi_items() if (t := _text(v)) is not None}
        yield Upload(target, filename, _text(form.get("name")), _fps(form.get("fps")), fields)
    finally:
        await form.close()
        if target is not None:
            target.unlink(missing_ok=True)


def _text(value: object) -> str | None:
    return value.strip() or None if isinstance(value, str) else None


def _fps(value: object) -> float | None:
    text = _text(value)
    if text is None:
        return None
    try:
        fps = float(text)
    except ValueError as exc:
        raise InvalidInput(f"fps {text!r} is not a number") from exc
    if not math.isfinite(fps):
        raise InvalidInput("fps must be a finite number")
    return fps


def multipart_body(**fields: str) -> dict[str, object]:
    """OpenAPI for an upload endpoint that reads its form itself: a required ``file`` and
    optional fields of the given JSON types. It also gives the route the upload body limit
    (api.limits) instead of the small one for JSON."""
    properties: dict[str, object] = {"file": {"type": "string", "format": "binary"}}
    properties.update({name: {"type": kind} for name, kind in fields.items()})
    schema = {"type": "object", "required": ["file"], "properties": properties}
    return {
        UPLOAD_MARK: True,
        "requestBody": {"required": True, "content": {"multipart/form-data": {"schema": schema}}},
    }
