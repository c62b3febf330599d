"""Hand-written PNG files (zlib + struct), so tests do not depend on an image library's encoder."""

from __future__ import annotations

import struct
import zlib

import numpy as np

SIGNATURE = b"\x89PNG\r\n\x1a\n"


def chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def _pack_rows(pixels: np.ndarray, bit_depth: int) -> list[bytes]:
    if bit_depth == 16:
        return [row.astype(">u2").tobytes() for row in pixels]
    if bit_depth == 8:
        return [row.astype(np.uint8).tobytes() for row in pixels]
    per_byte = 8 // bit_depth
    rows = []
    for row in pixels.astype(np.uint8):
        padded = np.zeros(-(-row.size // per_byte) * per_byte, np.uint8)
        padded[: row.size] = row
        groups = padded.reshape(-1, per_byte)
        shifts = bit_depth * np.arange(per_byte - 1, -1, -1)
        rows.append(np.bitwise_or.reduce(groups << shifts, axis=1).astype(np.uint8).tobytes())
    return rows


def _filter(rows: list[bytes], filter_type: int, bpp: int) -> bytes:
    """Apply one PNG filter to every row: 0 none, 1 Sub, 2 Up (enough to exercise unfiltering)."""
    out = []
    prev = bytes(len(rows[0]))
    for row in rows:
        cur = np.frombuffer(row, np.uint8).astype(np.int32)
        if filter_type == 1:
            left = np.concatenate([np.zeros(bpp, np.int32), cur[:-bpp]])
            cur = (cur - left) % 256
        elif filter_type == 2:
            cur = (cur - np.frombuffer(prev, np.uint8).astype(np.int32)) % 256
        out.append(bytes([filter_type]) + cur.astype(np.uint8).tobytes())
        prev = row
    return b"".join(out)


def png_bytes(
    pixels: np.ndarray,
    color_type: int,
    bit_depth: int = 8,
    palette: list[tuple[int, int, int]] | None = None,
    trns: bytes | None = None,
    filter_type: int = 0,
    extra_chunks: tuple[tuple[bytes, bytes], ...] = (),
) -> bytes:
    """A PNG of ``pixels`` ([H, W] for grey/palette, [H, W, C] otherwise)."""
    height, width = pixels.shape[:2]
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[color_type]
    flat = pixels.reshape(height, width * channels)
    bpp = max(1, channels * bit_depth // 8)
    raw = _filter(_pack_rows(flat, bit_depth), filter_type, bpp)
    out = SIGNATURE + chunk(
        b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth, color_type, 0, 0, 0)
    )
    for kind, data in extra_chunks:
        out += chunk(kind, data)
    if palette is not None:
        out += chunk(b"PLTE", bytes(v for rgb in palette for v in rgb))
    if trns is not None:
        out += chunk(b"tRNS", trns)
    return out + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


# The DAVIS palette's first entries (index -> colour); index 0 is black background.
DAVIS_PALETTE = [
    (0, 0, 0),
    (128, 0, 0),
    (0, 128, 0),
    (128, 128, 0),
    (0, 0, 128),
    (128, 0, 128),
    (0, 128, 128),
    (128, 128, 128),
]


def palette_png(ids: np.ndarray, palette: list[tuple[int, int, int]] | None = None, **kw) -> bytes:
    palette = palette if palette is not None else DAVIS_PALETTE
    return png_bytes(ids, 3, 8, palette=palette, **kw)
