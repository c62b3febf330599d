"""What an image file declares about itself, read from its header without decoding it.

Decoding allocates width × height × channels bytes whatever the file's size: a 5 KB PNG can
declare 30000 × 30000 pixels (2.7 GB once decoded). So every image is measured here first, and
refused before decoding when it declares more pixels than the configured maximum.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from pathlib import Path

# 8K UHD: the largest frame of the benchmarks' kind of video; TRACKLABEL_MAX_FRAME_PIXELS can
# raise it.
DEFAULT_MAX_FRAME_PIXELS = 7680 * 4320
# A long egocentric clip has tens of thousands of frames; a video with more is refused rather
# than filling the disk (a small file can hold millions of identical frames).
DEFAULT_MAX_FRAMES = 100_000

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JPEG_SOI = b"\xff\xd8"
# Start-of-frame markers (baseline, extended, progressive, lossless; Huffman or arithmetic).
# C4 (DHT), C8 (JPG extension) and CC (DAC) share the range but are not frames.
_SOF_MARKERS = frozenset(range(0xC0, 0xD0)) - {0xC4, 0xC8, 0xCC}
# Markers without a length field: TEM and the restart markers.
_STANDALONE = frozenset({0x01, *range(0xD0, 0xD8)})


@dataclass(frozen=True)
class ImageHeader:
    kind: str  # "jpeg" or "png"
    width: int
    height: int
    # A JPEG every consumer decodes to the same pixels in the same orientation: 8-bit Huffman
    # (baseline, extended or progressive), grey or YCbCr, no EXIF rotation. Only such a file is
    # stored byte for byte; any other is decoded and encoded (a browser, OpenCV and the
    # TAP-Vid reader could otherwise disagree on CMYK, 12-bit, lossless or rotated files).
    plain_jpeg: bool = False

    @property
    def pixels(self) -> int:
        return self.width * self.height


def png_header(data: bytes) -> ImageHeader | None:
    if not data.startswith(PNG_SIGNATURE) or len(data) < 33:
        return None
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR" or length != 13:
        return None
    width, height = struct.unpack(">II", data[16:24])
    return ImageHeader("png", width, height)


def _exif_orientation(segment: bytes) -> int | None:
    """The orientation tag (0x0112) of an APP1 Exif segment's first IFD, if any."""
    if not segment.startswith(b"Exif\0\0") or len(segment) < 14:
        return None
    tiff = segment[6:]
    order = {b"II": "<", b"MM": ">"}.get(tiff[:2])
    if order is None:
        return None
    try:
        (ifd,) = struct.unpack(order + "I", tiff[4:8])
        (count,) = struct.unpack(order + "H", tiff[ifd : ifd + 2])
        for k in range(count):
            entry = tiff[ifd + 2 + 12 * k : ifd + 14 + 12 * k]
            tag, _type, _n, value = struct.unpack(order + "HHIH", entry[:10])
            if tag == 0x0112:
                return int(value)
    except struct.error:
        return None
    return None


def jpeg_header(data: bytes) -> ImageHeader | None:
    """The size in the first start-of-frame segment, walking the marker segments before it."""
    if not data.startswith(JPEG_SOI):
        return None
    pos = 2
    orientation: int | None = None
    while pos + 4 <= len(data):
        if data[pos] != 0xFF:
            return None
        marker = data[pos + 1]
        if marker == 0xFF:  # fill byte
            pos += 1
            continue
        if marker in _STANDALONE:
            pos += 2
            continue
        if marker in (0xD9, 0xDA):  # end of image, or scan data before any frame header
            return None
        (length,) = struct.unpack(">H", data[pos + 2 : pos + 4])
        if length < 2:
            return None
        if marker == 0xE1 and orientation is None:
            orientation = _exif_orientation(data[pos + 4 : pos + 2 + length])
        if marker in _SOF_MARKERS:
            if pos + 10 > len(data):
                return None
            precision, height, width, components = struct.unpack(">BHHB", data[pos + 4 : pos + 10])
            plain = (
                marker in (0xC0, 0xC1, 0xC2)
                and precision == 8
                and components in (1, 3)
                and orientation in (None, 1)
            )
            return ImageHeader("jpeg", width, height, plain)
        pos += 2 + length
    return None


def image_header(data: bytes) -> ImageHeader | None:
    """The kind and declared size of PNG or JPEG bytes; None for anything else (or a header
    too damaged to read)."""
    return png_header(data) or jpeg_header(data)


def size_problem(width: int, height: int, max_pixels: int) -> str | None:
    """Why a frame of this size is refused, or None."""
    if width <= 0 or height <= 0:
        return f"declares a size of {width}×{height}"
    if width * height > max_pixels:
        return (
            f"is {width}×{height} ({width * height / 1e6:.1f} megapixels), over the limit of "
            f"{max_pixels / 1e6:.1f} megapixels per frame (TRACKLABEL_MAX_FRAME_PIXELS)"
        )
    return None


def read_checked(path: Path, max_pixels: int = DEFAULT_MAX_FRAME_PIXELS) -> bytes:
    """A PNG or JPEG file's bytes, once its header shows it is not over ``max_pixels``
    (ValueError naming the file otherwise). Other files are returned for the decoder to judge."""
    data = path.read_bytes()
    header = image_header(data)
    if header is not None:
        problem = size_problem(header.width, header.height, max_pixels)
        if problem is not None:
            raise ValueError(f"{path.name} {problem}")
    return data
