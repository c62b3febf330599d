from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from tracklabel.settings import DEFAULT_SECRET, Settings


def test_defaults_put_database_and_media_under_var(tmp_path: Path) -> None:
    s = Settings(var_dir=tmp_path)
    assert s.database_url == f"sqlite:///{tmp_path / 'tracklabel.sqlite3'}"
    assert s.media_root == tmp_path / "media"


def test_default_secret_is_refused_outside_development(tmp_path: Path) -> None:
    assert Settings(env="development", var_dir=tmp_path).secret_key == DEFAULT_SECRET
    for env in ("test", "production"):
        with pytest.raises(ValidationError, match="TRACKLABEL_SECRET_KEY"):
            Settings(env=env, var_dir=tmp_path)  # type: ignore[arg-type]
    with pytest.raises(ValidationError, match="at least 32"):
        Settings(env="production", var_dir=tmp_path, secret_key="short")
    ok = Settings(env="production", var_dir=tmp_path, secret_key="x" * 40)
    assert ok.secret_key != DEFAULT_SECRET


def test_environment_variables_use_the_prefix(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TRACKLABEL_MAX_UPLOAD_BYTES", "1234")
    monkeypatch.setenv("TRACKLABEL_DATABASE_URL", "sqlite:////tmp/x.sqlite3")
    s = Settings()
    assert s.max_upload_bytes == 1234
    assert s.database_url == "sqlite:////tmp/x.sqlite3"
