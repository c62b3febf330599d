"""login failures

Revision ID: 0007
Revises: 0006
Create Date: 2026-12-16

Failed sign-ins, kept for the throttle (issue 9 item 8): per account and per client address
within a window, counted in the database so that every server process sees them all.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0007"
down_revision: str | None = "0006"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "login_failures",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("username", sa.String(length=64), nullable=False),
        sa.Column("address", sa.String(length=64), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_login_failures")),
    )
    op.create_index(
        "ix_login_failures_username_created_at", "login_failures", ["username", "created_at"]
    )
    op.create_index(
        "ix_login_failures_address_created_at", "login_failures", ["address", "created_at"]
    )
    op.create_index(op.f("ix_login_failures_created_at"), "login_failures", ["created_at"])


def downgrade() -> None:
    op.drop_table("login_failures")
