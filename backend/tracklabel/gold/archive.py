"""Unpacking an uploaded .zip of a gold folder (a ``tracklabel synth`` output or CoTracker
sequences) without trusting its member names or sizes."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path, PurePosixPath

from tracklabel.errors import InvalidInput
from tracklabel.gold.kubric import CODE

SAFE_PART = re.compile(r"^[\w][\w.\- ]{0,127}$")
MAX_MEMBERS = 20_000


def unpack_gold_zip(archive: Path, out: Path, max_bytes: int) -> Path:
    """Extract ``archive`` under ``out`` and return the gold folder in it: ``out`` itself, or the
    single folder the archive holds. Refuses unsafe names, too many members and expansions over
    ``max_bytes`` in total, before writing anything."""
    try:
        zf = zipfile.ZipFile(archive)
    except (zipfile.BadZipFile, OSError) as exc:
        raise InvalidInput(f"{archive.name} is not a readable zip archive", code=CODE) from exc
    with zf:
        infos = [i for i in zf.infolist() if not i.is_dir()]
        if len(infos) > MAX_MEMBERS:
            raise InvalidInput(f"the archive holds over {MAX_MEMBERS} files", code=CODE)
        total = sum(i.file_size for i in infos)
        if total > max_bytes:
            raise InvalidInput(
                f"the archive expands to {total / 1e6:.0f} MB, over the limit of "
                f"{max_bytes / 1e6:.0f} MB",
                code=CODE,
            )
        targets = []
        for info in infos:
            parts = PurePosixPath(info.filename.replace("\\", "/")).parts
            if not parts or any(p in (".", "..") for p in parts) or parts[0] == "/":
                raise InvalidInput(f"archive member {info.filename!r} is not allowed", code=CODE)
            if parts[0] == "__MACOSX" or any(p.startswith(".") for p in parts):
                continue  # macOS resource forks, hidden files
            if not all(SAFE_PART.match(p) for p in parts):
                raise InvalidInput(f"archive member {info.filename!r} is not allowed", code=CODE)
            targets.append((info, out.joinpath(*parts)))
        for info, target in targets:
            target.parent.mkdir(parents=True, exist_ok=True)
            with zf.open(info) as src, target.open("wb") as dst:
                written = 0
                while chunk := src.read(1 << 20):
                    written += len(chunk)
                    if written > info.file_size:  # a member that lies about its size
                        raise InvalidInput(
                            f"archive member {info.filename!r} is damaged", code=CODE
                        )
                    dst.write(chunk)
    entries = [p for p in out.iterdir()]
    if len(entries) == 1 and entries[0].is_dir() and not (out / "meta.json").exists():
        return entries[0]
    return out
