"""The load benchmark's yardstick when nginx is not installed: a bare static file server
(Starlette's StaticFiles under uvicorn) for ``STATIC_ROOT``."""

from __future__ import annotations

import os

from starlette.staticfiles import StaticFiles

app = StaticFiles(directory=os.environ["STATIC_ROOT"])
