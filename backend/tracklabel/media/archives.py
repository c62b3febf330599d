"""Reading the members of an uploaded zip (frames or masks) without losing or inventing data.

Members are read by name from the archive, never extracted. A name that would climb out of the
archive or is absolute (``../x.png``, ``/etc/x``, ``C:\\x``) makes the whole archive refused: such
an archive was made by mistake or with intent, and quietly reducing its names to base names once
turned ``../3.jpg`` and ``3.jpg`` into one frame. The images must all sit in one folder, for the
same reason. Hidden files and macOS's ``__MACOSX/`` resource forks are not content and are skipped.
"""

from __future__ import annotations

import re
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

# One member inside an uploaded archive, uncompressed: far above any real frame or mask (an 8K
# RGB PNG is ~100 MB), far below what a zip bomb expands to.
MAX_ARCHIVE_MEMBER_BYTES = 512 * 1024 * 1024

_DRIVE = re.compile(r"^[A-Za-z]:")


class ArchiveError(Exception):
    """The archive cannot be used; the message says why, for the person who gave it."""


@dataclass(frozen=True)
class Member:
    folder: str  # "" at the root, else "a/b"
    name: str  # the base name
    info: zipfile.ZipInfo


def _unsafe(raw: str) -> bool:
    if not raw or raw.startswith(("/", "\\")) or "\\" in raw or _DRIVE.match(raw):
        return True
    if any(ord(c) < 32 or c == "\x7f" for c in raw):
        return True
    return ".." in raw.split("/")


def _hidden(parts: list[str]) -> bool:
    return parts[0] == "__MACOSX" or any(p.startswith(".") for p in parts)


def open_zip(path: Path, origin: str) -> zipfile.ZipFile:
    try:
        return zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError) as exc:
        raise ArchiveError(f"{origin} is not a readable zip archive") from exc


def list_members(
    archive: zipfile.ZipFile, origin: str, wanted: Callable[[str], bool]
) -> dict[str, Member]:
    """The members whose base name ``wanted`` accepts, by base name, all from one folder.

    Refuses the archive when any member's name is unsafe, when wanted files sit in more than
    one folder, or when two have the same name."""
    found: dict[str, Member] = {}
    folders: set[str] = set()
    for info in archive.infolist():
        raw = info.filename
        if _unsafe(raw):
            raise ArchiveError(
                f"{origin} holds the member name {raw!r}, which points outside the archive "
                "or is absolute; the archive is refused (nothing was stored)"
            )
        parts = [p for p in raw.split("/") if p not in ("", ".")]
        if info.is_dir() or not parts or _hidden(parts) or not wanted(parts[-1]):
            continue
        member = Member("/".join(parts[:-1]), parts[-1], info)
        if member.name in found:
            raise ArchiveError(
                f"{origin}: {found[member.name].info.filename} and {raw} have the same name"
            )
        found[member.name] = member
        folders.add(member.folder)
    if len(folders) > 1:
        shown = ", ".join(sorted(f"{f}/" if f else "the top level" for f in folders)[:5])
        raise ArchiveError(
            f"{origin}: the images are in more than one folder ({shown}); put one "
            "sequence's files in one folder"
        )
    return found


def read_member(archive: zipfile.ZipFile, member: Member, origin: str) -> bytes:
    """A member's bytes, refusing one that would expand beyond any real image."""
    info = member.info
    if info.file_size > MAX_ARCHIVE_MEMBER_BYTES:
        raise ArchiveError(
            f"{origin}: {member.name} expands to {info.file_size / 1e6:.0f} MB, "
            f"more than an image can be (limit {MAX_ARCHIVE_MEMBER_BYTES / 1e6:.0f} MB)"
        )
    try:
        with archive.open(info) as f:
            # Read one byte past the declared size: a lying header cannot make it expand more.
            data = f.read(MAX_ARCHIVE_MEMBER_BYTES + 1)
    except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError) as exc:
        raise ArchiveError(f"{origin}: the archive is damaged at {member.name} ({exc})") from exc
    if len(data) > MAX_ARCHIVE_MEMBER_BYTES:
        raise ArchiveError(f"{origin}: {member.name} expands beyond what an image can be")
    return data
