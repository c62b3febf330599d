"""Fuzzing (issue 9, "Keep it closed"): schemathesis generates requests from the OpenAPI the
app serves, valid and invalid, for every operation, as each role of the authorization matrix,
on the matrix's world (so ids often name real things). Every answer must be free of 5xx and
conform to the schema: its status is one the operation declares, its body and content type
and headers are what it declares for that status.

Bounded: FUZZ_EXAMPLES cases per operation and role (more for the roles that get past the
role checks), no shrinking, derandomised (the same cases on every run;
TRACKLABEL_FUZZ_SEED=<n> draws others, TRACKLABEL_FUZZ_SCALE=<k> runs k times as many).
Runs on SQLite and, in the Postgres pass, on Postgres, whose integers are narrower.
"""

from __future__ import annotations

import os
import time
from collections import Counter
from pathlib import Path
from typing import Any

import hypothesis
import hypothesis.strategies as st
import schemathesis
from fastapi import FastAPI
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, Phase
from schemathesis import GenerationMode
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from tests.security.test_authorization_matrix import ROLES, World, build_world
from tracklabel.api.deps import SESSION_COOKIE
from tracklabel.db import Database
from tracklabel.media.storage import MediaStore

SCALE = float(os.environ.get("TRACKLABEL_FUZZ_SCALE", "1"))
SEED = os.environ.get("TRACKLABEL_FUZZ_SEED")
# Cases per operation: the roles that pass the role checks reach the code behind them.
FUZZ_EXAMPLES = {"admin": 4, "refiner": 2, "worker": 2}
OTHER_ROLES_EXAMPLES = 1
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
    response_headers_conformance,
]


def _order(op: Any) -> tuple[int, str, str]:
    # Rows that end things run last, so the world is still there for the others: deletions
    # and account changes (a fuzzed id can be the admin's own dataset or a refiner's
    # account), and logging out (which ends the role's session).
    method, path = op.method.upper(), op.path
    last = (
        2
        if path == "/api/auth/logout"
        else int(method == "DELETE" or path.startswith("/api/users/"))
    )
    return last, path, method


def _without_tuples_of_one_type(spec: Any) -> Any:
    """The OpenAPI with each tuple of one item type (a bbox's four numbers) written as an
    array of that type with its length fixed: the same values. schemathesis 4.32 turns
    ``prefixItems`` into the Draft 4 ``items: [...]`` and then rejects that as an invalid
    OpenAPI 3.1 schema when the response is that model itself (e.g. QueryOut), so the
    responses of those operations could not be checked at all."""
    if isinstance(spec, list):
        return [_without_tuples_of_one_type(v) for v in spec]
    if not isinstance(spec, dict):
        return spec
    out = {k: _without_tuples_of_one_type(v) for k, v in spec.items()}
    prefix = out.get("prefixItems")
    same = isinstance(prefix, list) and prefix and all(item == prefix[0] for item in prefix)
    if same and "items" not in out:
        del out["prefixItems"]
        out["items"] = prefix[0]
        out["minItems"] = out["maxItems"] = len(prefix)
    return out


def _headers(world: World, role: str) -> dict[str, str]:
    if role not in world.creds:
        return {}
    cookie, csrf = world.creds[role]
    return {"Cookie": f"{SESSION_COOKIE}={cookie}", "X-CSRF-Token": csrf}


def _fuzzer(
    strategy: Any, examples: int, headers: dict[str, str], statuses: Counter[int], found: list[str]
) -> Any:
    @hypothesis.settings(
        max_examples=examples,
        deadline=None,
        database=None,
        derandomize=SEED is None,
        phases=[Phase.generate],
        suppress_health_check=list(HealthCheck),
        report_multiple_bugs=False,
    )
    @hypothesis.given(case=strategy)
    def run(case: Any) -> None:
        response = case.call(headers=headers)
        statuses[response.status_code] += 1
        try:
            case.validate_response(response, checks=CHECKS)
        except Exception as exc:  # a check failed: keep the first per operation and role
            if not found:
                found.append(f"{exc}"[:1500])

    return run if SEED is None else hypothesis.seed(int(SEED))(run)


def test_fuzz_every_operation_as_every_role(
    app: FastAPI, db: Database, store: MediaStore, admin_client: TestClient, tmp_path: Path
) -> None:
    world = build_world(app, db, store, tmp_path, admin_client)
    schema = schemathesis.openapi.from_dict(_without_tuples_of_one_type(app.openapi()))
    schema.app, schema.location = app, "/api/openapi.json"
    operations = sorted((result.ok() for result in schema.get_all_operations()), key=_order)
    assert len(operations) >= 75

    failures: list[str] = []
    statuses: Counter[int] = Counter()
    started = time.monotonic()
    for op in operations:
        strategy = st.one_of(
            op.as_strategy(generation_mode=GenerationMode.POSITIVE),
            op.as_strategy(generation_mode=GenerationMode.NEGATIVE),
        )
        for role in ROLES:
            headers = _headers(world, role)
            examples = max(1, round(FUZZ_EXAMPLES.get(role, OTHER_ROLES_EXAMPLES) * SCALE))
            found: list[str] = []
            run = _fuzzer(strategy, examples, headers, statuses, found)
            run()
            failures.extend(f"{op.method.upper()} {op.path} as {role}: {f}" for f in found)

    cases = sum(statuses.values())
    seconds = time.monotonic() - started
    print(
        f"fuzz: {len(operations)} operations x {len(ROLES)} roles, {cases} cases in {seconds:.0f} s"
    )
    print(f"fuzz: statuses {dict(sorted(statuses.items()))}")
    assert cases >= len(operations) * len(ROLES)
    assert not [s for s in statuses if s >= 500], f"server errors: {statuses}"
    assert not failures, f"{len(failures)} operation/role pairs failed:\n\n" + "\n\n".join(failures)
