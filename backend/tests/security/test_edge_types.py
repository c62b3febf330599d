"""The class guard for issue 9 item 1: every integer a request can carry is bounded to the
database's range, and every token parameter has an alphabet, as the OpenAPI declares them.
A route or body field added without the aliases of tracklabel.api.params fails here."""

from __future__ import annotations

from typing import Any

from tracklabel.api.app import create_app
from tracklabel.api.params import INT4_MAX
from tracklabel.db import Database
from tracklabel.settings import Settings


def _openapi(tmp_path) -> dict[str, Any]:  # type: ignore[no-untyped-def]
    settings = Settings(database_url="sqlite://", var_dir=tmp_path)
    return create_app(settings, db=Database("sqlite://")).openapi()


def _walk(schema: Any, defs: dict[str, Any], where: str, seen: frozenset[str] = frozenset()):  # type: ignore[no-untyped-def]
    if not isinstance(schema, dict):
        return
    ref = schema.get("$ref")
    if ref:
        name = ref.rsplit("/", 1)[1]
        if name not in seen:
            yield from _walk(defs[name], defs, f"{where}->{name}", seen | {name})
        return
    if schema.get("type") == "integer":
        yield where, schema
    for key in ("anyOf", "oneOf", "allOf", "prefixItems"):
        for i, sub in enumerate(schema.get(key, [])):
            yield from _walk(sub, defs, f"{where}[{i}]", seen)
    if "items" in schema:
        yield from _walk(schema["items"], defs, f"{where}[]", seen)
    for name, sub in schema.get("properties", {}).items():
        yield from _walk(sub, defs, f"{where}.{name}", seen)
    if isinstance(schema.get("additionalProperties"), dict):
        yield from _walk(schema["additionalProperties"], defs, f"{where}{{}}", seen)


def test_every_request_integer_is_bounded_to_the_column_range(tmp_path) -> None:  # type: ignore[no-untyped-def]
    spec = _openapi(tmp_path)
    defs = spec["components"]["schemas"]
    found, unbounded = 0, []
    for path, operations in spec["paths"].items():
        for method, op in operations.items():
            sources = [(f"{p['in']} {p['name']}", p["schema"]) for p in op.get("parameters", [])]
            for media in op.get("requestBody", {}).get("content", {}).values():
                sources.append(("body", media.get("schema", {})))
            for label, schema in sources:
                for where, integer in _walk(schema, defs, label):
                    found += 1
                    lo, hi = integer.get("minimum"), integer.get("maximum")
                    if lo is None or hi is None or hi > INT4_MAX or lo < -INT4_MAX - 1:
                        unbounded.append(f"{method.upper()} {path} {where}")
    assert found > 30
    assert not unbounded, "integers without the database's bounds:\n" + "\n".join(unbounded)


def test_every_token_parameter_has_an_alphabet(tmp_path) -> None:  # type: ignore[no-untyped-def]
    spec = _openapi(tmp_path)
    tokens = [
        (path, p["schema"])
        for path, operations in spec["paths"].items()
        for op in operations.values()
        for p in op.get("parameters", [])
        if "token" in p["name"]
    ]
    assert len(tokens) >= 2
    for path, schema in tokens:
        assert schema.get("pattern") and schema.get("maxLength"), path
    assert spec["components"]["schemas"]["WorkerLinkIn"]["properties"]["token"]["pattern"]


def test_every_422_is_declared_as_the_error_body_the_api_sends(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Issue 9 item 10: the 422 bodies match the schema the API declares."""
    spec = _openapi(tmp_path)
    assert "HTTPValidationError" not in spec["components"]["schemas"]
    for path, operations in spec["paths"].items():
        for method, op in operations.items():
            if op.get("parameters") or op.get("requestBody"):
                r422 = op["responses"]["422"]["content"]["application/json"]["schema"]
                assert r422 == {"$ref": "#/components/schemas/ErrorOut"}, (method, path)
