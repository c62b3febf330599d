"""ASGI entry point for uvicorn (`tracklabel serve`, Docker)."""

from tracklabel.api.app import create_app

app = create_app()
