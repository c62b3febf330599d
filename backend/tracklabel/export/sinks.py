"""Where export entries go: a directory, a zip streamed chunk by chunk, or a pipe from a writer.

The zip is written to an object without ``seek``/``tell``, so :mod:`zipfile` puts each entry's
sizes in a data descriptor after its data and never goes back; what it has written so far is
handed out after every entry (or every megabyte), so the archive is never whole in memory.
"""

from __future__ import annotations

import datetime as dt
import queue
import shutil
import threading
import uuid
import zipfile
from collections.abc import Callable, Generator, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Protocol

from tracklabel.export.itto_layout import Entry

CHUNK = 1 << 20
BytesLike = bytes | bytearray | memoryview


class Writable(Protocol):
    def write(self, data: bytes, /) -> int: ...


def write_directory(entries: Iterable[Entry], root: Path) -> None:
    for entry in entries:
        path = root.joinpath(*entry.name.split("/"))
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as f:
            for chunk in entry.chunks:
                f.write(chunk)


@contextmanager
def replacing(out: Path, *, directory: bool) -> Iterator[Path]:
    """A temporary path next to ``out`` that becomes ``out`` when the block succeeds, so a failed
    export leaves nothing half-written behind. ``out`` may exist only as an empty directory."""
    if directory and out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise FileExistsError(f"{out} exists and is not an empty directory")
    if not directory and out.is_dir():
        raise FileExistsError(f"{out} is a directory")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial-{uuid.uuid4().hex[:8]}")
    if directory:
        tmp.mkdir()
    try:
        yield tmp
        if directory and out.exists():
            out.rmdir()
        tmp.replace(out)
    except BaseException:
        if tmp.is_dir():
            shutil.rmtree(tmp, ignore_errors=True)
        else:
            tmp.unlink(missing_ok=True)
        raise


class _Chunks:
    """A write-only file without ``seek``/``tell`` that keeps what was written until drained."""

    def __init__(self) -> None:
        self._parts: list[bytes] = []
        self.pending = 0

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass

    def write(self, data: BytesLike) -> int:
        part = bytes(data)
        self._parts.append(part)
        self.pending += len(part)
        return len(part)

    def drain(self) -> bytes:
        out = b"".join(self._parts)
        self._parts.clear()
        self.pending = 0
        return out


def stream_zip(entries: Iterable[Entry], prefix: str = "") -> Iterator[bytes]:
    """The zip of ``entries`` (names prefixed with ``prefix``) as a stream of byte chunks."""
    sink = _Chunks()
    stamp = dt.datetime.now().timetuple()[:6]
    with zipfile.ZipFile(sink, "w") as zf:
        for entry in entries:
            info = zipfile.ZipInfo(prefix + entry.name, date_time=stamp)
            info.compress_type = zipfile.ZIP_DEFLATED if entry.compress else zipfile.ZIP_STORED
            chunks = entry.chunks
            sized = isinstance(chunks, list | tuple)
            if sized:
                info.file_size = sum(len(c) for c in chunks)
            # An entry of unknown size might pass 4 GiB, so it gets zip64 sizes up front.
            with zf.open(info, "w", force_zip64=not sized) as dest:
                for chunk in chunks:
                    dest.write(chunk)
                    if sink.pending >= CHUNK:
                        yield sink.drain()
            if sink.pending:
                yield sink.drain()
    if sink.pending:
        yield sink.drain()


class _Cancelled(Exception):
    pass


class _QueueWriter:
    def __init__(self, out: queue.Queue[Any], cancelled: threading.Event) -> None:
        self._out = out
        self._cancelled = cancelled

    def flush(self) -> None:
        pass

    def write(self, data: BytesLike) -> int:
        view = memoryview(data).cast("B")
        for start in range(0, len(view), CHUNK):
            part = bytes(view[start : start + CHUNK])
            while True:
                if self._cancelled.is_set():
                    raise _Cancelled
                try:
                    self._out.put(part, timeout=0.5)
                    break
                except queue.Full:
                    continue
        return len(view)


_DONE = object()


def stream_writer(
    write: Callable[[Writable], None], depth: int = 8
) -> Generator[bytes, None, None]:
    """Run ``write(file)`` in a thread and yield what it writes, at most ``depth`` chunks ahead.

    For writers that cannot be suspended between files (the pickler writes a whole object in one
    call). If the consumer stops early, the writer is stopped at its next write.
    """
    out: queue.Queue[Any] = queue.Queue(depth)
    cancelled = threading.Event()

    def run() -> None:
        try:
            write(_QueueWriter(out, cancelled))
            result: Any = _DONE
        except _Cancelled:
            return
        except BaseException as exc:
            result = exc
        while not cancelled.is_set():
            try:
                out.put(result, timeout=0.5)
                return
            except queue.Full:
                continue

    thread = threading.Thread(target=run, name="export-writer", daemon=True)
    thread.start()
    try:
        while True:
            item = out.get()
            if item is _DONE:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        cancelled.set()
        thread.join(timeout=5)
