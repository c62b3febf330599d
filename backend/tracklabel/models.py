"""Every mapped class, imported in one place so Alembic and the app see the full schema."""

from tracklabel.auth.models import AuthSession, Role, User
from tracklabel.db import Base
from tracklabel.gold.models import GoldTrack, GoldVideo, Screening
from tracklabel.media.models import Dataset, ObjectFrameStat, Video, VideoObject
from tracklabel.refine.models import RefineQueue, RefineView, ReviewEvent
from tracklabel.tasks.models import Campaign, CampaignVideo, Lease, Phase1Answer, Task
from tracklabel.tracks.models import Query, SamplingRun, Track, TrackRevision

__all__ = [
    "AuthSession",
    "Base",
    "Campaign",
    "CampaignVideo",
    "Dataset",
    "GoldTrack",
    "GoldVideo",
    "Lease",
    "ObjectFrameStat",
    "Phase1Answer",
    "Query",
    "RefineQueue",
    "RefineView",
    "ReviewEvent",
    "Role",
    "SamplingRun",
    "Screening",
    "Task",
    "Track",
    "TrackRevision",
    "User",
    "Video",
    "VideoObject",
]
