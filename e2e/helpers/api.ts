import { expect, type APIRequestContext } from "@playwright/test";

/**
 * Test data through the API (STYLE rule 16), with the admin session of the storage state.
 * Unsafe methods need the CSRF token, which /api/auth/me hands out.
 */
export async function adminApi(request: APIRequestContext) {
  const me = await request.get("/api/auth/me");
  expect(me.status(), "the admin storage state should hold a live session").toBe(200);
  const { csrf_token: csrf } = (await me.json()) as { csrf_token: string };
  const headers = { "X-CSRF-Token": csrf };

  return {
    async createDataset(name: string): Promise<{ id: number; name: string }> {
      const res = await request.post("/api/datasets", { data: { name }, headers });
      expect(res.status(), await res.text()).toBe(201);
      return (await res.json()) as { id: number; name: string };
    },
    async createWorker(displayName: string): Promise<{ id: number; display_name: string; link: string }> {
      const res = await request.post("/api/workers", { data: { display_name: displayName }, headers });
      expect(res.status(), await res.text()).toBe(201);
      return (await res.json()) as { id: number; display_name: string; link: string };
    },
    async videosOf(datasetName: string): Promise<{ id: number; name: string; num_frames: number }[]> {
      const datasets = (await (await request.get("/api/datasets")).json()) as { id: number; name: string }[];
      const ds = datasets.find((d) => d.name === datasetName);
      if (!ds) throw new Error(`no dataset ${datasetName}`);
      return (await (await request.get(`/api/datasets/${ds.id}/videos`)).json()) as {
        id: number;
        name: string;
        num_frames: number;
      }[];
    },
  };
}

/** A name no other test (or earlier run against a reused server) has taken. */
export function uniqueName(prefix: string): string {
  return `${prefix}-${Date.now().toString(36)}-${Math.random().toString(36).slice(2, 6)}`;
}
