"""The order in which a phase-1 worker labels the frames of a track, and its segments.

ITTO shows frames chronologically for a frame-0 query; for a later query frame, from the query
frame forward to the end, then backward to frame 0 (temporal proximity to the reference).

The query frame itself is not in the order: its answer is the query point (visible), and the
worker sees that frame as the reference beside every other frame. Every other frame is
labelled exactly once, so ``len(order) == num_frames - 1``.
"""

from __future__ import annotations


def phase1_frame_order(
    query_frame: int, num_frames: int, segment: tuple[int, int] | None = None
) -> list[int]:
    """Frames to label, in order. ``segment=(index, length)`` returns only that segment of
    ``segments(order, length)`` (what one worker's task covers)."""
    if num_frames < 1 or not 0 <= query_frame < num_frames:
        raise ValueError(f"query frame {query_frame} outside a {num_frames}-frame video")
    order = list(range(query_frame + 1, num_frames)) + list(range(query_frame - 1, -1, -1))
    if segment is None:
        return order
    index, length = segment
    parts = segments(order, length)
    if not 0 <= index < len(parts):
        raise ValueError(f"segment {index} outside 0..{len(parts) - 1}")
    return parts[index]


def segments(order: list[int], segment_length: int) -> list[list[int]]:
    """Consecutive pieces of ``order`` of ``segment_length`` frames (the last may be shorter);
    0 means one segment with the whole track. An empty order (a one-frame video) has none.

    A segment may span the turn from the forward to the backward part: each frame is still
    compared with the reference frame, so the jump costs the worker nothing.
    """
    if segment_length < 0:
        raise ValueError("segment_length must be >= 0")
    if not order:
        return []
    if segment_length == 0:
        return [list(order)]
    return [list(order[n : n + segment_length]) for n in range(0, len(order), segment_length)]
