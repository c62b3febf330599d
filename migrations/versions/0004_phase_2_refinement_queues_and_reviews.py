"""phase 2 refinement queues and reviews

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-16

Phase 2/3 refinement: queues, refinement tasks (queue, base and result revision, assignee,
excluded refiner), viewed frames per lease, review verdicts, idempotent refiner revisions,
and the "challenging" flag that sends a video's phase-2 results to phase 3.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0004"
down_revision: str | None = "0003"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "refine_queues",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("name", sa.String(length=128), nullable=False),
        sa.Column("lease_seconds", sa.Integer(), nullable=False),
        sa.Column("gold_share", sa.Float(), nullable=False),
        sa.Column("assist_enabled", sa.Boolean(), nullable=False),
        sa.Column("status", sa.String(length=16), nullable=False),
        sa.Column("created_by", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["created_by"],
            ["users.id"],
            name=op.f("fk_refine_queues_created_by_users"),
            ondelete="SET NULL",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_refine_queues")),
        sa.UniqueConstraint("name", name=op.f("uq_refine_queues_name")),
    )
    op.create_table(
        "review_events",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("track_id", sa.Integer(), nullable=False),
        sa.Column("revision_id", sa.Integer(), nullable=True),
        sa.Column("reviewer_id", sa.Integer(), nullable=True),
        sa.Column("action", sa.String(length=16), nullable=False),
        sa.Column("comment", sa.Text(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["reviewer_id"],
            ["users.id"],
            name=op.f("fk_review_events_reviewer_id_users"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["revision_id"],
            ["track_revisions.id"],
            name=op.f("fk_review_events_revision_id_track_revisions"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["track_id"],
            ["tracks.id"],
            name=op.f("fk_review_events_track_id_tracks"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_review_events")),
    )
    with op.batch_alter_table("review_events", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_review_events_track_id"), ["track_id"], unique=False)

    op.create_table(
        "refine_views",
        sa.Column("lease_id", sa.Integer(), nullable=False),
        sa.Column("num_frames", sa.Integer(), nullable=False),
        sa.Column("viewed", sa.LargeBinary(), nullable=False),
        sa.Column("updated_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["lease_id"],
            ["leases.id"],
            name=op.f("fk_refine_views_lease_id_leases"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("lease_id", name=op.f("pk_refine_views")),
    )
    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.add_column(sa.Column("queue_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("base_revision_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("result_revision_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("assignee_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("excluded_user_id", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("review_event_id", sa.Integer(), nullable=True))
        batch_op.create_index(batch_op.f("ix_tasks_queue_id"), ["queue_id"], unique=False)
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_assignee_id_users"),
            "users",
            ["assignee_id"],
            ["id"],
            ondelete="SET NULL",
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_review_event_id_review_events"),
            "review_events",
            ["review_event_id"],
            ["id"],
            ondelete="SET NULL",
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_result_revision_id_track_revisions"),
            "track_revisions",
            ["result_revision_id"],
            ["id"],
            ondelete="SET NULL",
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_excluded_user_id_users"),
            "users",
            ["excluded_user_id"],
            ["id"],
            ondelete="SET NULL",
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_base_revision_id_track_revisions"),
            "track_revisions",
            ["base_revision_id"],
            ["id"],
            ondelete="SET NULL",
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_tasks_queue_id_refine_queues"),
            "refine_queues",
            ["queue_id"],
            ["id"],
            ondelete="CASCADE",
        )

    # SQLite rebuilds the table (dropping its trigger): the trigger is made again, and the
    # new column is frozen too.
    _drop_append_only_trigger()
    with op.batch_alter_table("track_revisions", schema=None) as batch_op:
        batch_op.add_column(sa.Column("idempotency_key", sa.String(length=64), nullable=True))
        batch_op.create_unique_constraint(
            batch_op.f("uq_track_revisions_idempotency_key"), ["idempotency_key"]
        )
    _create_append_only_trigger(_FROZEN + ", idempotency_key")

    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("challenging", sa.Boolean(), nullable=False, server_default=sa.false())
        )


def downgrade() -> None:
    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.drop_column("challenging")

    _drop_append_only_trigger()
    with op.batch_alter_table("track_revisions", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("uq_track_revisions_idempotency_key"), type_="unique")
        batch_op.drop_column("idempotency_key")
    _create_append_only_trigger(_FROZEN)

    with op.batch_alter_table("tasks", schema=None) as batch_op:
        batch_op.drop_constraint(batch_op.f("fk_tasks_queue_id_refine_queues"), type_="foreignkey")
        batch_op.drop_constraint(
            batch_op.f("fk_tasks_base_revision_id_track_revisions"), type_="foreignkey"
        )
        batch_op.drop_constraint(batch_op.f("fk_tasks_excluded_user_id_users"), type_="foreignkey")
        batch_op.drop_constraint(
            batch_op.f("fk_tasks_result_revision_id_track_revisions"), type_="foreignkey"
        )
        batch_op.drop_constraint(
            batch_op.f("fk_tasks_review_event_id_review_events"), type_="foreignkey"
        )
        batch_op.drop_constraint(batch_op.f("fk_tasks_assignee_id_users"), type_="foreignkey")
        batch_op.drop_index(batch_op.f("ix_tasks_queue_id"))
        batch_op.drop_column("review_event_id")
        batch_op.drop_column("excluded_user_id")
        batch_op.drop_column("assignee_id")
        batch_op.drop_column("result_revision_id")
        batch_op.drop_column("base_revision_id")
        batch_op.drop_column("queue_id")

    op.drop_table("refine_views")
    with op.batch_alter_table("review_events", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_review_events_track_id"))

    op.drop_table("review_events")
    op.drop_table("refine_queues")


# As in 0001: revisions are history, their content never changes.
_FROZEN = "track_id, phase, num_frames, points, meta, created_at"


def _create_append_only_trigger(columns: str) -> None:
    if op.get_bind().dialect.name == "sqlite":
        op.execute(
            f"CREATE TRIGGER track_revisions_append_only BEFORE UPDATE OF {columns} "
            "ON track_revisions BEGIN "
            "SELECT RAISE(ABORT, 'track revisions are append-only'); END"
        )
    else:
        op.execute(
            f"CREATE TRIGGER track_revisions_append_only BEFORE UPDATE OF {columns} "
            "ON track_revisions FOR EACH ROW EXECUTE FUNCTION track_revisions_append_only()"
        )


def _drop_append_only_trigger() -> None:
    # The trigger only; on Postgres the function from 0001 stays.
    op.execute(
        "DROP TRIGGER IF EXISTS track_revisions_append_only"
        + ("" if op.get_bind().dialect.name == "sqlite" else " ON track_revisions")
    )
