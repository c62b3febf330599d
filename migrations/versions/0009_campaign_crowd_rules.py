"""campaign crowd rules

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-16

Issue 9 item 7 and issue 10 item 4. ``campaigns.require_platform_ids``: entry needs the platform's
assignment/session and HIT/study ids. ``campaigns.first_answer_seconds``: a new lease lasts this
long (at most the lease time) until its first saved answer (``leases.first_answer_at``), so a
claim that never answers returns its task soon. ``campaigns.min_seconds_per_frame``: workers
answering faster (median per frame) are flagged in the payment sheet. Leases that have answers
get their first answer's time.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0009"
down_revision: str | None = "0008"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("campaigns", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column(
                "require_platform_ids", sa.Boolean(), server_default=sa.false(), nullable=False
            )
        )
        batch_op.add_column(
            sa.Column("first_answer_seconds", sa.Integer(), server_default="300", nullable=False)
        )
        batch_op.add_column(
            sa.Column("min_seconds_per_frame", sa.Float(), server_default="0", nullable=False)
        )
    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.add_column(sa.Column("first_answer_at", sa.DateTime(timezone=True), nullable=True))
    op.execute(
        "UPDATE leases SET first_answer_at = (SELECT min(a.created_at) FROM phase1_answers a"
        " WHERE a.lease_id = leases.id)"
    )


def downgrade() -> None:
    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.drop_column("first_answer_at")
    with op.batch_alter_table("campaigns", schema=None) as batch_op:
        batch_op.drop_column("min_seconds_per_frame")
        batch_op.drop_column("first_answer_seconds")
        batch_op.drop_column("require_platform_ids")
