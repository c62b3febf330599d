import react from "@vitejs/plugin-react";
import { defineConfig } from "vitest/config";

// The backend serves the built app at / (SPA fallback) and the API under /api on the same origin,
// so the dev server only has to proxy those paths to a locally running `tracklabel serve`.
const backend = process.env.TRACKLABEL_BACKEND_URL ?? "http://127.0.0.1:8000";

export default defineConfig({
  plugins: [react()],
  server: {
    port: 5173,
    proxy: {
      "/api": { target: backend, changeOrigin: false },
      "/healthz": { target: backend, changeOrigin: false },
    },
  },
  build: {
    outDir: "dist",
    sourcemap: true,
  },
  test: {
    environment: "node",
    include: ["src/**/*.test.{ts,tsx}"],
    restoreMocks: true,
    testTimeout: 10_000,
  },
});
