# Tracklabel. The two commands a new user needs: `make run` and `make test`.
# Everything else here is what those two install and run.

SHELL := /bin/bash
.DEFAULT_GOAL := help

PYTHON ?= $(shell for p in python3.13 python3.12 python3.11 python3; do \
	command -v $$p >/dev/null 2>&1 && $$p -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
	2>/dev/null && { command -v $$p; break; }; done)
VENV := .venv
BIN := $(CURDIR)/$(VENV)/bin
HOST ?= 127.0.0.1
PORT ?= 8000

FRONTEND_SOURCES := $(shell find frontend/src frontend/index.html frontend/vite.config.ts \
	frontend/package.json frontend/tsconfig*.json -type f 2>/dev/null)

.PHONY: help run test install lint typecheck test-backend test-sqlite test-postgres \
	test-frontend browser e2e bench compose-check clean

help:
	@echo "make run    install what is missing, migrate, seed the demo and serve on $(HOST):$(PORT)"
	@echo "make test   lint, type checks, backend tests (SQLite + Postgres), frontend, Playwright"
	@echo "make bench  benchmarks (figures are printed; record them in bench/RESULTS.md)"

$(VENV)/.installed: backend/pyproject.toml
	@test -n "$(PYTHON)" || { echo "Tracklabel needs Python >= 3.11 (python3.11 or newer on PATH)"; exit 1; }
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e 'backend[dev]'
	@touch $@

frontend/node_modules/.installed: frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund
	@touch $@

e2e/node_modules/.installed: e2e/package-lock.json
	cd e2e && npm ci --no-audit --no-fund
	@touch $@

frontend/dist/index.html: frontend/node_modules/.installed $(FRONTEND_SOURCES)
	cd frontend && npm run build

install: $(VENV)/.installed frontend/node_modules/.installed e2e/node_modules/.installed \
	frontend/dist/index.html

run: $(VENV)/.installed frontend/node_modules/.installed frontend/dist/index.html
	$(BIN)/tracklabel db upgrade
	@$(BIN)/tracklabel seed-demo | tee var/.seed-report
	@echo
	@echo "  Tracklabel: http://$(HOST):$(PORT)"
	@grep '^admin login' var/.seed-report | sed 's/^/  /'
	@grep '^worker link: /' var/.seed-report | sed 's|^worker link: |  try phase 1 as a crowd worker: http://$(HOST):$(PORT)|'
	@echo
	$(BIN)/tracklabel serve --host $(HOST) --port $(PORT)

lint: $(VENV)/.installed frontend/node_modules/.installed e2e/node_modules/.installed
	$(BIN)/ruff check backend migrations bench e2e/nginx-proxy.py
	$(BIN)/ruff format --check backend migrations bench e2e/nginx-proxy.py
	cd backend && $(BIN)/mypy tracklabel
	@# The frontend's API types must match the backend's OpenAPI (frontend/src/api/contract.ts).
	@mkdir -p var && $(BIN)/tracklabel openapi var/openapi.check.json
	@cd frontend && npx openapi-typescript ../var/openapi.check.json -o ../var/schema.check.d.ts \
		--default-non-nullable false >/dev/null
	@diff -q var/schema.check.d.ts frontend/src/api/schema.d.ts >/dev/null || { echo \
		"frontend/src/api/schema.d.ts is out of date: run 'npm run gen:api' in frontend/"; exit 1; }
	cd frontend && npm run typecheck && npm run lint
	cd e2e && npx tsc --noEmit

# Spread over the cores (pytest-xdist; each worker migrates a database of its own), one test
# file per worker at a time; the slowest tests are listed at the end.
PYTEST_WORKERS ?= auto
PYTEST_PARALLEL := -n $(PYTEST_WORKERS) --dist loadfile --durations=12

test-sqlite: $(VENV)/.installed
	cd backend && TRACKLABEL_TEST_DB=sqlite $(BIN)/pytest $(PYTEST_PARALLEL)

test-postgres: $(VENV)/.installed
	cd backend && TRACKLABEL_TEST_DB=postgres $(BIN)/pytest -m db $(PYTEST_PARALLEL)

test-backend: test-sqlite test-postgres

test-frontend: frontend/node_modules/.installed
	cd frontend && npm test

# The browser the e2e tests run on (CHROMIUM_PATH, a system Chromium, Playwright's own, or
# `npx playwright install chromium`); without one, a line saying what to install, at once.
browser: e2e/node_modules/.installed
	@node e2e/find-chromium.mjs >/dev/null

e2e: install
	cd e2e && browser="$$(node find-chromium.mjs)" && CHROMIUM_PATH="$$browser" npm test

compose-check:
	@if docker compose version >/dev/null 2>&1; then docker compose config -q && echo "docker compose config: ok"; \
	elif command -v docker-compose >/dev/null 2>&1; then docker-compose config -q && echo "docker-compose config: ok"; \
	else echo "docker compose is not installed here: compose file not checked"; fi

test: browser install
	$(MAKE) lint
	$(MAKE) test-backend
	$(MAKE) test-frontend
	$(MAKE) e2e
	$(MAKE) compose-check

bench: install
	$(BIN)/python bench/run.py
	cd e2e && browser="$$(node find-chromium.mjs)" && CHROMIUM_PATH="$$browser" CI=1 npm run bench

clean:
	rm -rf $(VENV) frontend/node_modules frontend/dist e2e/node_modules
