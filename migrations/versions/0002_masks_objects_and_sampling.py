"""masks objects and sampling

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-13

Object masks (per-frame statistics, moving flag) and algorithmic query sampling runs.
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0002"
down_revision: str | None = "0001"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "sampling_runs",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("video_id", sa.Integer(), nullable=False),
        sa.Column("method", sa.String(length=16), nullable=False),
        sa.Column("params", sa.JSON(), nullable=False),
        sa.Column("report", sa.JSON(), nullable=False),
        sa.Column("author_id", sa.Integer(), nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["author_id"],
            ["users.id"],
            name=op.f("fk_sampling_runs_author_id_users"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["video_id"],
            ["videos.id"],
            name=op.f("fk_sampling_runs_video_id_videos"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_sampling_runs")),
    )
    with op.batch_alter_table("sampling_runs", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_sampling_runs_video_id"), ["video_id"], unique=False)

    op.create_table(
        "object_frame_stats",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("object_id", sa.Integer(), nullable=False),
        sa.Column("frame", sa.Integer(), nullable=False),
        sa.Column("area", sa.Integer(), nullable=False),
        sa.Column("x0", sa.Integer(), nullable=False),
        sa.Column("y0", sa.Integer(), nullable=False),
        sa.Column("x1", sa.Integer(), nullable=False),
        sa.Column("y1", sa.Integer(), nullable=False),
        sa.Column("cx", sa.Float(), nullable=False),
        sa.Column("cy", sa.Float(), nullable=False),
        sa.ForeignKeyConstraint(
            ["object_id"],
            ["video_objects.id"],
            name=op.f("fk_object_frame_stats_object_id_video_objects"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("id", name=op.f("pk_object_frame_stats")),
        sa.UniqueConstraint(
            "object_id", "frame", name=op.f("uq_object_frame_stats_object_id_frame")
        ),
    )
    with op.batch_alter_table("object_frame_stats", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_object_frame_stats_object_id"), ["object_id"], unique=False
        )

    with op.batch_alter_table("queries", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("origin", sa.String(length=16), nullable=False, server_default="manual")
        )
        batch_op.add_column(sa.Column("sampling_run_id", sa.Integer(), nullable=True))
        batch_op.add_column(
            sa.Column(
                "updated_at",
                sa.DateTime(timezone=True),
                nullable=False,
                server_default=sa.func.current_timestamp(),
            )
        )
        batch_op.create_index(
            batch_op.f("ix_queries_sampling_run_id"), ["sampling_run_id"], unique=False
        )
        batch_op.create_foreign_key(
            batch_op.f("fk_queries_sampling_run_id_sampling_runs"),
            "sampling_runs",
            ["sampling_run_id"],
            ["id"],
            ondelete="SET NULL",
        )

    with op.batch_alter_table("video_objects", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("is_moving", sa.Boolean(), nullable=False, server_default=sa.false())
        )
        batch_op.add_column(
            sa.Column("max_centroid_shift", sa.Float(), nullable=False, server_default="0")
        )
        batch_op.add_column(sa.Column("first_frame", sa.Integer(), nullable=True))
        batch_op.add_column(sa.Column("last_frame", sa.Integer(), nullable=True))
        batch_op.add_column(
            sa.Column("frames_present", sa.Integer(), nullable=False, server_default="0")
        )

    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.add_column(
            sa.Column("masks_imported_at", sa.DateTime(timezone=True), nullable=True)
        )


def downgrade() -> None:
    with op.batch_alter_table("videos", schema=None) as batch_op:
        batch_op.drop_column("masks_imported_at")

    with op.batch_alter_table("video_objects", schema=None) as batch_op:
        batch_op.drop_column("frames_present")
        batch_op.drop_column("last_frame")
        batch_op.drop_column("first_frame")
        batch_op.drop_column("max_centroid_shift")
        batch_op.drop_column("is_moving")

    with op.batch_alter_table("queries", schema=None) as batch_op:
        batch_op.drop_constraint(
            batch_op.f("fk_queries_sampling_run_id_sampling_runs"), type_="foreignkey"
        )
        batch_op.drop_index(batch_op.f("ix_queries_sampling_run_id"))
        batch_op.drop_column("updated_at")
        batch_op.drop_column("sampling_run_id")
        batch_op.drop_column("origin")

    with op.batch_alter_table("object_frame_stats", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_object_frame_stats_object_id"))

    op.drop_table("object_frame_stats")
    with op.batch_alter_table("sampling_runs", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_sampling_runs_video_id"))

    op.drop_table("sampling_runs")
