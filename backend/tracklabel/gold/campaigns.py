"""Gold in a campaign: which gold videos it mixes in, their copies, and the admin's warnings
about what would still let a worker tell gold from real work."""

from __future__ import annotations

from collections.abc import Sequence

from sqlalchemy.orm import Session

from tracklabel.errors import InvalidInput
from tracklabel.gold import repository
from tracklabel.gold.copies import copy_gold_video
from tracklabel.gold.models import GoldVideo
from tracklabel.media.models import Video
from tracklabel.media.storage import MediaStore
from tracklabel.tasks.models import Campaign


def check_choice(
    session: Session, real: Sequence[Video], gold_ids: Sequence[int], share: float
) -> list[tuple[Video, GoldVideo]]:
    """The chosen gold videos; refuses gold among the real videos, non-gold among the gold,
    copies, and a gold share without gold videos (or gold videos without a share)."""
    marked = repository.gold_videos_by_id(session, [v.id for v in real])
    if marked:
        vid = min(marked)
        raise InvalidInput(f"video {vid} is a gold video: choose it as a gold video, not as work")
    chosen = []
    for vid in dict.fromkeys(gold_ids):
        video = session.get(Video, vid)
        gold = repository.get_gold_video(session, vid)
        if video is None or gold is None or gold.is_copy:
            raise InvalidInput(f"video {vid} is not an imported gold video", code="not_gold")
        chosen.append((video, gold))
    if share > 0 and not chosen:
        raise InvalidInput("a gold share above 0 needs gold videos (gold_video_ids)")
    if chosen and share <= 0:
        raise InvalidInput("gold videos need a gold share above 0")
    return chosen


def _span(values: Sequence[float]) -> str:
    lo, hi = min(values), max(values)
    return f"{lo:g}" if lo == hi else f"{lo:g}–{hi:g}"


def tell_warnings(real: Sequence[Video], gold: Sequence[Video]) -> list[str]:
    """What a worker could see that sets the gold videos apart from the real ones: frame size,
    frame rate, length (the frames list and segment count show it)."""
    if not real:
        return []
    sizes = {(v.width, v.height) for v in real}
    fps = [v.fps for v in real]
    frames = [v.num_frames for v in real]
    out = []
    for g in gold:
        tells = []
        if (g.width, g.height) not in sizes:
            shown = ", ".join(f"{w}×{h}" for w, h in sorted(sizes))
            tells.append(f"it is {g.width}×{g.height}, the real videos {shown}")
        if not min(fps) <= g.fps <= max(fps):
            tells.append(f"it plays at {g.fps:g} fps, the real videos at {_span(fps)}")
        if not min(frames) <= g.num_frames <= max(frames):
            tells.append(f"it has {g.num_frames} frames, the real videos {_span(frames)}")
        formats = {v.frame_format for v in real}
        if g.frame_format not in formats:
            shown = ", ".join(sorted(formats))
            tells.append(f"its frames are served as {g.frame_format}, the real videos' as {shown}")
        if tells:
            out.append(
                f"gold video {g.name!r}: {'; '.join(tells)} — a worker could tell it apart "
                "(import it with --size, or make gold with `tracklabel synth` / "
                "`tracklabel kubric-render` at the real videos' size and length)"
            )
    return out


def make_copies(
    session: Session,
    store: MediaStore,
    chosen: Sequence[tuple[Video, GoldVideo]],
    campaign: Campaign,
) -> list[Video]:
    return [copy_gold_video(session, store, v, g, campaign=campaign) for v, g in chosen]
