# Production: `TRACKLABEL_SECRET_KEY=$(openssl rand -hex 32) POSTGRES_PASSWORD=... docker compose up -d`
# The app refuses to start without a private TRACKLABEL_SECRET_KEY of 32+ characters.
services:
  db:
    image: postgres:16
    restart: unless-stopped
    environment:
      POSTGRES_USER: tracklabel
      POSTGRES_DB: tracklabel
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-tracklabel}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U tracklabel -d tracklabel"]
      interval: 5s
      timeout: 5s
      retries: 20

  app:
    build: .
    restart: unless-stopped
    depends_on:
      db:
        condition: service_healthy
    environment:
      TRACKLABEL_ENV: production
      TRACKLABEL_DATABASE_URL: postgresql+psycopg://tracklabel:${POSTGRES_PASSWORD:-tracklabel}@db:5432/tracklabel
      TRACKLABEL_SECRET_KEY: ${TRACKLABEL_SECRET_KEY:-}
      TRACKLABEL_COOKIE_SECURE: ${TRACKLABEL_COOKIE_SECURE:-false}
      TRACKLABEL_MAX_UPLOAD_BYTES: ${TRACKLABEL_MAX_UPLOAD_BYTES:-2147483648}
    volumes:
      - media:/data
    ports:
      - "${TRACKLABEL_PORT:-8000}:8000"

volumes:
  pgdata:
  media:
