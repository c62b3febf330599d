"""gold videos and their ground truth

Revision ID: 0005
Revises: 0004
Create Date: 2026-12-20

Kubric gold (issue 11): which videos have exact ground truth, per campaign copies of them, and
the ground-truth points of their tracks (a table of their own, never a track revision).
"""

from collections.abc import Sequence

import sqlalchemy as sa
from alembic import op

revision: str = "0005"
down_revision: str | None = "0004"
branch_labels: str | Sequence[str] | None = None
depends_on: str | Sequence[str] | None = None


def upgrade() -> None:
    op.create_table(
        "gold_videos",
        sa.Column("video_id", sa.Integer(), nullable=False),
        sa.Column("source_format", sa.String(length=16), nullable=False),
        sa.Column("source_name", sa.String(length=255), nullable=False),
        sa.Column("source_video_id", sa.Integer(), nullable=True),
        sa.Column("campaign_id", sa.Integer(), nullable=True),
        sa.Column("meta", sa.JSON(), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.ForeignKeyConstraint(
            ["campaign_id"],
            ["campaigns.id"],
            name=op.f("fk_gold_videos_campaign_id_campaigns"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["source_video_id"],
            ["videos.id"],
            name=op.f("fk_gold_videos_source_video_id_videos"),
            ondelete="SET NULL",
        ),
        sa.ForeignKeyConstraint(
            ["video_id"],
            ["videos.id"],
            name=op.f("fk_gold_videos_video_id_videos"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("video_id", name=op.f("pk_gold_videos")),
    )
    with op.batch_alter_table("gold_videos", schema=None) as batch_op:
        batch_op.create_index(
            batch_op.f("ix_gold_videos_campaign_id"), ["campaign_id"], unique=False
        )
        batch_op.create_index(
            batch_op.f("ix_gold_videos_source_video_id"), ["source_video_id"], unique=False
        )
    op.create_table(
        "gold_tracks",
        sa.Column("track_id", sa.Integer(), nullable=False),
        sa.Column("video_id", sa.Integer(), nullable=False),
        sa.Column("source_row", sa.Integer(), nullable=False),
        sa.Column("num_frames", sa.Integer(), nullable=False),
        sa.Column("points", sa.LargeBinary(), nullable=False),
        sa.ForeignKeyConstraint(
            ["track_id"],
            ["tracks.id"],
            name=op.f("fk_gold_tracks_track_id_tracks"),
            ondelete="CASCADE",
        ),
        sa.ForeignKeyConstraint(
            ["video_id"],
            ["videos.id"],
            name=op.f("fk_gold_tracks_video_id_videos"),
            ondelete="CASCADE",
        ),
        sa.PrimaryKeyConstraint("track_id", name=op.f("pk_gold_tracks")),
    )
    with op.batch_alter_table("gold_tracks", schema=None) as batch_op:
        batch_op.create_index(batch_op.f("ix_gold_tracks_video_id"), ["video_id"], unique=False)


def downgrade() -> None:
    with op.batch_alter_table("gold_tracks", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_gold_tracks_video_id"))
    op.drop_table("gold_tracks")
    with op.batch_alter_table("gold_videos", schema=None) as batch_op:
        batch_op.drop_index(batch_op.f("ix_gold_videos_source_video_id"))
        batch_op.drop_index(batch_op.f("ix_gold_videos_campaign_id"))
    op.drop_table("gold_videos")
