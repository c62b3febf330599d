"""validate_mask_dir: frames matched by integer stem, every problem named, nothing partial."""

import numpy as np
import pytest

from tests.queries.pngs import palette_png, png_bytes
from tracklabel.queries.masks import MaskError, validate_mask_dir

W, H, T = 6, 4, 5


def ids(value: int) -> np.ndarray:
    mask = np.zeros((H, W), np.uint8)
    mask[1:3, value : value + 2] = value
    return mask


@pytest.fixture
def folder(tmp_path):
    d = tmp_path / "Annotations" / "bear"
    d.mkdir(parents=True)
    for t in (0, 1, 3):
        (d / f"{t:05d}.png").write_bytes(palette_png(ids(t + 1)))
    return d


def test_valid_folder(folder):
    (folder / "notes.txt").write_text("ignored")
    (folder / ".DS_Store").write_bytes(b"junk")
    masks = validate_mask_dir(folder, T, W, H)
    assert sorted(masks.files) == [0, 1, 3]
    assert masks.object_ids == (1, 2, 4)
    np.testing.assert_array_equal(masks.mask(3), ids(4))
    # A frame without a PNG has an empty mask.
    np.testing.assert_array_equal(masks.mask(2), np.zeros((H, W)))
    assert [int(m.max()) for m in masks.iter_masks()] == [1, 2, 0, 4, 0]
    with pytest.raises(IndexError):
        masks.mask(T)


def test_unpadded_stems_match_frames(tmp_path):
    (tmp_path / "0.png").write_bytes(palette_png(ids(1)))
    (tmp_path / "12.png").write_bytes(png_bytes(ids(2), 0))
    assert sorted(validate_mask_dir(tmp_path, 13, W, H).files) == [0, 12]


def problem_of(folder, name):
    with pytest.raises(MaskError) as info:
        validate_mask_dir(folder, T, W, H)
    found = {p.file: p.problem for p in info.value.problems}
    assert name in found, found
    assert name in str(info.value)
    return found[name]


def test_wrong_size(folder):
    (folder / "00002.png").write_bytes(palette_png(np.zeros((H, W + 1), np.uint8)))
    assert problem_of(folder, "00002.png") == f"size {W + 1}x{H}, the video is {W}x{H}"


def test_frame_the_video_lacks(folder):
    (folder / "00005.png").write_bytes(palette_png(ids(1)))
    assert problem_of(folder, "00005.png") == f"frame 5 but the video has {T} frames"


def test_unreadable_file(folder):
    (folder / "00004.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    assert "truncated" in problem_of(folder, "00004.png")


def test_corrupt_file_that_decodes_badly(folder):
    data = bytearray(palette_png(ids(1)))
    data[-20:-16] = b"\x00\x00\x00\x00"
    (folder / "00004.png").write_bytes(bytes(data))
    assert "corrupt" in problem_of(folder, "00004.png")


@pytest.mark.parametrize("name", ["frame_3.png", "-1.png", "1.5.png", "٣.png", "+2.png"])
def test_non_integer_stem(folder, name):
    (folder / name).write_bytes(palette_png(ids(1)))
    assert problem_of(folder, name) == "file name is not <frame number>.png"


def test_two_files_for_one_frame(folder):
    (folder / "1.png").write_bytes(palette_png(ids(1)))
    assert problem_of(folder, "1.png") == "second file for frame 1"


def test_rgb_mask_refused(folder):
    (folder / "00002.png").write_bytes(png_bytes(np.zeros((H, W, 3), np.uint8), 2))
    assert "RGB PNG without a palette" in problem_of(folder, "00002.png")


def test_jpeg_masks_refused(folder):
    (folder / "00002.jpg").write_bytes(b"\xff\xd8")
    assert "lossy" in problem_of(folder, "00002.jpg")


def test_all_problems_reported_at_once(folder):
    (folder / "00002.png").write_bytes(palette_png(np.zeros((1, 1), np.uint8)))
    (folder / "9.png").write_bytes(palette_png(ids(1)))
    (folder / "x.png").write_bytes(palette_png(ids(1)))
    with pytest.raises(MaskError) as info:
        validate_mask_dir(folder, T, W, H)
    assert [p.file for p in info.value.problems] == ["00002.png", "9.png", "x.png"]
    assert str(info.value).startswith("3 problems in mask folder 'bear': 00002.png: size 1x1")


def test_long_problem_lists_are_cut_in_the_message(tmp_path):
    for t in range(30):
        (tmp_path / f"{t + 100}.png").write_bytes(palette_png(ids(1)))
    with pytest.raises(MaskError) as info:
        validate_mask_dir(tmp_path, T, W, H)
    assert len(info.value.problems) == 30
    assert str(info.value).endswith("; and 10 more")


def test_missing_and_empty_folders(tmp_path):
    with pytest.raises(MaskError, match="does not exist"):
        validate_mask_dir(tmp_path / "nope", T, W, H)
    with pytest.raises(MaskError, match=r"no <frame>\.png"):
        validate_mask_dir(tmp_path, T, W, H)


def test_16_bit_ids_collected(tmp_path):
    mask = np.zeros((H, W), np.uint16)
    mask[0, 0], mask[3, 5] = 1000, 65535
    (tmp_path / "00000.png").write_bytes(png_bytes(mask, 0, 16))
    (tmp_path / "00001.png").write_bytes(png_bytes(np.full((H, W), 3, np.uint16), 0, 16))
    assert validate_mask_dir(tmp_path, T, W, H).object_ids == (3, 1000, 65535)


def test_mask_set_rechecks_files_changed_after_validation(folder):
    masks = validate_mask_dir(folder, T, W, H)
    (folder / "00003.png").write_bytes(palette_png(np.zeros((H + 1, W), np.uint8)))
    with pytest.raises(MaskError, match=r"00003\.png: size"):
        masks.mask(3)
