"""Where a refiner starts on a gold track: a crowd-like phase-1 consensus, as on real work.

A refiner always starts from a track's phase-1 revision, with the clicks' spread and the number
of answers per frame beside it. A gold track's start must look the same, and must not be the
ground truth (a refiner who submitted it unchanged would score 100 %). Where a campaign's crowd
labelled the gold video, its consensus is used as it is. Where no crowd ever did, this module
simulates one: ``k`` workers per frame, each click the truth plus Gaussian noise, each
visibility answer flipped at a rate, merged by the real consensus rules
(``phase1.consolidation``) — so the spread, the answer counts and the carried positions of
hidden frames come out as a real consensus's do. The noise is drawn from a seed (the queue, the
video, the track): the same start on every run, a different one per queue.

Pure: numpy and the consensus rules, no database.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from tracklabel.phase1.consolidation import Answer, ConsensusTrack, consolidate

# A crowd click's error (px, per axis): single clicks in the paper's phase 1 were 9.75 px off on
# average on Kubric; the median of a few such clicks is closer. 4 px per axis per click puts a
# k = 3 consensus a few pixels off — work for a refiner, as real phase-1 tracks are.
CLICK_SIGMA_PX = 4.0
VISIBILITY_FLIP = 0.1


def simulated_answers(
    truth: NDArray[np.float32],
    query_frame: int,
    width: int,
    height: int,
    seed: Sequence[int],
    k: int = 1,
    sigma: float = CLICK_SIGMA_PX,
    flip: float = VISIBILITY_FLIP,
) -> dict[int, list[Answer]]:
    """``k`` simulated crowd answers for every frame but the query frame of the ground truth
    ``truth`` ([T, 3]: x, y, visible), clicks kept inside the frame."""
    if k < 1:
        raise ValueError("a simulated crowd needs at least one answer per frame")
    rng = np.random.default_rng([int(s) for s in seed])
    answers: dict[int, list[Answer]] = {}
    next_id = 0
    for t in range(len(truth)):
        if t == query_frame:
            continue
        given = []
        for _ in range(k):
            visible = bool(truth[t, 2] > 0.5) != bool(rng.random() < flip)
            dx, dy = rng.normal(0.0, sigma, 2)
            x = float(np.clip(truth[t, 0] + dx, 0.5, width - 0.5))
            y = float(np.clip(truth[t, 1] + dy, 0.5, height - 0.5))
            given.append(Answer(next_id, visible, x if visible else None, y if visible else None))
            next_id += 1
        answers[t] = given
    return answers


def simulated_consensus(
    truth: NDArray[np.float32],
    query_frame: int,
    query_xy: tuple[float, float],
    width: int,
    height: int,
    seed: Sequence[int],
    k: int = 1,
) -> ConsensusTrack:
    answers = simulated_answers(truth, query_frame, width, height, seed, k)
    return consolidate(answers, len(truth), query_frame, query_xy)


def consensus_meta(track: ConsensusTrack) -> dict[str, list[float | None] | list[int]]:
    """The per-frame figures a phase-1 revision's meta carries (phase1.revisions)."""
    return {
        "spread_px": [f.spread_px for f in track.frames],
        "n_visible": [f.n_visible for f in track.frames],
        "n_hidden": [f.n_hidden for f in track.frames],
    }


def typical_answers(counts: Sequence[Sequence[int] | None]) -> int | None:
    """The number of answers per frame most real tracks of a batch had (their phase-1
    consensus's ``n_visible + n_hidden``, largest over frames); None when none had any."""
    per_track = [max(c) for c in counts if c]
    if not per_track:
        return None
    values, n = np.unique(per_track, return_counts=True)
    return int(values[int(np.argmax(n))])
