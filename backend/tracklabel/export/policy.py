"""Which revision of a track an export (or the dataset statistics) uses. Pure: no database.

Policies (the ``--revision`` option and the ``revision`` query parameter):

- ``accepted`` (default): the revision a reviewer accepted, else the best one there is — the
  highest phase, and within it the newest;
- ``newest``: the newest revision whatever its phase;
- ``phase1`` / ``phase2`` / ``phase3``: the newest revision of exactly that phase.

"Newest" is the latest ``created_at``, ties broken by the larger id (rows written in one
transaction can share a timestamp, and ids grow with insertion). A track without a matching
revision is skipped, with a reason the export reports.
"""

from __future__ import annotations

import datetime as dt
import enum
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass


class RevisionPolicy(enum.StrEnum):
    accepted = "accepted"
    newest = "newest"
    phase1 = "phase1"
    phase2 = "phase2"
    phase3 = "phase3"

    @property
    def phase(self) -> int | None:
        return int(self.value[-1]) if self.value.startswith("phase") else None


class Unconfirmed(enum.StrEnum):
    """What an export does with frames an assist proposed and nobody confirmed (the
    ``--unconfirmed`` option and the ``unconfirmed`` query parameter)."""

    keep = "keep"  # exported like every other frame; the provenance says which they are
    omit = "omit"  # left out: not visible in the arrays, listed as unlabelled, no CSV row


@dataclass(frozen=True)
class RevisionInfo:
    """What the choice needs of a revision (its points are loaded only once it is chosen)."""

    id: int
    track_id: int
    phase: int
    created_at: dt.datetime
    parent_id: int | None = None
    author_id: int | None = None
    # Names kept in the revision's meta by an import (the authors are not users here).
    recorded_annotators: tuple[str, ...] = ()
    # Provenance (tracks/provenance.py): unconfirmed and confirmed assist proposals.
    machine_frames: tuple[int, ...] | None = None
    confirmed_frames: tuple[int, ...] | None = None


def _newest_key(r: RevisionInfo) -> tuple[dt.datetime, int]:
    return r.created_at, r.id


def choose_revision(
    revisions: Sequence[RevisionInfo], accepted_id: int | None, policy: RevisionPolicy
) -> RevisionInfo | None:
    """The revision ``policy`` picks among one track's ``revisions``, or None."""
    if not revisions:
        return None
    if policy is RevisionPolicy.accepted:
        accepted = next((r for r in revisions if r.id == accepted_id), None)
        if accepted is not None:
            return accepted
        return max(revisions, key=lambda r: (r.phase, *_newest_key(r)))
    wanted = policy.phase
    candidates = [r for r in revisions if wanted is None or r.phase == wanted]
    return max(candidates, key=_newest_key) if candidates else None


def skip_reason(policy: RevisionPolicy, has_revisions: bool) -> str:
    if not has_revisions:
        return "no revision"
    return f"no phase-{policy.phase} revision"


def revision_chain(chosen: RevisionInfo, by_id: Mapping[int, RevisionInfo]) -> list[RevisionInfo]:
    """``chosen`` and its ancestors, oldest first (a parent missing from ``by_id`` ends it)."""
    chain = [chosen]
    seen = {chosen.id}
    parent = chosen.parent_id
    while parent is not None and parent in by_id and parent not in seen:
        seen.add(parent)
        chain.append(by_id[parent])
        parent = by_id[parent].parent_id
    chain.reverse()
    return chain


def chain_annotators(chain: Iterable[RevisionInfo], names: Mapping[int, str]) -> list[str]:
    """Everyone who worked on the chain, oldest first, each once: recorded names of imported
    revisions and the authors' names (``names``: user id → name)."""
    out: list[str] = []
    for revision in chain:
        people = list(revision.recorded_annotators)
        if revision.author_id is not None and revision.author_id in names:
            people.append(names[revision.author_id])
        for person in people:
            if person not in out:
                out.append(person)
    return out
