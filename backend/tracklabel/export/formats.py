"""The export file formats (no heavy imports: the CLI declares its ``--format`` with them)."""

from __future__ import annotations

import enum


class ExportFormat(enum.StrEnum):
    itto = "itto"
    tapvid = "tapvid"
    csv = "csv"
