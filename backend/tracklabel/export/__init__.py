"""Exports of a dataset (ITTO layout, TAP-Vid pickle, CSV), import of ITTO trees, and dataset
statistics from the database (FORMATS.md, METRICS.md "Dataset statistics")."""
