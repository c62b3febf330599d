"""Files that declare more than they hold: what a decompression bomb looks like up to the point
where a decoder allocates it."""

from __future__ import annotations

import struct
import zlib

import cv2

from tests.queries.pngs import SIGNATURE, chunk
from tests.videos import frame_image


def png_declaring(width: int, height: int) -> bytes:
    """A PNG header declaring ``width``×``height`` RGB, followed by a little image data: what a
    bomb looks like up to the point where a decoder allocates the whole image."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    idat = chunk(b"IDAT", zlib.compress(bytes(4096)))
    return SIGNATURE + chunk(b"IHDR", ihdr) + idat + chunk(b"IEND", b"")


def jpeg_declaring(width: int, height: int, progressive: bool = False) -> bytes:
    """A real JPEG whose frame header is rewritten to declare another size."""
    ok, buf = cv2.imencode(
        ".jpg", frame_image(0, 64, 48), [cv2.IMWRITE_JPEG_PROGRESSIVE, int(progressive)]
    )
    assert ok
    data = bytearray(buf.tobytes())
    sof = data.find(b"\xff\xc2" if progressive else b"\xff\xc0")
    struct.pack_into(">HH", data, sof + 5, height, width)
    return bytes(data)
