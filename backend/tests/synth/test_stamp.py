"""The frame-index stamp survives JPEG and downscaling, and plain frames decode to None."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracklabel.synth import (
    SynthVideo,
    generate,
    read_frame_stamp,
    stamp_frame_index,
    stamp_layout,
)
from tracklabel.synth.stamp import MAX_STAMP_INDEX


def noise_frame(width: int, height: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (height, width, 3), dtype=np.uint8)


def jpeg(rgb: np.ndarray, quality: int = 90) -> np.ndarray:
    ok, data = cv2.imencode(".jpg", rgb[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    assert ok
    decoded = cv2.imdecode(data, cv2.IMREAD_COLOR)
    assert decoded is not None
    return decoded[..., ::-1]


@pytest.mark.parametrize(
    ("size", "block"), [((64, 64), 8), ((512, 384), 8), ((1023, 1023), 8), ((1920, 1080), 16)]
)
def test_block_size_grows_with_the_frame(size: tuple[int, int], block: int) -> None:
    layout = stamp_layout(*size)
    assert layout.block == block
    assert layout.rect == (0, 0, 6 * block, 6 * block)


def test_every_index_round_trips() -> None:
    frame = noise_frame(64, 64)
    for t in range(MAX_STAMP_INDEX + 1):
        assert read_frame_stamp(stamp_frame_index(frame, t)) == t


def test_stamp_touches_only_its_square() -> None:
    frame = noise_frame(100, 80)
    stamped = stamp_frame_index(frame, 1234)
    changed = np.argwhere((stamped != frame).any(axis=2))
    assert changed.max(axis=0).tolist() <= [47, 47]
    assert set(np.unique(stamped[:48, :48])) <= {0, 255}
    np.testing.assert_array_equal(frame, noise_frame(100, 80))  # the input is not modified


@settings(max_examples=40, deadline=None)
@given(
    t=st.integers(0, MAX_STAMP_INDEX),
    size=st.sampled_from([(64, 64), (256, 256), (512, 384), (1920, 1080)]),
    scale=st.sampled_from([1.0, 0.75, 0.5]),
    interpolation=st.sampled_from([cv2.INTER_AREA, cv2.INTER_LINEAR, cv2.INTER_CUBIC]),
    seed=st.integers(0, 1000),
)
def test_survives_jpeg_and_browser_downscaling(
    t: int, size: tuple[int, int], scale: float, interpolation: int, seed: int
) -> None:
    width, height = size
    shown = jpeg(stamp_frame_index(noise_frame(width, height, seed), t))
    w, h = round(width * scale), round(height * scale)
    shown = cv2.resize(shown, (w, h), interpolation=interpolation)
    shown = jpeg(shown, quality=85)
    rgba = np.concatenate([shown, np.full((h, w, 1), 255, np.uint8)], axis=2)
    assert read_frame_stamp(rgba, frame_size=(width, height)) == t


def test_frames_without_a_stamp_read_none(small_video: SynthVideo) -> None:
    frames = [*small_video.frames, *(jpeg(f) for f in small_video.frames[:5])]
    frames += [np.full((96, 96, 3), v, np.uint8) for v in (0, 127, 128, 255)]
    frames += [noise_frame(96, 96, seed) for seed in range(200)]
    assert [read_frame_stamp(f) for f in frames] == [None] * len(frames)


def test_a_broken_stamp_reads_none() -> None:
    stamped = stamp_frame_index(noise_frame(64, 64), 77)
    sync = stamped.copy()
    sync[8:16, 8:16] = 255  # first sync block flipped
    parity = stamped.copy()
    parity[32:40, 32:40] = 255 - parity[36, 36]  # last block (parity) flipped
    ring = stamped.copy()
    ring[0:8, 20:28] = 0
    assert [read_frame_stamp(f) for f in (sync, parity, ring)] == [None, None, None]


def test_generated_frames_carry_their_index() -> None:
    video = generate(3, 40, 128, 96, stamp=True)
    assert [read_frame_stamp(f) for f in video.frames] == list(range(40))


def test_bad_stamp_arguments_are_refused() -> None:
    with pytest.raises(ValueError, match=r"must be in 0\.\.2047"):
        stamp_frame_index(noise_frame(64, 64), 2048)
    with pytest.raises(ValueError, match="too small"):
        stamp_frame_index(noise_frame(40, 64), 1)
    with pytest.raises(ValueError, match="H x W x 3"):
        stamp_frame_index(np.zeros((64, 64), np.uint8), 1)
    assert read_frame_stamp(noise_frame(40, 40)) is None
