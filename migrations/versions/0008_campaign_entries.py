"""campaign entries and crowd identities

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-16

Issue 9 items 5 and 6. ``campaign_entries``: who entered which campaign through its link, with
the crowd platform's ids (worker, assignment/session, HIT/study) and the client's address; a
phase-1 claim needs one. ``users.identity_index``: a crowd platform's worker id may stand for
more than one identity (another browser with the same worker id but without its assignment id
is someone else), numbered from 1; unique per (platform, external id, index). ``leases.entry_id``:
the entry a lease was claimed under (the payment sheet's assignment).
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0008"
down_revision: str | None = "0007"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "campaign_entries",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("campaign_id", sa.Integer(), nullable=False),
        sa.Column("user_id", sa.Integer(), nullable=False),
        sa.Column("platform", sa.String(length=32), nullable=True),
        sa.Column("worker_id", sa.String(length=128), nullable=True),
        sa.Column("assignment_id", sa.String(length=128), nullable=True),
        sa.Column("study_id", sa.String(length=128), nullable=True),
        sa.Column("address", sa.String(length=64), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("last_entered_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["campaign_id"],
            ["campaigns.id"],
            name=op.f("fk_campaign_entries_campaign_id_campaigns"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["user_id"],
            ["users.id"],
            name=op.f("fk_campaign_entries_user_id_users"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_campaign_entries")),
    )
    op.create_index(
        "ix_campaign_entries_campaign_user", "campaign_entries", ["campaign_id", "user_id"]
    )
    op.create_index(
        "ix_campaign_entries_campaign_address",
        "campaign_entries",
        ["campaign_id", "address", "created_at"],
    )
    op.create_index(
        "ix_campaign_entries_assignment",
        "campaign_entries",
        ["platform", "worker_id", "assignment_id"],
    )
    with op.batch_alter_table("users", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("identity_index", sa.Integer(), server_default="1", nullable=False)
        )
        batch_op.drop_constraint("uq_users_platform_external_id", type_="unique")
        batch_op.create_unique_constraint(
            batch_op.f("uq_users_platform_external_id_identity_index"),
            ["platform", "external_id", "identity_index"],
        )
    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.add_column(sa.Column("entry_id", sa.Integer(), nullable=True))
        batch_op.create_foreign_key(
            batch_op.f("fk_leases_entry_id_campaign_entries"),
            "campaign_entries",
            ["entry_id"],
            ["id"],
            ondelete="SET NULL",
        )


def downgrade() -> None:
    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.drop_constraint("fk_leases_entry_id_campaign_entries", type_="foreignkey")
        batch_op.drop_column("entry_id")
    with op.batch_alter_table("users", schema=None) as batch_op:
        batch_op.drop_constraint("uq_users_platform_external_id_identity_index", type_="unique")
        batch_op.create_unique_constraint(
            batch_op.f("uq_users_platform_external_id"), ["platform", "external_id"]
        )
        batch_op.drop_column("identity_index")
    op.drop_table("campaign_entries")
