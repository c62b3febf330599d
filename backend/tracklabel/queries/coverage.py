"""The choice a mask re-import needs when it does not cover the current masks (no heavy imports:
the CLI declares its option with it)."""

from __future__ import annotations

from enum import StrEnum

NOT_COVERING = "masks_not_covering"


class MissingFrames(StrEnum):
    """What a re-import does with frames that have objects now but no file in the import:
    refuse the import (the default), keep their current masks, or clear them."""

    refuse = "refuse"
    keep = "keep"
    clear = "clear"
