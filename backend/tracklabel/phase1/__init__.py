"""Phase 1 (crowd): frame order, segments and consensus of coarse tracks."""
