"""Running Tracklabel in production: readiness checks and backups."""
