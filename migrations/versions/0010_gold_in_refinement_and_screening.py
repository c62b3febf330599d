"""gold in refinement queues, refiner screening

Revision ID: 0010
Revises: 0009
Create Date: 2026-12-16

Issue 11 items 2 and 4. ``gold_videos.queue_id``: a refinement queue's own copy of a gold video
(as ``campaign_id`` is a campaign's). ``screenings``: a candidate refiner's screening queue of
gold copies, its pass threshold (share within 2 px) and the admin's final decision.
``users.screening_status``: candidate / promoted / rejected; every existing account is
promoted, so nothing that works today stops working.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0010"
down_revision: str | None = "0009"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    with op.batch_alter_table("gold_videos", schema=None) as batch_op:
        batch_op.add_column(sa.Column("queue_id", sa.Integer(), nullable=True))
        batch_op.create_index(batch_op.f("ix_gold_videos_queue_id"), ["queue_id"], unique=False)
        batch_op.create_foreign_key(
            batch_op.f("fk_gold_videos_queue_id_refine_queues"),
            "refine_queues",
            ["queue_id"],
            ["id"],
            ondelete="CASCADE",
        )
    with op.batch_alter_table("users", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column(
                "screening_status",
                sa.String(length=16),
                server_default="promoted",
                nullable=False,
            )
        )
    op.create_table(
        "screenings",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("candidate_id", sa.Integer(), nullable=False),
        sa.Column("queue_id", sa.Integer(), nullable=False),
        sa.Column("threshold", sa.Float(), nullable=False),
        sa.Column("decision", sa.String(length=16), nullable=True),
        sa.Column("decided_by", sa.Integer(), nullable=True),
        sa.Column("decided_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("created_by", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["candidate_id"],
            ["users.id"],
            name=op.f("fk_screenings_candidate_id_users"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["queue_id"],
            ["refine_queues.id"],
            name=op.f("fk_screenings_queue_id_refine_queues"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["decided_by"],
            ["users.id"],
            name=op.f("fk_screenings_decided_by_users"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["created_by"],
            ["users.id"],
            name=op.f("fk_screenings_created_by_users"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_screenings")),
        sa.UniqueConstraint("queue_id", name=op.f("uq_screenings_queue_id")),
    )
    op.create_index(
        op.f("ix_screenings_candidate_id"), "screenings", ["candidate_id"], unique=False
    )


def downgrade() -> None:
    op.drop_index(op.f("ix_screenings_candidate_id"), table_name="screenings")
    op.drop_table("screenings")
    with op.batch_alter_table("users", schema=None) as batch_op:
        batch_op.drop_column("screening_status")
    with op.batch_alter_table("gold_videos", schema=None) as batch_op:
        batch_op.drop_constraint("fk_gold_videos_queue_id_refine_queues", type_="foreignkey")
        batch_op.drop_index(batch_op.f("ix_gold_videos_queue_id"))
        batch_op.drop_column("queue_id")
