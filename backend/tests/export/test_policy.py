"""Which revision an export takes (pure: no database)."""

from __future__ import annotations

import datetime as dt

import pytest

from tracklabel.export.policy import (
    RevisionInfo,
    RevisionPolicy,
    chain_annotators,
    choose_revision,
    revision_chain,
    skip_reason,
)

T0 = dt.datetime(2025, 1, 1, tzinfo=dt.UTC)


def rev(rid: int, phase: int, minutes: int, **kw: object) -> RevisionInfo:
    return RevisionInfo(rid, 1, phase, T0 + dt.timedelta(minutes=minutes), **kw)  # type: ignore[arg-type]


# id: phase, minutes after T0
REVS = [rev(1, 1, 0), rev(2, 2, 10), rev(3, 1, 50), rev(4, 3, 20), rev(5, 2, 40), rev(6, 3, 5)]

CASES = [
    # policy, accepted id, revisions, expected id
    ("accepted", None, REVS, 4),  # phase 3 beats phase 2 beats 1; newest phase-3 one
    ("accepted", 3, REVS, 3),  # accepted beats a higher and a newer phase
    ("accepted", 99, REVS, 4),  # an accepted id that is not among the revisions is ignored
    ("accepted", None, REVS[:3], 2),  # no phase 3: phase 2 beats a newer phase 1
    ("accepted", None, [rev(1, 2, 10), rev(2, 2, 30)], 2),  # newest within a phase
    ("newest", None, REVS, 3),
    ("newest", 4, REVS, 3),  # acceptance does not matter
    ("phase1", None, REVS, 3),
    ("phase2", None, REVS, 5),
    ("phase3", None, REVS, 4),
    ("phase3", None, REVS[:3], None),
    ("accepted", None, [], None),
    # equal timestamps (one transaction): the later id is the newer
    ("newest", None, [rev(7, 2, 0), rev(8, 2, 0)], 8),
    ("accepted", None, [rev(8, 2, 0), rev(7, 2, 0)], 8),
]


@pytest.mark.parametrize(("policy", "accepted", "revisions", "expected"), CASES)
def test_choose_revision(
    policy: str, accepted: int | None, revisions: list[RevisionInfo], expected: int | None
) -> None:
    chosen = choose_revision(revisions, accepted, RevisionPolicy(policy))
    assert (chosen.id if chosen else None) == expected


def test_skip_reasons() -> None:
    assert skip_reason(RevisionPolicy.accepted, False) == "no revision"
    assert skip_reason(RevisionPolicy.phase2, True) == "no phase-2 revision"
    assert RevisionPolicy.phase3.phase == 3 and RevisionPolicy.newest.phase is None


def test_chain_and_annotators() -> None:
    imported = rev(1, 2, 0, recorded_annotators=("Ann", "Bo"))
    worked = rev(2, 3, 5, parent_id=1, author_id=10)
    again = rev(3, 3, 9, parent_id=2, author_id=11)
    redo = rev(4, 3, 12, parent_id=3, author_id=10)
    by_id = {r.id: r for r in (imported, worked, again, redo)}
    chain = revision_chain(redo, by_id)
    assert [r.id for r in chain] == [1, 2, 3, 4]
    names = {10: "carla", 11: "dan"}
    assert chain_annotators(chain, names) == ["Ann", "Bo", "carla", "dan"]
    # a parent outside the map (another video, or deleted) ends the chain; cycles end too
    assert [r.id for r in revision_chain(worked, {2: worked})] == [2]
    loop = {1: rev(1, 1, 0, parent_id=2), 2: rev(2, 1, 1, parent_id=1)}
    assert [r.id for r in revision_chain(loop[2], loop)] == [1, 2]
