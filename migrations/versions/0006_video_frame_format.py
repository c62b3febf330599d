"""video frame format

Revision ID: 0006
Revises: 0005
Create Date: 2026-12-21

How a video's frames are stored (issue 13, frame fidelity): "jpeg" (JPEG sources byte for byte,
or frames Tracklabel encoded as JPEG) or "png" (frames Tracklabel encoded losslessly). Every
video ingested before this revision has JPEG frames.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0006"
down_revision: str | None = "0005"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("frame_format", sa.String(length=8), server_default="jpeg", nullable=False)
        )


def downgrade() -> None:
    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.drop_column("frame_format")
