"""Reading mask PNGs: palette index or grey value is the object id, never the colour."""

import struct
import zlib

import cv2
import numpy as np
import pytest

from tests.queries.pngs import DAVIS_PALETTE, chunk, palette_png, png_bytes
from tracklabel.queries.masks import MaskError, decode_mask_png, load_mask_png

IDS = np.array([[0, 1, 2, 3], [3, 2, 1, 0], [7, 7, 0, 5]], np.uint8)


def test_palette_png_gives_indices_not_colours(tmp_path):
    path = tmp_path / "00000.png"
    path.write_bytes(palette_png(IDS))
    # OpenCV alone would expand the palette to colours: the reason for the custom reader.
    assert cv2.imread(str(path), cv2.IMREAD_UNCHANGED).ndim == 3
    mask = load_mask_png(path)
    assert mask.dtype == np.uint8
    np.testing.assert_array_equal(mask, IDS)


def test_palette_with_duplicate_colours_keeps_each_index():
    # Two indices with the same colour: inverting colours could not tell them apart.
    pal = [(0, 0, 0), (9, 9, 9), (9, 9, 9), (9, 9, 9), (0, 0, 0), (1, 2, 3), (4, 5, 6), (0, 0, 0)]
    np.testing.assert_array_equal(decode_mask_png(palette_png(IDS, pal)), IDS)


@pytest.mark.parametrize("filter_type", [1, 2])
def test_filtered_palette_rows(filter_type):
    ids = np.arange(60, dtype=np.uint8).reshape(6, 10) % 8
    data = palette_png(ids, filter_type=filter_type)
    np.testing.assert_array_equal(decode_mask_png(data), ids)


def test_palette_transparency_and_ancillary_chunks_do_not_change_ids():
    data = palette_png(
        IDS, trns=bytes([0, 128]), extra_chunks=((b"gAMA", struct.pack(">I", 45455)),)
    )
    np.testing.assert_array_equal(decode_mask_png(data), IDS)


def test_index_beyond_a_short_palette_is_still_the_index():
    np.testing.assert_array_equal(decode_mask_png(palette_png(IDS, DAVIS_PALETTE[:2])), IDS)


@pytest.mark.parametrize("bit_depth", [1, 2, 4])
def test_low_bit_depth_palette(bit_depth):
    ids = (np.arange(33, dtype=np.uint8).reshape(3, 11) * 5) % (2**bit_depth)
    pal = [(v, v, v) for v in range(2**bit_depth)][::-1]
    np.testing.assert_array_equal(decode_mask_png(png_bytes(ids, 3, bit_depth, pal)), ids)


@pytest.mark.parametrize("bit_depth", [1, 2, 4, 8])
def test_grayscale_value_is_the_id(bit_depth):
    ids = (np.arange(35).reshape(5, 7) * 3) % (2**bit_depth)
    mask = decode_mask_png(png_bytes(ids, 0, bit_depth))
    assert mask.dtype == np.uint8
    np.testing.assert_array_equal(mask, ids)


def test_16_bit_grayscale(tmp_path):
    ids = np.array([[0, 1, 256], [300, 65535, 7]], np.uint16)
    path = tmp_path / "3.png"
    path.write_bytes(png_bytes(ids, 0, 16, filter_type=1))
    mask = load_mask_png(path)
    assert mask.dtype == np.uint16
    np.testing.assert_array_equal(mask, ids)


def test_grayscale_written_by_opencv(tmp_path):
    # libpng's adaptive filters (Paeth, Average) on real encoder output.
    rng = np.random.default_rng(1)
    ids = rng.integers(0, 6, (37, 53)).astype(np.uint16) * 1000
    path = tmp_path / "0.png"
    assert cv2.imwrite(str(path), ids)
    np.testing.assert_array_equal(load_mask_png(path), ids)


@pytest.mark.parametrize(
    ("color_type", "channels", "needle"),
    [(2, 3, "RGB PNG without a palette"), (6, 4, "RGB PNG"), (4, 2, "alpha")],
)
def test_colour_masks_are_refused(color_type, channels, needle):
    pixels = np.zeros((2, 2, channels), np.uint8)
    with pytest.raises(MaskError, match=needle) as info:
        decode_mask_png(png_bytes(pixels, color_type), "00001.png")
    assert info.value.problems[0].file == "00001.png"
    assert str(info.value).startswith("00001.png: ")


def test_not_a_png():
    with pytest.raises(MaskError, match="not a PNG"):
        decode_mask_png(b"GIF89a....", "x.png")


def test_truncated_file():
    data = palette_png(IDS)
    with pytest.raises(MaskError, match="truncated"):
        decode_mask_png(data[: len(data) - 20], "x.png")


def test_no_iend():
    data = palette_png(IDS)
    with pytest.raises(MaskError, match="no IEND"):
        decode_mask_png(data[: -len(chunk(b"IEND", b""))], "x.png")


def test_corrupt_image_data():
    data = bytearray(palette_png(IDS))
    start = data.index(b"IDAT") + 4
    data[start : start + 4] = b"\xff\xff\xff\xff"  # CRC no longer matches
    with pytest.raises(MaskError, match="corrupt PNG image data"):
        decode_mask_png(bytes(data), "x.png")


def test_bad_zlib_stream():
    sig_ihdr = palette_png(IDS)[:33]
    data = sig_ihdr + chunk(b"PLTE", bytes(24)) + chunk(b"IDAT", b"not zlib") + chunk(b"IEND", b"")
    with pytest.raises(MaskError, match="corrupt"):
        decode_mask_png(data, "x.png")


def test_first_chunk_must_be_ihdr():
    body = chunk(b"IDAT", zlib.compress(b"\x00\x00")) + chunk(b"IEND", b"")
    with pytest.raises(MaskError, match="IHDR"):
        decode_mask_png(b"\x89PNG\r\n\x1a\n" + body, "x.png")


def test_missing_file(tmp_path):
    with pytest.raises(MaskError, match="cannot read") as info:
        load_mask_png(tmp_path / "7.png")
    assert str(tmp_path) not in str(info.value)  # no server path in a user-facing error


def test_expected_size_is_checked_from_the_header():
    # A header claiming a huge image is refused before any decompression.
    data = bytearray(palette_png(IDS))
    data[16:24] = struct.pack(">II", 100_000, 100_000)
    with pytest.raises(MaskError, match="size 100000x100000, the video is 4x3"):
        decode_mask_png(bytes(data), "x.png", (4, 3))
    assert decode_mask_png(palette_png(IDS), "x.png", (4, 3)).shape == (3, 4)
