"""Track assist for a refiner's track (issue 12): proposals between the refiner's keyframes."""

from __future__ import annotations

import math
from typing import Literal

from fastapi import APIRouter
from pydantic import BaseModel, Field

from tracklabel.api.deps import SessionDep, StaffUser, StoreDep
from tracklabel.api.params import Finite, FrameIndex, Id
from tracklabel.api.routing import TransactionalRoute
from tracklabel.assist import service
from tracklabel.assist.engine import Keyframe, Mode, Status

router = APIRouter(tags=["refine"], route_class=TransactionalRoute)

STATUS_NAMES = {s.value: s.name for s in Status}


class KeyframeIn(BaseModel):
    frame: FrameIndex
    x: Finite
    y: Finite
    visible: bool


class AssistIn(BaseModel):
    """The track's keyframes (the frames a person placed, with their visibility) and the span
    to fill, from one keyframe to a later one; keyframes inside it split it."""

    # The whole track's keyframes may come: only those of the span are used.
    keyframes: list[KeyframeIn] = Field(min_length=2, max_length=100_000)
    start: FrameIndex
    end: FrameIndex
    mode: Mode = Mode.flow


class ProposedFrameOut(BaseModel):
    frame: int
    # null where nothing is proposed (uncertain, not filled)
    x: float | None
    y: float | None
    status: Literal["keyframe", "proposed", "uncertain", "not_filled"]


class NotFilledOut(BaseModel):
    start: int
    end: int
    reason: str


class AssistOut(BaseModel):
    start: int
    end: int
    mode: Mode
    frames: list[ProposedFrameOut]
    not_filled: list[NotFilledOut]
    seconds: float  # server time to compute it


def _coord(v: float) -> float | None:
    return None if math.isnan(v) else v


@router.post("/api/refine/assignments/{lease_id}/assist")
def assist(
    lease_id: Id, body: AssistIn, user: StaffUser, session: SessionDep, store: StoreDep
) -> AssistOut:
    """Positions proposed for every frame of the span: ``proposed`` (machine-made until a
    person confirms them), ``uncertain`` (the forward–backward check failed: no position),
    ``not_filled`` (a hidden keyframe ends the sub-span). Only for the refiner holding the
    track, where the queue has assist enabled."""
    keys = [Keyframe(k.frame, k.x, k.y, k.visible) for k in body.keyframes]
    r = service.assist_assignment(
        session, store, lease_id, user, keys, (body.start, body.end), body.mode
    )
    frames = [
        ProposedFrameOut(
            frame=r.start + i,
            x=_coord(float(r.xy[i, 0])),
            y=_coord(float(r.xy[i, 1])),
            status=STATUS_NAMES[int(r.status[i])],
        )
        for i in range(len(r.status))
    ]
    return AssistOut(
        start=r.start,
        end=r.end,
        mode=r.mode,
        frames=frames,
        not_filled=[NotFilledOut(start=a, end=b, reason=why) for a, b, why in r.not_filled],
        seconds=round(r.seconds, 4),
    )
