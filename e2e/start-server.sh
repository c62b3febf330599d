#!/usr/bin/env bash
# Playwright's webServer: a fresh Tracklabel instance with the demo data, on a fixed port.
# Every run gets a new temporary var dir (database + media), removed when the server stops.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/.." && pwd)"
tracklabel="$here/../.venv/bin/tracklabel"
port="${TRACKLABEL_E2E_PORT:-8765}"

if [[ ! -f "$repo/frontend/dist/index.html" ]]; then
  echo "start-server: $repo/frontend/dist is missing; run 'npm run build' in frontend/ first" >&2
  exit 1
fi

var_dir="$(mktemp -d "${TMPDIR:-/tmp}/tracklabel-e2e.XXXXXX")"
cleanup() { rm -rf "$var_dir"; }
trap cleanup EXIT

export TRACKLABEL_ENV=development
export TRACKLABEL_VAR_DIR="$var_dir"
export TRACKLABEL_DATABASE_URL="sqlite:///$var_dir/db.sqlite3"
export TRACKLABEL_MEDIA_DIR="$var_dir/media"
export TRACKLABEL_FRONTEND_DIST="$repo/frontend/dist"
# Every e2e browser is 127.0.0.1: the per-address entry limit (phase1.entries) would count
# them all as one client.
export TRACKLABEL_ENTRIES_PER_ADDRESS=100000

"$tracklabel" db upgrade
# The admin first, with the fixed test password: seed-demo keeps an existing admin.
"$tracklabel" create-admin --username "${E2E_ADMIN_USER:-admin}" --password "${E2E_ADMIN_PASSWORD:-e2e-admin-password}"
# Drop the redrawn progress-bar lines; the per-video summary lines stay.
"$tracklabel" seed-demo 2>&1 | sed '/━/d'

# TRACKLABEL_E2E_PROXY=nginx (the browser benchmarks, where nginx is installed): the
# production topology of docker-compose.yml, nginx on the port serving frames itself in front
# of the app on port + 1000 (nginx-proxy.py).
app_port="$port"
if [[ "${TRACKLABEL_E2E_PROXY:-}" == nginx ]]; then
  app_port=$((port + 1000))
fi

# Not exec: the EXIT trap must run to delete the var dir when Playwright stops the server.
# The server logs a JSON line per request: keep those of failed requests (4xx, 5xx) only.
"$tracklabel" serve --host 127.0.0.1 --port "$app_port" \
  2> >(grep --line-buffered -v '"msg":"http.request".*"status":[23][0-9][0-9]' >&2) &
server=$!
proxy=""
if [[ "$app_port" != "$port" ]]; then
  "$repo/.venv/bin/python" "$here/nginx-proxy.py" "$port" "$app_port" "$var_dir/media" "$var_dir/nginx" &
  proxy=$!
fi
trap 'kill $server $proxy 2>/dev/null || true; wait 2>/dev/null || true; cleanup' EXIT INT TERM
wait -n
