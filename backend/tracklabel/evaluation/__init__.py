"""File-based tracker evaluation on an ITTO-layout ground truth tree (METRICS.md, FORMATS.md)."""
