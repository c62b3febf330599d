"""Kubric gold: videos with exact ground-truth tracks, mixed unseen into annotation queues, and
the accuracy of the people who annotate them (PRODUCT.md item 8, METRICS.md "Annotator
accuracy").

Ground truth lives only in ``gold_tracks`` and is read only by admin services: no response to a
worker or refiner is built from it.
"""
