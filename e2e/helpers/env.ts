/** Credentials start-server.sh gives the test admin (same defaults, same env overrides). */
export const ADMIN_USER = process.env.E2E_ADMIN_USER ?? "admin";
export const ADMIN_PASSWORD = process.env.E2E_ADMIN_PASSWORD ?? "e2e-admin-password";

/** The demo dataset that `tracklabel seed-demo` ingests. */
export const DEMO_DATASET = "demo";
