"""CSV export (FORMATS.md "CSV"): one row per (track, frame), written one video at a time.

Columns ``video, track_id, kind, object_id, frame, x, y, visible, phase, revision_id,
provenance``; x and y are the exported positions (occluded frames carried, as in the ITTO files)
printed as the shortest decimal that reads back to the same float32; ``object_id`` is empty
without an object; ``visible`` is 1 or 0; ``kind`` is the query kind (manual stays manual);
``provenance`` is ``human``, ``confirmed`` or ``unconfirmed`` (tracks/provenance.py). With
unconfirmed frames left out, their rows are not written: a row per labelled (track, frame).
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Iterable, Iterator

from tracklabel.export.plan import VideoArrays, VideoPlan
from tracklabel.spreadsheet import safe_cell
from tracklabel.tracks.provenance import NAMES

COLUMNS = (
    "video",
    "track_id",
    "kind",
    "object_id",
    "frame",
    "x",
    "y",
    "visible",
    "phase",
    "revision_id",
    "provenance",
)


def csv_chunks(
    arrays: Iterable[tuple[VideoPlan, VideoArrays]], advance: Callable[[int], None] | None = None
) -> Iterator[bytes]:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for video, data in arrays:
        # Names are text from users (cells that could start a formula); the rest are numbers
        # and the query kinds (fixed words).
        name, t = safe_cell(video.video.name), video.video.num_frames
        # numpy prints float32 as its shortest round-tripping decimal (12.345, not 12.3450002).
        xs, ys = data.xy[..., 0].astype(str), data.xy[..., 1].astype(str)
        visible = data.visible.astype(int)
        for k, track in enumerate(video.tracks):
            obj = "" if track.object_label is None else track.object_label
            codes = data.provenance[k]
            writer.writerows(
                (
                    name,
                    track.track_id,
                    track.kind,
                    obj,
                    f,
                    xs[k, f],
                    ys[k, f],
                    visible[k, f],
                    track.phase,
                    track.revision_id,
                    NAMES[codes[f]],
                )
                for f in range(t)
                if not data.omitted[k, f]
            )
        yield buf.getvalue().encode()
        buf.seek(0)
        buf.truncate()
        if advance is not None:
            advance(t)
    if buf.tell():
        yield buf.getvalue().encode()
