"""The accuracy of annotators on gold (METRICS.md "Annotator accuracy"), from the database.

What is measured, per scope (one campaign, one refinement queue, or every campaign and queue
that used a gold dataset):

- **annotators**: each person's own work. Phase 1: a crowd worker's answers of each submitted
  gold segment, over the frames the segment asked. Phase 2 and 3: the newest revision a refiner
  wrote of each gold track, over every frame but the query frame.
- **phases**: what the pipeline produced. Phase 1: the consensus revision of each gold track
  (the k answers merged, ``phase1.consolidation``); phase 2 and 3: the newest revision of that
  phase of each track. Over every frame but the query frame (its answer is the query point).
- **videos**: the phases' figures per imported gold video (its campaign copies together).
- **overall**: every annotator's own work pooled.
- A refinement queue's copies start from a phase-1 revision nobody in its scope made (a
  campaign's consensus, counted on that campaign's copy, or a simulated crowd: gold.start):
  their phase-1 revisions are left out.
- **provenance**: the phases' figures split by the provenance of each frame of the revision
  (tracks/provenance.py): a person's, an assist's proposal someone confirmed, or one nobody
  confirmed — how much a track assist helps or hurts, measured on gold.

Errors are in the gold video's own pixels (after any ``--size`` fit at import). The paper's
figures stand beside phase 1 and phase 2 (``PAPER``).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
from sqlalchemy.orm import Session

from tracklabel.gold import repository
from tracklabel.metrics.accuracy import Accuracy, merge_all, track_accuracy
from tracklabel.tracks.points import decode_points
from tracklabel.tracks.provenance import Provenance, frame_provenance

# Paper §3 "Validation of annotation quality" (Kubric): % within 2 px and mean error in px.
PAPER: dict[int, dict[str, float]] = {
    1: {"within_2": 18.25, "mean_error": 9.75},
    2: {"within_2": 88.3, "mean_error": 1.32},
}
TAPVID_WITHIN_2 = 80.0
PHASE_NAMES = {1: "Phase 1 (crowd)", 2: "Phase 2 (refined)", 3: "Phase 3 (second refinement)"}


@dataclass
class AnnotatorScore:
    user_id: int
    name: str
    phase: int
    units: int  # segments (phase 1) or tracks (phase 2/3)
    accuracy: Accuracy


@dataclass
class VideoScore:
    video_id: int
    name: str
    phase: int
    tracks: int
    accuracy: Accuracy


@dataclass
class QualityReport:
    scope_kind: str  # campaign / dataset / queue
    scope_id: int
    scope_name: str
    gold_tracks: int
    overall: Accuracy
    phases: dict[int, Accuracy]
    phase_tracks: dict[int, int]
    annotators: list[AnnotatorScore] = field(default_factory=list)
    videos: list[VideoScore] = field(default_factory=list)
    # phase → provenance name (human / confirmed / unconfirmed) → accuracy on those frames.
    provenance: dict[int, dict[str, Accuracy]] = field(default_factory=dict)


def _frames_but_query(num_frames: int, query_frame: int) -> list[int]:
    return [t for t in range(num_frames) if t != query_frame]


def quality_report(
    session: Session,
    scope_kind: str,
    scope_id: int,
    scope_name: str,
) -> QualityReport:
    if scope_kind == "campaign":
        rows = repository.scope_tracks(session, campaign_id=scope_id)
    elif scope_kind == "dataset":
        rows = repository.scope_tracks(session, dataset_id=scope_id)
    elif scope_kind == "queue":
        rows = repository.scope_tracks(session, queue_id=scope_id)
    else:
        raise ValueError(f"scope must be campaign, dataset or queue, not {scope_kind!r}")
    truth = {g.track_id: decode_points(g.points, g.num_frames) for g, _q, _gv, _v in rows}
    query = {g.track_id: q.frame for g, q, _gv, _v in rows}
    source = {g.track_id: gv.source_video_id or gv.video_id for g, _q, gv, _v in rows}
    queue_copy = {g.track_id for g, _q, gv, _v in rows if gv.queue_id is not None}
    track_ids = list(truth)

    per_user: dict[tuple[int, int], list[Accuracy]] = defaultdict(list)
    for _lease, user_id, track_id, frames, answers in repository.submitted_phase1_answers(
        session, track_ids
    ):
        gt = truth[track_id]
        ann = np.zeros_like(gt)
        asked = [f for f in frames if 0 <= f < len(gt)]
        for f in asked:
            a = answers.get(f)
            if a is not None and a.visible and a.x is not None and a.y is not None:
                ann[f] = (a.x, a.y, 1.0)
        per_user[(user_id, 1)].append(track_accuracy(ann, gt, asked, query[track_id]))

    # (track, phase) -> the newest revision's id, points and per-frame provenance
    newest: dict[tuple[int, int], tuple[int, np.ndarray, np.ndarray]] = {}
    refined: dict[tuple[int, int, int], np.ndarray] = {}  # (user, track, phase) -> newest
    for rev in repository.revisions_of(session, track_ids, (1, 2, 3)):
        if rev.phase == 1 and rev.track_id in queue_copy:
            continue
        pts = decode_points(rev.points, rev.num_frames)
        newest[(rev.track_id, rev.phase)] = (rev.id, pts, frame_provenance(rev.meta, len(pts)))
        if rev.phase >= 2 and rev.author_id is not None:
            refined[(rev.author_id, rev.track_id, rev.phase)] = pts
    for (user_id, track_id, phase), pts in refined.items():
        gt = truth[track_id]
        frames = _frames_but_query(len(gt), query[track_id])
        per_user[(user_id, phase)].append(track_accuracy(pts, gt, frames, query[track_id]))

    phases: dict[int, list[Accuracy]] = defaultdict(list)
    per_video: dict[tuple[int, int], list[Accuracy]] = defaultdict(list)
    by_provenance: dict[tuple[int, str], list[Accuracy]] = defaultdict(list)
    for (track_id, phase), (_rid, pts, codes) in sorted(newest.items()):
        gt = truth[track_id]
        frames = _frames_but_query(len(gt), query[track_id])
        acc = track_accuracy(pts, gt, frames, query[track_id])
        phases[phase].append(acc)
        per_video[(source[track_id], phase)].append(acc)
        if len(codes) != len(gt):
            continue
        for p in Provenance:
            mine = [f for f in frames if codes[f] == p]
            by_provenance[(phase, p.name)].append(track_accuracy(pts, gt, mine, query[track_id]))

    names = repository.user_names(session, {u for u, _p in per_user})
    annotators = [
        AnnotatorScore(u, names.get(u, f"user {u}"), p, len(accs), merge_all(accs))
        for (u, p), accs in sorted(per_user.items(), key=lambda kv: (kv[0][1], kv[0][0]))
    ]
    video_names = repository.video_names(session, {v for v, _p in per_video})
    videos = [
        VideoScore(v, video_names.get(v, f"video {v}"), p, len(accs), merge_all(accs))
        for (v, p), accs in sorted(per_video.items())
    ]
    return QualityReport(
        scope_kind=scope_kind,
        scope_id=scope_id,
        scope_name=scope_name,
        gold_tracks=len(track_ids),
        overall=merge_all(a.accuracy for a in annotators),
        phases={p: merge_all(accs) for p, accs in sorted(phases.items())},
        phase_tracks={p: len(accs) for p, accs in sorted(phases.items())},
        annotators=annotators,
        videos=videos,
        provenance={
            phase: {p.name: merge_all(by_provenance[(phase, p.name)]) for p in Provenance}
            for phase in sorted(phases)
        },
    )


def worker_scores(session: Session, campaign_id: int) -> dict[int, Accuracy]:
    """Each worker's phase-1 accuracy on this campaign's gold (for its progress page)."""
    report = quality_report(session, "campaign", campaign_id, "")
    return {a.user_id: a.accuracy for a in report.annotators if a.phase == 1}
