"""A minimal asyncio HTTP/1.1 keep-alive client for load generation.

It costs a small fraction of the CPU httpx would (the load generator shares two cores with
the servers it measures): one connection, requests in sequence, Content-Length bodies only
(what Tracklabel, nginx and uvicorn send for these requests).
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass


@dataclass(frozen=True)
class Reply:
    status: int
    headers: dict[bytes, bytes]  # lower-cased names
    body: bytes


class Connection:
    def __init__(self, host: str, port: int, default_headers: dict[str, str] | None = None):
        self.host, self.port = host, port
        self.default = "".join(f"{k}: {v}\r\n" for k, v in (default_headers or {}).items())
        self._reader: asyncio.StreamReader | None = None
        self._writer: asyncio.StreamWriter | None = None

    def set_headers(self, headers: dict[str, str]) -> None:
        """Headers sent with every request from now on (a session cookie, a CSRF token)."""
        self.default = "".join(f"{k}: {v}\r\n" for k, v in headers.items())

    async def _open(self) -> tuple[asyncio.StreamReader, asyncio.StreamWriter]:
        if self._reader is None or self._writer is None or self._writer.is_closing():
            self._reader, self._writer = await asyncio.open_connection(self.host, self.port)
        return self._reader, self._writer

    async def request(
        self,
        method: str,
        path: str,
        body: bytes = b"",
        headers: dict[str, str] | None = None,
    ) -> Reply:
        reader, writer = await self._open()
        head = self.default + "".join(f"{k}: {v}\r\n" for k, v in (headers or {}).items())
        if body:
            head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
        writer.write(f"{method} {path} HTTP/1.1\r\nHost: {self.host}\r\n{head}\r\n".encode() + body)
        try:
            await writer.drain()
            status_line = await reader.readline()
            if not status_line:
                raise ConnectionError("the server closed the connection")
            reply_headers: dict[bytes, bytes] = {}
            while (line := await reader.readline()) not in (b"\r\n", b""):
                name, _, value = line.partition(b":")
                reply_headers[name.strip().lower()] = value.strip()
            length = int(reply_headers.get(b"content-length", b"0"))
            content = await reader.readexactly(length) if length else b""
        except (ConnectionError, asyncio.IncompleteReadError):
            self.close()
            raise
        if reply_headers.get(b"connection", b"").lower() == b"close":
            self.close()
        return Reply(int(status_line.split()[1]), reply_headers, content)

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
        self._reader = self._writer = None
