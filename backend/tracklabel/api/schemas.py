"""Request and response bodies of the HTTP API."""

from __future__ import annotations

import datetime as dt
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from tracklabel.api.params import LinkToken
from tracklabel.auth.models import Role


class ErrorOut(BaseModel):
    error: str
    detail: str


class UserOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    username: str | None
    display_name: str
    role: Role


class SessionOut(BaseModel):
    user: UserOut
    csrf_token: str


class LoginIn(BaseModel):
    username: str = Field(min_length=1, max_length=64)
    password: str = Field(min_length=1, max_length=1024)


class WorkerLinkIn(BaseModel):
    token: LinkToken


class WorkerIn(BaseModel):
    display_name: str = Field(min_length=1, max_length=128)


class WorkerOut(BaseModel):
    id: int
    display_name: str
    link: str


class DatasetIn(BaseModel):
    name: str = Field(min_length=1, max_length=128)


class RenameIn(BaseModel):
    name: str = Field(min_length=1, max_length=128)


class DatasetOut(BaseModel):
    id: int
    name: str
    created_at: dt.datetime
    video_count: int


class VideoOut(BaseModel):
    model_config = ConfigDict(from_attributes=True)
    id: int
    dataset_id: int
    name: str
    width: int
    height: int
    fps: float
    num_frames: int
    sha256: str
    source_kind: Literal["file", "frames"]
    created_at: dt.datetime


class IngestOut(BaseModel):
    video: VideoOut
    warnings: list[str]
