"""CSV cells that are safe to open in a spreadsheet (OWASP "CSV Injection").

A text cell that starts with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return is read as
a formula by Excel, LibreOffice and Google Sheets; such a cell gets a leading ``'``, which the
spreadsheet shows as text and does not evaluate. Numbers are written as they are (a negative
coordinate stays a number). The csv module quotes separators and quotes inside a cell. Every
CSV Tracklabel writes goes through ``safe_row`` (or ``safe_cell`` for its text columns).
"""

from __future__ import annotations

from collections.abc import Iterable

FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def safe_cell(value: object) -> object:
    if isinstance(value, str) and value.startswith(FORMULA_START):
        return "'" + value
    return value


def safe_row(values: Iterable[object]) -> list[object]:
    return [safe_cell(v) for v in values]
