# Production: `TRACKLABEL_SECRET_KEY=$(openssl rand -hex 32) POSTGRES_PASSWORD=... docker compose up -d`
# The app refuses to start without a private TRACKLABEL_SECRET_KEY of 32+ characters.
# N app replicas (TRACKLABEL_REPLICAS, default 2; or `docker compose up -d --scale app=N`) share
# the database and the media volume behind one port: the proxy's (deploy/nginx.conf).
services:
  db:
    image: postgres:16
    restart: unless-stopped
    # Each app process keeps up to TRACKLABEL_DB_POOL_SIZE + TRACKLABEL_DB_MAX_OVERFLOW
    # connections: replicas x TRACKLABEL_WORKERS x that must stay below max_connections.
    command: ["postgres", "-c", "max_connections=${POSTGRES_MAX_CONNECTIONS:-200}"]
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
    deploy:
      replicas: ${TRACKLABEL_REPLICAS:-2}
    # Every replica runs `tracklabel db upgrade` as it starts (the Dockerfile's command):
    # upgrades take turns on an advisory lock, so replicas may start together.
    environment:
      TRACKLABEL_ENV: production
      TRACKLABEL_DATABASE_URL: postgresql+psycopg://tracklabel:${POSTGRES_PASSWORD:-tracklabel}@db:5432/tracklabel
      TRACKLABEL_SECRET_KEY: ${TRACKLABEL_SECRET_KEY:-}
      # Secure cookies (HTTPS) unless set to false, e.g. for a trial over plain HTTP.
      TRACKLABEL_COOKIE_SECURE: ${TRACKLABEL_COOKIE_SECURE:-true}
      TRACKLABEL_MAX_UPLOAD_BYTES: ${TRACKLABEL_MAX_UPLOAD_BYTES:-2147483648}
      TRACKLABEL_WORKERS: ${TRACKLABEL_WORKERS:-2}
      TRACKLABEL_DB_POOL_SIZE: ${TRACKLABEL_DB_POOL_SIZE:-10}
      TRACKLABEL_DB_MAX_OVERFLOW: ${TRACKLABEL_DB_MAX_OVERFLOW:-10}
      # Only the proxy reaches the replicas (they publish no port): trust its
      # X-Forwarded-For / X-Forwarded-Proto.
      FORWARDED_ALLOW_IPS: "*"
    volumes:
      - media:/data
    expose:
      - "8000"
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/readyz').status != 200)"]
      interval: 10s
      timeout: 5s
      retries: 30
      start_period: 30s

  proxy:
    image: nginx:1.27-alpine
    restart: unless-stopped
    depends_on:
      app:
        condition: service_healthy
    volumes:
      - ./deploy/nginx.conf:/etc/nginx/nginx.conf:ro
      # nginx serves the frames itself, once the app said who may see them
      - media:/data:ro
    ports:
      - "${TRACKLABEL_PORT:-8000}:8080"

volumes:
  pgdata:
  media:
