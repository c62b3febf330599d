"""Frame-index stamp: a pixel code in the top-left corner that browser tests can read back.

Layout (all lengths in pixels of the original frame, size W x H):

- block size ``b = 8 * max(1, min(W, H) // 512)`` (8 px up to 1023 px on the short side, 16 px for
  1080p). Multiples of 8 keep block edges on the JPEG 8x8 grid, so re-encoding hardly rings inside.
- the stamp is the square ``[0, 6b) x [0, 6b)``: a white ring ``b`` wide around a 4 x 4 grid of
  ``b x b`` blocks. Block ``k = 4 * r + c`` (row r, column c, both 0..3) covers
  ``x in [(1 + c) b, (2 + c) b)``, ``y in [(1 + r) b, (2 + r) b)``. Black block = bit 1, white = 0.
- bits 0..3 (the top row) are the fixed sync pattern 1, 0, 1, 0;
- bits 4..14 hold the frame index t (0..2047), most significant bit first (bit 4 = 2**10);
- bit 15 is parity: the number of 1 bits among bits 4..15 is even.

Decoding an image of w' x h' pixels that shows a W x H frame scaled (``sx = w' / W``,
``sy = h' / H``; both 1 for an unscaled frame):

1. ``b`` from W, H as above. If ``6b > W`` or ``6b > H``: no stamp (None).
2. Sample one pixel per point ``(x, y)`` given in original pixels: column ``floor(x * sx)``, row
   ``floor(y * sy)``; its value is the mean of R, G, B (alpha ignored). It is *dark* iff the mean is
   below 128.
3. Ring: the 8 points with ``x, y in {0.5b, 3b, 5.5b}`` except ``(3b, 3b)`` must all be light.
4. Block k is sampled at its centre ``x = (1.5 + c) b``, ``y = (1.5 + r) b``; bit k = dark.
5. Bits 0..3 must be 1, 0, 1, 0 and the parity of bits 4..15 even; otherwise None.
6. ``t = sum(bit[4 + i] << (10 - i) for i in 0..10)``.

A frame without a stamp passes steps 3 and 5 by chance with probability about 2**-13 for random
content, so ``None`` is the answer for ordinary frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

GRID = 4
NUM_BITS = GRID * GRID
SYNC_BITS = (1, 0, 1, 0)
DATA_BITS = 11
MAX_STAMP_INDEX = (1 << DATA_BITS) - 1
DARK_BELOW = 128.0


@dataclass(frozen=True)
class StampLayout:
    block: int
    """Block size b in original pixels; the stamp is the square [0, 6b) x [0, 6b)."""

    @property
    def side(self) -> int:
        return (GRID + 2) * self.block

    @property
    def rect(self) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1), half-open, in original pixels."""
        return (0, 0, self.side, self.side)

    def block_centres(self) -> list[tuple[float, float]]:
        b = self.block
        return [((1.5 + k % GRID) * b, (1.5 + k // GRID) * b) for k in range(NUM_BITS)]

    def ring_points(self) -> list[tuple[float, float]]:
        b = self.block
        coords = (0.5 * b, 3.0 * b, 5.5 * b)
        return [(x, y) for y in coords for x in coords if (x, y) != (3.0 * b, 3.0 * b)]


def stamp_layout(width: int, height: int) -> StampLayout:
    return StampLayout(block=8 * max(1, min(width, height) // 512))


def encode_bits(t: int) -> list[int]:
    if not 0 <= t <= MAX_STAMP_INDEX:
        raise ValueError(f"frame index {t} cannot be stamped: it must be in 0..{MAX_STAMP_INDEX}")
    data = [(t >> (DATA_BITS - 1 - i)) & 1 for i in range(DATA_BITS)]
    return [*SYNC_BITS, *data, sum(data) % 2]


def stamp_frame_index(rgb: NDArray[np.uint8], t: int) -> NDArray[np.uint8]:
    """Return a copy of the H x W x 3 frame with frame index t stamped in the top-left corner."""
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"expected an H x W x 3 image, got shape {rgb.shape}")
    height, width = rgb.shape[:2]
    layout = stamp_layout(width, height)
    if layout.side > width or layout.side > height:
        raise ValueError(f"a {width}x{height} frame is too small for a {layout.side} px stamp")
    bits = encode_bits(t)
    out = rgb.copy()
    b = layout.block
    out[: layout.side, : layout.side] = 255
    for k, bit in enumerate(bits):
        if bit:
            r, c = divmod(k, GRID)
            out[(1 + r) * b : (2 + r) * b, (1 + c) * b : (2 + c) * b] = 0
    return out


def read_frame_stamp(
    image: NDArray[np.uint8], frame_size: tuple[int, int] | None = None
) -> int | None:
    """Decode the stamp of an RGB(A) image; frame_size = (W, H) of the original frame if scaled."""
    if image.ndim != 3 or image.shape[2] < 3:
        raise ValueError(f"expected an H x W x 3 (or 4) image, got shape {image.shape}")
    h_img, w_img = image.shape[:2]
    width, height = frame_size if frame_size is not None else (w_img, h_img)
    layout = stamp_layout(width, height)
    if layout.side > width or layout.side > height:
        return None
    sx, sy = w_img / width, h_img / height

    def dark(point: tuple[float, float]) -> bool:
        col = min(int(np.floor(point[0] * sx)), w_img - 1)
        row = min(int(np.floor(point[1] * sy)), h_img - 1)
        return float(image[row, col, :3].astype(np.float64).mean()) < DARK_BELOW

    if any(dark(p) for p in layout.ring_points()):
        return None
    bits = [int(dark(p)) for p in layout.block_centres()]
    if tuple(bits[: len(SYNC_BITS)]) != SYNC_BITS or sum(bits[len(SYNC_BITS) :]) % 2:
        return None
    value = 0
    for bit in bits[len(SYNC_BITS) : len(SYNC_BITS) + DATA_BITS]:
        value = (value << 1) | bit
    return value
