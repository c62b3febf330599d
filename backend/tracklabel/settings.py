"""One settings class for the whole application (env prefix ``TRACKLABEL_``)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from tracklabel.media.images import DEFAULT_MAX_FRAME_PIXELS, DEFAULT_MAX_FRAMES

# Settings are read by every command: nothing imported here may load SQLAlchemy (the CLI's
# ingest starts decoding before it imports the database layer; tests/test_cli_imports.py).
if TYPE_CHECKING:
    from tracklabel.auth.throttle import LoginPolicy
    from tracklabel.phase1.entries import EntryLimits

# Known publicly (it is in the source), so it is only acceptable while developing.
DEFAULT_SECRET = "tracklabel-development-secret-change-me"
REPO_ROOT = Path(__file__).resolve().parents[2]


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="TRACKLABEL_", env_file=None, extra="ignore")

    env: Literal["development", "test", "production"] = "development"
    var_dir: Path = REPO_ROOT / "var"
    database_url: str = ""
    media_dir: Path | None = None
    secret_key: str = DEFAULT_SECRET
    max_upload_bytes: int = Field(default=2 * 1024**3, gt=0)
    # Every other request body (JSON): api.limits.
    max_json_bytes: int = Field(default=1024 * 1024, gt=0)
    jpeg_quality: int = Field(default=92, ge=10, le=100)
    # Frames Tracklabel encodes itself (decoded from a video, PNG frames, imported arrays):
    # "jpeg" at jpeg_quality, or "png" to keep their pixels exactly. JPEG frames (a folder or
    # zip of DAVIS-style JPEGs) are stored byte for byte either way.
    frame_format: Literal["jpeg", "png"] = "jpeg"
    # Decompression bombs: an image or video declaring more pixels per frame, or a video with
    # more frames, is refused before it is decoded.
    max_frame_pixels: int = Field(default=DEFAULT_MAX_FRAME_PIXELS, gt=0)
    max_frames: int = Field(default=DEFAULT_MAX_FRAMES, gt=0)
    session_days: int = Field(default=14, gt=0)
    # The sign-in throttle (auth.throttle): this many failed sign-ins per username, or per client
    # address, within the window, and sign-ins there are refused (429) until the window moves on.
    login_failures_per_account: int = Field(default=5, ge=1)
    login_failures_per_address: int = Field(default=50, ge=1)
    login_window_seconds: int = Field(default=900, ge=1)
    # New entries into one campaign from one client address within the window (phase1.entries):
    # made-up worker ids cannot take a campaign's free work. Raise it for a lab behind one NAT.
    entries_per_address: int = Field(default=20, ge=1)
    entry_window_seconds: int = Field(default=3600, ge=1)
    # Unsubmitted phase-1 segments one worker may hold at once, over all campaigns (one per
    # campaign in any case: asking again resumes it).
    max_active_leases: int = Field(default=2, ge=1)
    frontend_dist: Path = REPO_ROOT / "frontend" / "dist"
    # Unset: Secure cookies in production (served over HTTPS), plain HTTP cookies otherwise.
    cookie_secure: bool | None = None
    # Who may show the crowd workers' pages in a frame (MTurk shows an external HIT in one);
    # every other page may not be framed at all. Space-separated CSP sources.
    crowd_frame_ancestors: str = "https://worker.mturk.com https://workersandbox.mturk.com"
    # A candidate refiner's screening passes at this share of visible gold points within 2 px
    # (gold.screening; TAP-Vid's pipeline reached 80 %). Each screening may set its own.
    screening_threshold: float = Field(default=0.8, gt=0, le=1)
    # The server's log lines: one JSON object each (for log shippers), or plain text.
    log_format: Literal["json", "text"] = "json"
    # Threads for blocking request work. FastAPI also needs one to serialise a sync route's
    # response before the request's transaction commits: a SQLite writer waiting for a thread
    # while every thread waits for its lock would deadlock, so there must be more threads
    # than requests in flight.
    threads: int = Field(default=64, ge=8, le=2048)
    # Postgres connections per app process: up to pool size + overflow. With N processes
    # on one server, N times that must stay below its max_connections.
    db_pool_size: int = Field(default=20, ge=1, le=1000)
    db_max_overflow: int = Field(default=20, ge=0, le=1000)
    # SQLite only: FULL syncs every commit to disk (an acknowledged save survives a power
    # loss); NORMAL only at WAL checkpoints (survives a killed process, not a power loss).
    # README "Operations", tracklabel.db.
    sqlite_synchronous: Literal["FULL", "NORMAL"] = "FULL"

    @model_validator(mode="after")
    def _fill_defaults(self) -> Settings:
        if not self.database_url:
            self.database_url = f"sqlite:///{self.var_dir / 'tracklabel.sqlite3'}"
        if self.media_dir is None:
            self.media_dir = self.var_dir / "media"
        if self.env != "development" and self.secret_key == DEFAULT_SECRET:
            raise ValueError(
                "TRACKLABEL_SECRET_KEY must be set to a private value outside development"
            )
        if self.env == "production" and len(self.secret_key) < 32:
            raise ValueError("TRACKLABEL_SECRET_KEY must be at least 32 characters in production")
        return self

    @property
    def media_root(self) -> Path:
        assert self.media_dir is not None
        return self.media_dir

    @property
    def secure_cookies(self) -> bool:
        return self.env == "production" if self.cookie_secure is None else self.cookie_secure

    @property
    def login_policy(self) -> LoginPolicy:
        from tracklabel.auth.throttle import LoginPolicy

        return LoginPolicy(
            self.login_failures_per_account,
            self.login_failures_per_address,
            self.login_window_seconds,
        )

    @property
    def entry_limits(self) -> EntryLimits:
        from tracklabel.phase1.entries import EntryLimits

        return EntryLimits(self.entries_per_address, self.entry_window_seconds)

    @property
    def is_sqlite(self) -> bool:
        return self.database_url.startswith("sqlite")


@lru_cache
def get_settings() -> Settings:
    return Settings()
