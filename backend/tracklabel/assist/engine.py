"""Track assist: positions proposed between two keyframes of a track (numpy and OpenCV only).

Two modes. ``linear`` interpolates the keyframes (the baseline CVAT and Label Studio offer).
``flow`` follows the point with pyramidal Lucas–Kanade from both ends of the span:

1. a forward chain from the first keyframe, frame to frame, and a backward chain from the last;
2. every step is checked forward–backward (track the step's result back one frame: it must land
   within ``fb_threshold`` of where it started); a chain that fails a step, loses the point or
   leaves the image is cut there, since everything after that step builds on the failure;
3. where both chains run the whole span and each arrives within ``closure_threshold`` of the
   other end's keyframe, each chain's arrival error is spread linearly over the span (so both
   pass through both keyframes exactly) and the two are blended by distance to the keyframes
   (the forward chain weighs 1 at the first keyframe, 0 at the last); a frame where the two
   corrected chains disagree by more than ``agree_threshold`` is uncertain;
4. otherwise a frame reached by both chains takes their distance-weighted blend if they agree
   within ``pair_threshold``, a frame reached by one chain takes that chain's position, and a
   frame reached by neither (or where they disagree) is uncertain.

Uncertain frames carry no position: the refiner places them, nothing fills them silently. The
keyframes come back exactly as given. A span with a hidden keyframe at either end is not filled
(where the point disappears or reappears is for a person to say), in either mode.

Coordinates are FORMATS.md's raster convention; OpenCV puts pixel centres at integers, so
positions are shifted by half a pixel on the way in and out. Frames are grayscale uint8 and may
be a crop of the video (``origin`` is the crop's top-left corner in video pixels).
"""

from __future__ import annotations

import enum
import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

Gray = NDArray[np.uint8]
FloatArray = NDArray[np.float64]


class Mode(enum.StrEnum):
    linear = "linear"
    flow = "flow"


class Status(enum.IntEnum):
    keyframe = 0
    proposed = 1
    uncertain = 2
    not_filled = 3


@dataclass(frozen=True)
class Keyframe:
    frame: int
    x: float
    y: float
    visible: bool


@dataclass(frozen=True)
class FlowParams:
    win: int = 21
    levels: int = 3
    fb_threshold: float = 1.0
    closure_threshold: float = 6.0
    agree_threshold: float = 3.0
    pair_threshold: float = 4.0
    # Propose frames only one chain reached (the other was cut before them)? Nothing checks
    # such a frame against the far keyframe.
    trust_one_chain: bool = True
    # Half the side of the patch each step works on (plus the largest initial guess): the
    # coarsest pyramid level sees win / 2 * 2**levels = 84 px around the point.
    patch_radius: int = 128
    # A point this close to the edge of the frames (or crop) has lost part of its window.
    edge_margin: float = 2.0


@dataclass(frozen=True)
class SpanProposal:
    """Frames ``start`` .. ``end`` (both keyframes, inclusive)."""

    start: int
    end: int
    xy: NDArray[np.float32]
    """[L, 2] video pixels; NaN where there is no position (uncertain, not filled)."""
    status: NDArray[np.uint8]
    """[L] :class:`Status` codes."""
    reason: str | None = None
    """Why the span was not filled, if it was not."""
    near_edge: bool = False
    """A chain was cut near the edge of the frames it was given: if they are a crop, whole
    frames might let it go on."""

    def __len__(self) -> int:
        return self.end - self.start + 1


def check_span(first: Keyframe, last: Keyframe) -> None:
    if not first.frame < last.frame:
        raise ValueError(f"a span needs two keyframes in order, got {first.frame}, {last.frame}")
    for k in (first, last):
        if not (np.isfinite(k.x) and np.isfinite(k.y)):
            raise ValueError(f"keyframe {k.frame} has no finite position")


def _ends(first: Keyframe, last: Keyframe) -> tuple[NDArray[np.float32], NDArray[np.uint8]]:
    n = last.frame - first.frame + 1
    xy = np.full((n, 2), np.nan, dtype=np.float32)
    xy[0], xy[-1] = (first.x, first.y), (last.x, last.y)
    status = np.full(n, Status.not_filled, dtype=np.uint8)
    status[0] = status[-1] = Status.keyframe
    return xy, status


def linear(first: Keyframe, last: Keyframe) -> FloatArray:
    """[L, 2] positions on the straight line between the keyframes, keyframes included."""
    n = last.frame - first.frame + 1
    s = np.linspace(0.0, 1.0, n)[:, None]
    a, b = np.array([first.x, first.y]), np.array([last.x, last.y])
    out: FloatArray = (1.0 - s) * a + s * b
    return out


@dataclass
class _Chain:
    """One direction's track, in OpenCV coordinates of the given frames."""

    xy: FloatArray  # [L, 2], NaN beyond the cut
    valid: NDArray[np.bool_]  # [L]
    near_edge: bool = False


def _lk(
    prev: Gray, nxt: Gray, pts: FloatArray, guess: FloatArray, p: FlowParams
) -> tuple[FloatArray, NDArray[np.bool_], FloatArray]:
    """Lucas–Kanade from ``pts`` [k, 2] in ``prev`` to ``nxt``, starting from ``guess``:
    positions, status and the mean absolute intensity difference of each window."""
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 30, 0.01)
    out, status, err = cv2.calcOpticalFlowPyrLK(
        prev,
        nxt,
        pts.astype(np.float32).reshape(-1, 1, 2),
        guess.astype(np.float32).reshape(-1, 1, 2),
        winSize=(p.win, p.win),
        maxLevel=p.levels,
        criteria=criteria,
        flags=cv2.OPTFLOW_USE_INITIAL_FLOW,
    )
    return (
        out.reshape(-1, 2).astype(np.float64),
        status.reshape(-1).astype(bool),
        err.reshape(-1).astype(np.float64),
    )


def _inside(pts: FloatArray, shape: tuple[int, ...], margin: float) -> NDArray[np.bool_]:
    h, w = shape[:2]
    x, y = pts[:, 0], pts[:, 1]
    with np.errstate(invalid="ignore"):
        out: NDArray[np.bool_] = (
            np.isfinite(pts).all(axis=1)
            & (x >= margin)
            & (x <= w - 1 - margin)
            & (y >= margin)
            & (y <= h - 1 - margin)
        )
    return out


def _box(centre: FloatArray, reach: float, shape: tuple[int, ...]) -> tuple[slice, slice]:
    """Rows and columns within ``reach`` of ``centre`` (clipped to the image)."""
    h, w = shape[:2]
    x0, y0 = (max(0, int(np.floor(c - reach))) for c in centre)
    x1 = min(w, int(np.ceil(centre[0] + reach)) + 1)
    y1 = min(h, int(np.ceil(centre[1] + reach)) + 1)
    return slice(y0, y1), slice(x0, x1)


def _follow(
    frames: Sequence[Gray], start: FloatArray, p: FlowParams, step: int, velocity: FloatArray
) -> _Chain:
    """Track ``start`` through the frames in direction ``step`` (+1 forward, -1 backward),
    checking each step forward–backward; the chain is cut at the first failed step.

    A point on a small, fast object is easily lost to the background at the coarse pyramid
    levels, so each step starts Lucas–Kanade from three guesses at once: the chain's last
    motion (constant velocity), the keyframes' mean motion ``velocity`` per frame, and no
    motion. Among the guesses that pass the forward–backward check, the one whose window
    matches best (lowest mean intensity difference) wins.
    """
    n, shape = len(frames), frames[0].shape
    order = list(range(n)) if step > 0 else list(range(n - 1, -1, -1))
    xy = np.full((n, 2), np.nan)
    valid = np.zeros(n, dtype=bool)
    xy[order[0]] = start
    valid[order[0]] = True
    chain = _Chain(xy, valid)
    last_motion = velocity
    for a, b in itertools.pairwise(order):
        here = xy[a]
        guesses = np.stack([here + last_motion, here + velocity, here])
        froms = np.repeat(here[None, :], len(guesses), axis=0)
        # Lucas–Kanade builds its pyramids over the whole images it is given: a patch around
        # the point keeps a step's cost the same on any frame size.
        reach = p.patch_radius + float(np.abs(guesses - here).max())
        box = _box(here, reach, shape)
        prev, nxt = frames[a][box], frames[b][box]
        origin = np.array([box[1].start, box[0].start], dtype=np.float64)
        there, ok, err = _lk(prev, nxt, froms - origin, guesses - origin, p)
        ok &= _inside(there, prev.shape, p.edge_margin)
        back, ok_back, _ = _lk(nxt, prev, there, froms - origin, p)
        there, back = there + origin, back + origin
        inside = _inside(there, shape, p.edge_margin)
        fb = np.linalg.norm(back - froms, axis=1)
        passed = ok & inside & ok_back & (fb <= p.fb_threshold)
        if not passed.any():
            # Cut near the edge of the frames: with more image around, it might have gone on.
            chain.near_edge = bool((ok & ~inside).any() or not _inside(here[None], shape, p.win)[0])
            break
        best = int(np.argmin(np.where(passed, err, np.inf)))
        xy[b] = there[best]
        valid[b] = True
        last_motion = there[best] - here
    return chain


def _blend_weights(n: int) -> FloatArray:
    """The forward chain's weight per frame: 1 at the first keyframe, 0 at the last."""
    out: FloatArray = 1.0 - np.linspace(0.0, 1.0, n)
    return out


def _anchored(
    chain: _Chain, target: FloatArray, ramp: FloatArray, p: FlowParams
) -> FloatArray | None:
    """The chain with its arrival error spread along ``ramp`` (0 at its own keyframe, 1 at the
    far one), so that it passes through both keyframes; None unless it ran the whole span and
    arrived within ``closure_threshold`` of the far keyframe."""
    if not chain.valid.all():
        return None
    far = -1 if ramp[-1] == 1.0 else 0
    miss = target - chain.xy[far]
    if float(np.linalg.norm(miss)) > p.closure_threshold:
        return None
    fixed: FloatArray = chain.xy + ramp[:, None] * miss
    return fixed


def _distance(u: FloatArray, v: FloatArray) -> FloatArray:
    with np.errstate(invalid="ignore"):
        out: FloatArray = np.linalg.norm(u - v, axis=1)
    return out


def _combine(
    fwd: _Chain, bwd: _Chain, a: FloatArray, b: FloatArray, p: FlowParams
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Positions and which frames are proposed (the rest uncertain), from the two chains.

    A chain that ran the whole span but arrived far from the other keyframe went wrong
    somewhere nobody can tell, so none of it is used."""
    n = len(fwd.xy)
    w = _blend_weights(n)
    s = 1.0 - w
    f_fix = _anchored(fwd, b, s, p)
    b_fix = _anchored(bwd, a, w, p)
    if f_fix is not None and b_fix is not None:
        xy = w[:, None] * f_fix + s[:, None] * b_fix
        return xy, _distance(f_fix, b_fix) <= p.agree_threshold
    if f_fix is not None or b_fix is not None:
        fixed, other = (f_fix, bwd) if f_fix is not None else (b_fix, fwd)
        assert fixed is not None
        usable = other.valid & (not other.valid.all())
        conflict = usable & ~(_distance(fixed, other.xy) <= p.pair_threshold)
        return fixed, ~conflict
    f_ok = fwd.valid & (not fwd.valid.all())
    b_ok = bwd.valid & (not bwd.valid.all())
    both = f_ok & b_ok
    xy = np.where(f_ok[:, None], fwd.xy, bwd.xy)
    xy = np.where(both[:, None], w[:, None] * fwd.xy + s[:, None] * bwd.xy, xy)
    close = _distance(fwd.xy, bwd.xy) <= p.pair_threshold
    proposed = (both & close) | ((f_ok ^ b_ok) & p.trust_one_chain)
    return xy, proposed


def propose(
    frames: Sequence[Gray],
    first: Keyframe,
    last: Keyframe,
    mode: Mode,
    *,
    origin: tuple[int, int] = (0, 0),
    params: FlowParams | None = None,
) -> SpanProposal:
    """Positions for frames ``first.frame`` .. ``last.frame``; ``frames[i]`` is frame
    ``first.frame + i`` (grayscale, possibly cropped at ``origin``). Linear mode, and a span
    with a hidden end, do not look at the frames (an empty sequence will do)."""
    p = params or FlowParams()
    check_span(first, last)
    n = last.frame - first.frame + 1
    xy, status = _ends(first, last)
    if not (first.visible and last.visible):
        return SpanProposal(first.frame, last.frame, xy, status, reason="occluded")
    if n == 2:
        return SpanProposal(first.frame, last.frame, xy, status)
    inner = slice(1, n - 1)
    if mode is Mode.linear:
        xy[inner] = linear(first, last)[inner]
        status[inner] = Status.proposed
        return SpanProposal(first.frame, last.frame, xy, status)

    if len(frames) != n:
        raise ValueError(f"frames {first.frame}..{last.frame} need {n} images, got {len(frames)}")
    shift = np.array([origin[0] + 0.5, origin[1] + 0.5])
    a = np.array([first.x, first.y]) - shift
    b = np.array([last.x, last.y]) - shift
    shape = frames[0].shape
    if any(f.shape != shape for f in frames):
        raise ValueError("all frames of a span must have the same size")
    velocity = (b - a) / (n - 1)
    fwd = _follow(frames, a, p, +1, velocity)
    bwd = _follow(frames, b, p, -1, -velocity)
    pos, proposed = _combine(fwd, bwd, a, b, p)
    ok = proposed[inner]
    xy[inner] = np.where(ok[:, None], pos[inner] + shift, np.nan)
    status[inner] = np.where(ok, Status.proposed, Status.uncertain)
    return SpanProposal(
        first.frame,
        last.frame,
        xy,
        status,
        near_edge=fwd.near_edge or bwd.near_edge,
    )
