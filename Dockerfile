# Production image: the built frontend served by the FastAPI app, with Postgres from compose.
FROM node:20-bookworm-slim AS frontend
WORKDIR /src/frontend
COPY frontend/package.json frontend/package-lock.json ./
RUN npm ci --no-audit --no-fund
COPY frontend/ ./
RUN npm run build

FROM python:3.11-slim-bookworm
ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1 \
    TRACKLABEL_ENV=production \
    TRACKLABEL_VAR_DIR=/data \
    TRACKLABEL_MIGRATIONS_DIR=/app/migrations \
    TRACKLABEL_FRONTEND_DIST=/app/frontend/dist
WORKDIR /app
COPY backend/ backend/
COPY migrations/ migrations/
COPY alembic.ini ./
RUN pip install --no-cache-dir ./backend && useradd --system --home /data tracklabel \
    && mkdir -p /data && chown tracklabel /data
COPY --from=frontend /src/frontend/dist frontend/dist
USER tracklabel
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s CMD python -c "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/readyz').status != 200)"
CMD ["sh", "-c", "tracklabel db upgrade && tracklabel serve --host 0.0.0.0 --port 8000 --workers ${TRACKLABEL_WORKERS:-2}"]
