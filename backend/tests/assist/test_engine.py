"""The assist engine on images whose motion is known exactly (tracklabel.assist.engine)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from tracklabel.assist.engine import (
    FlowParams,
    Keyframe,
    Mode,
    Status,
    _follow,
    propose,
)

W, H = 200, 160


def texture(seed: int, w: int = W + 80, h: int = H + 80) -> NDArray[np.uint8]:
    noise = np.random.default_rng(seed).uniform(0, 255, (h, w)).astype(np.float32)
    smooth = cv2.GaussianBlur(noise, (0, 0), 2.0)
    smooth = (smooth - smooth.mean()) / smooth.std() * 40 + 128
    return np.clip(smooth, 0, 255).astype(np.uint8)


def shifted(tex: NDArray[np.uint8], dx: float, dy: float) -> NDArray[np.uint8]:
    """The texture moved by (dx, dy) and cropped to W × H: what is at u appears at u + d."""
    m = np.float32([[1, 0, dx - 40], [0, 1, dy - 40]])
    return np.asarray(cv2.warpAffine(tex, m, (W, H), flags=cv2.INTER_LINEAR), np.uint8)


def curved_motion(n: int) -> NDArray[np.float64]:
    """[n, 2] displacement per frame: far from a straight line between the ends."""
    t = np.arange(n, dtype=np.float64)
    return np.stack([1.5 * t, 12.0 * np.sin(np.pi * t / (n - 1))], axis=1)


def scene(
    n: int, occluded: range = range(0)
) -> tuple[list[NDArray[np.uint8]], NDArray[np.float64]]:
    tex, other = texture(0), texture(1)
    motion = curved_motion(n)
    frames = [shifted(other if t in occluded else tex, *motion[t]) for t in range(n)]
    truth = np.array([70.25, 60.75]) + motion
    return frames, truth


def keys(
    truth: NDArray[np.float64], *, visible: tuple[bool, bool] = (True, True)
) -> tuple[Keyframe, Keyframe]:
    n = len(truth)
    return (
        Keyframe(0, float(truth[0, 0]), float(truth[0, 1]), visible[0]),
        Keyframe(n - 1, float(truth[-1, 0]), float(truth[-1, 1]), visible[1]),
    )


@pytest.mark.parametrize("mode", list(Mode))
def test_keyframes_come_back_exactly(mode: Mode) -> None:
    frames, truth = scene(11)
    # Positions that float32 cannot hold exactly still come back as the float32 of the input.
    first = Keyframe(0, 70.123456789, 60.987654321, True)
    last = Keyframe(10, float(truth[-1, 0]) + 0.3, float(truth[-1, 1]) - 0.2, True)
    out = propose(frames, first, last, mode)
    assert out.status[0] == out.status[-1] == Status.keyframe
    assert out.xy[0].tolist() == np.float32([first.x, first.y]).tolist()
    assert out.xy[-1].tolist() == np.float32([last.x, last.y]).tolist()
    assert (out.status[1:-1] == Status.proposed).all()


def test_flow_follows_the_point_where_linear_cannot() -> None:
    frames, truth = scene(11)
    first, last = keys(truth)
    flow = propose(frames, first, last, Mode.flow)
    line = propose(frames, first, last, Mode.linear)
    flow_err = np.linalg.norm(flow.xy[1:-1] - truth[1:-1], axis=1)
    line_err = np.linalg.norm(line.xy[1:-1] - truth[1:-1], axis=1)
    assert flow_err.max() < 0.25
    assert line_err.max() > 10  # the sine's bulge: 12 px at mid-span
    # Linear is exactly on the segment between the keyframes.
    s = np.linspace(0, 1, 11)[1:-1, None]
    expected = (1 - s) * truth[0] + s * truth[-1]
    np.testing.assert_allclose(line.xy[1:-1], expected, atol=1e-4)


def test_flow_works_on_a_crop_given_its_origin() -> None:
    frames, truth = scene(9)
    first, last = keys(truth)
    x0, y0 = 30, 20
    crops = [f[y0:, x0:] for f in frames]
    out = propose(crops, first, last, Mode.flow, origin=(x0, y0))
    whole = propose(frames, first, last, Mode.flow)
    np.testing.assert_allclose(out.xy, whole.xy, atol=0.05)


@pytest.mark.parametrize("mode", list(Mode))
@pytest.mark.parametrize("visible", [(False, False), (True, False), (False, True)])
def test_a_span_with_a_hidden_end_is_not_filled(mode: Mode, visible: tuple[bool, bool]) -> None:
    frames, truth = scene(8)
    first, last = keys(truth, visible=visible)
    out = propose(frames, first, last, mode)
    assert out.reason == "occluded"
    assert (out.status[1:-1] == Status.not_filled).all()
    assert np.isnan(out.xy[1:-1]).all()
    assert out.status[0] == out.status[-1] == Status.keyframe
    # No frame is needed to say so.
    assert propose([], first, last, mode).status.tolist() == out.status.tolist()


def test_a_forward_backward_failure_is_flagged_uncertain() -> None:
    # Frames 5-7 show another texture where the point was: no chain can get through them.
    frames, truth = scene(13, occluded=range(5, 8))
    first, last = keys(truth)
    out = propose(frames, first, last, Mode.flow)
    status = out.status.tolist()
    assert status[5:8] == [Status.uncertain] * 3
    assert np.isnan(out.xy[5:8]).all()
    # The frames before and after are reached by one chain each, and are right.
    assert status[1:5] == [Status.proposed] * 4
    assert status[8:12] == [Status.proposed] * 4
    err = np.linalg.norm(
        out.xy[[1, 2, 3, 4, 8, 9, 10, 11]] - truth[[1, 2, 3, 4, 8, 9, 10, 11]], axis=1
    )
    assert err.max() < 0.3


def test_the_forward_backward_check_is_what_cuts_the_chain() -> None:
    frames, truth = scene(13, occluded=range(5, 8))
    start = truth[0] - 0.5  # OpenCV coordinates
    checked = _follow(frames, start, FlowParams(), +1, np.zeros(2))
    assert checked.valid.tolist() == [True] * 5 + [False] * 8
    # Without the check, Lucas–Kanade happily follows something through the other texture.
    unchecked = _follow(frames, start, FlowParams(fb_threshold=1e9), +1, np.zeros(2))
    assert unchecked.valid[5:].any()


def test_a_point_leaving_the_frames_says_so() -> None:
    frames, truth = scene(11)
    first, last = keys(truth)
    # Both keyframes are inside the crop, the sine's bulge (12 px down at mid-span) is not.
    crops = [f[: int(truth[0, 1]) + 6] for f in frames]
    out = propose(crops, first, last, Mode.flow)
    assert out.near_edge
    assert out.status[5] == Status.uncertain
    assert not propose(frames, first, last, Mode.flow).near_edge


def test_bad_spans_are_refused() -> None:
    frames, truth = scene(5)
    first, last = keys(truth)
    with pytest.raises(ValueError, match="in order"):
        propose(frames, last, first, Mode.flow)
    with pytest.raises(ValueError, match="need 5 images, got 4"):
        propose(frames[:4], first, last, Mode.flow)
    with pytest.raises(ValueError, match="finite"):
        propose(frames, Keyframe(0, float("nan"), 1.0, True), last, Mode.linear)


def test_adjacent_keyframes_leave_nothing_to_propose() -> None:
    frames, truth = scene(2)
    out = propose(frames, *keys(truth), Mode.flow)
    assert out.status.tolist() == [Status.keyframe, Status.keyframe]
