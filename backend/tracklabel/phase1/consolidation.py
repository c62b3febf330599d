"""Consensus of k phase-1 answers per frame into one coarse track (the phase-1 revision).

Rules, per frame other than the query frame:
- visibility: visible when strictly more answers say visible than hidden (a tie is hidden,
  so is a frame nobody answered);
- position of a visible frame: median of the visible clicks, x and y independently (the
  component-wise median resists one wild click; with an even count it is the mean of the
  two middle values);
- position of a hidden frame: carried as FORMATS.md asks of occluded frames: the last known
  position in chronological order, or the query point before any; flagged ``carried``;
- spread: the largest distance (px) of a visible click from the visible clicks' median,
  also on frames ruled hidden (so a reviewer sees disagreement); None without visible clicks.
The query frame is fixed to the query point, visible; answers given for it are ignored.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

AnswerId = int | str


@dataclass(frozen=True)
class Answer:
    answer_id: AnswerId
    visible: bool
    x: float | None = None  # required when visible; ignored when hidden
    y: float | None = None


@dataclass(frozen=True)
class ConsensusFrame:
    frame: int
    visible: bool
    x: float
    y: float
    carried: bool  # position not from this frame's clicks (hidden frame)
    is_query_frame: bool
    n_visible: int
    n_hidden: int
    spread_px: float | None
    answer_ids: tuple[AnswerId, ...]  # every answer counted in the vote, in input order
    position_answer_ids: tuple[AnswerId, ...]  # clicks whose median is the position


@dataclass(frozen=True)
class ConsensusTrack:
    query_frame: int
    query_xy: tuple[float, float]
    frames: tuple[ConsensusFrame, ...]  # one per frame, index = frame

    def positions(self) -> npt.NDArray[np.float64]:
        return np.array([(f.x, f.y) for f in self.frames], np.float64).reshape(-1, 2)

    def visibility(self) -> npt.NDArray[np.bool_]:
        return np.array([f.visible for f in self.frames], np.bool_)


def consolidate(
    answers: Mapping[int, Sequence[Answer]],
    num_frames: int,
    query_frame: int,
    query_xy: tuple[float, float],
) -> ConsensusTrack:
    """Merge the answers (frame -> that frame's answers from all workers) into one track."""
    if num_frames < 1 or not 0 <= query_frame < num_frames:
        raise ValueError(f"query frame {query_frame} outside a {num_frames}-frame video")
    _check(answers, num_frames)
    qx, qy = float(query_xy[0]), float(query_xy[1])
    frames: list[ConsensusFrame] = []
    last: tuple[float, float] | None = None
    for t in range(num_frames):
        if t == query_frame:
            frame = ConsensusFrame(t, True, qx, qy, False, True, 0, 0, None, (), ())
        else:
            frame = _vote(t, answers.get(t, ()), last or (qx, qy))
        if frame.visible:
            last = (frame.x, frame.y)
        frames.append(frame)
    return ConsensusTrack(query_frame, (qx, qy), tuple(frames))


def _vote(t: int, given: Sequence[Answer], carry: tuple[float, float]) -> ConsensusFrame:
    clicks = [a for a in given if a.visible]
    n_visible, n_hidden = len(clicks), len(given) - len(clicks)
    ids = tuple(a.answer_id for a in given)
    spread: float | None = None
    mx = my = math.nan
    if clicks:
        xs = np.array([a.x for a in clicks], np.float64)
        ys = np.array([a.y for a in clicks], np.float64)
        mx, my = float(np.median(xs)), float(np.median(ys))
        spread = float(np.hypot(xs - mx, ys - my).max())
    if n_visible > n_hidden:
        used = tuple(a.answer_id for a in clicks)
        return ConsensusFrame(t, True, mx, my, False, False, n_visible, n_hidden, spread, ids, used)
    x, y = carry
    return ConsensusFrame(t, False, x, y, True, False, n_visible, n_hidden, spread, ids, ())


def _check(answers: Mapping[int, Sequence[Answer]], num_frames: int) -> None:
    seen: set[AnswerId] = set()
    for t, given in answers.items():
        if not 0 <= t < num_frames:
            raise ValueError(f"answers for frame {t} outside 0..{num_frames - 1}")
        for a in given:
            if a.answer_id in seen:
                raise ValueError(f"answer {a.answer_id!r} given twice")
            seen.add(a.answer_id)
            if a.visible and not (
                a.x is not None and a.y is not None and math.isfinite(a.x) and math.isfinite(a.y)
            ):
                raise ValueError(f"visible answer {a.answer_id!r} needs a finite x and y")
