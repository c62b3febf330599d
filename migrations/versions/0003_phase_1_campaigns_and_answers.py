"""phase 1 campaigns and answers

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-13

Phase-1 crowd campaigns, their videos and answers; tracks get an accepted revision.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0003"
down_revision: str | None = "0002"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "campaigns",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=128), nullable=False),
        sa.Column("phase", sa.Integer(), nullable=False),
        sa.Column("segment_length", sa.Integer(), nullable=False),
        sa.Column("redundancy", sa.Integer(), nullable=False),
        sa.Column("lease_seconds", sa.Integer(), nullable=False),
        sa.Column("gold_share", sa.Float(), nullable=False),
        sa.Column("completion_code", sa.String(length=64), nullable=False),
        sa.Column("redirect_url", sa.String(length=1024), nullable=True),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("created_by", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["created_by"],
            ["users.id"],
            name=op.f("fk_campaigns_created_by_users"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_campaigns")),
        sa.UniqueConstraint("name", name=op.f("uq_campaigns_name")),
    )
    op.create_table(
        "campaign_videos",
        sa.Column("campaign_id", sa.Integer(), nullable=False),
        sa.Column("video_id", sa.Integer(), nullable=False),
        sa.ForeignKeyConstraint(
            ["campaign_id"],
            ["campaigns.id"],
            name=op.f("fk_campaign_videos_campaign_id_campaigns"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["video_id"],
            ["videos.id"],
            name=op.f("fk_campaign_videos_video_id_videos"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("campaign_id", "video_id", name=op.f("pk_campaign_videos")),
    )
    op.create_table(
        "phase1_answers",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("idempotency_key", sa.String(length=64), nullable=False),
        sa.Column("lease_id", sa.Integer(), nullable=False),
        sa.Column("task_id", sa.Integer(), nullable=False),
        sa.Column("user_id", sa.Integer(), nullable=False),
        sa.Column("frame", sa.Integer(), nullable=False),
        sa.Column("visible", sa.Boolean(), nullable=False),
        sa.Column("x", sa.Float(), nullable=True),
        sa.Column("y", sa.Float(), nullable=True),
        sa.Column("duration_ms", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["lease_id"],
            ["leases.id"],
            name=op.f("fk_phase1_answers_lease_id_leases"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["task_id"],
            ["tasks.id"],
            name=op.f("fk_phase1_answers_task_id_tasks"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["user_id"],
            ["users.id"],
            name=op.f("fk_phase1_answers_user_id_users"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_phase1_answers")),
        sa.UniqueConstraint("idempotency_key", name=op.f("uq_phase1_answers_idempotency_key")),
    )
    with op.batch_alter_table("phase1_answers", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_phase1_answers_lease_id"), ["lease_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_phase1_answers_task_id"), ["task_id"], unique=False)
        batch_op.create_index(batch_op.f("ix_phase1_answers_user_id"), ["user_id"], unique=False)

    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.create_unique_constraint(
            batch_op.f("uq_leases_task_id_user_id"), ["task_id", "user_id"]
        )

    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.add_column(sa.Column("campaign_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("slots", sa.Integer(), nullable=False, server_default="1"))
        batch_op.create_index(batch_op.f("ix_tasks_campaign_id"), ["campaign_id"], unique=False)
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_campaign_id_campaigns"),
            "campaigns",
            ["campaign_id"],
            ["id"],
            ondelete="CASCADE",
        )

    with op.batch_alter_table("tracks", schema=None) as batch_op:
        batch_op.add_column(sa.Column("accepted_revision_id", sa.Integer(), nullable=True))
        batch_op.create_foreign_key(
            batch_op.f("fk_tracks_accepted_revision_id_track_revisions"),
            "track_revisions",
            ["accepted_revision_id"],
            ["id"],
            ondelete="SET NULL",
            use_alter=True,
        )


def downgrade() -> None:
    with op.batch_alter_table("tracks", schema=None) as batch_op:
        batch_op.drop_constraint(
            batch_op.f("fk_tracks_accepted_revision_id_track_revisions"), type_="foreignkey"
        )
        batch_op.drop_column("accepted_revision_id")

    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("fk_tasks_campaign_id_campaigns"), type_="foreignkey")
        batch_op.drop_index(batch_op.f("ix_tasks_campaign_id"))
        batch_op.drop_column("slots")
        batch_op.drop_column("campaign_id")

    with op.batch_alter_table("leases", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("uq_leases_task_id_user_id"), type_="unique")

    with op.batch_alter_table("phase1_answers", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_phase1_answers_user_id"))
        batch_op.drop_index(batch_op.f("ix_phase1_answers_task_id"))
        batch_op.drop_index(batch_op.f("ix_phase1_answers_lease_id"))

    op.drop_table("phase1_answers")
    op.drop_table("campaign_videos")
    op.drop_table("campaigns")
