import type { FrameLoader } from "../canvas/FrameCache";

/**
 * Frames of the worker's segment in Cache Storage, so that labelling goes on without a network,
 * even after a reload. Frames are immutable (keyed by the ingest index; a re-ingest is a new
 * video), so a cached copy is always right and is used first. Without Cache Storage (an
 * insecure context) this falls back to plain fetches.
 */

const CACHE = "tracklabel-phase1-frames-v1";
/** Frames kept at most (oldest dropped first): a few segments' worth. */
const MAX_ENTRIES = 1500;

function openCache(): Promise<Cache | null> {
  if (typeof caches === "undefined") return Promise.resolve(null);
  return caches.open(CACHE).catch(() => null);
}

async function frameResponse(url: string, signal?: AbortSignal): Promise<Response> {
  const cache = await openCache();
  const hit = cache ? await cache.match(url).catch(() => undefined) : undefined;
  if (hit) return hit;
  const res = await fetch(url, { signal, credentials: "same-origin" });
  if (!res.ok) throw new Error(`Frame ${url}: HTTP ${String(res.status)}`);
  if (cache) await cache.put(url, res.clone()).catch(() => undefined);
  return res;
}

/** Cache first, then network (storing what arrives); decoded to an ImageBitmap. */
export function cachedFrameLoader(urlFor: (t: number) => string): FrameLoader<ImageBitmap> {
  return async (t, signal) => {
    const res = await frameResponse(urlFor(t), signal);
    return createImageBitmap(await res.blob());
  };
}

/**
 * Download the frames a worker will need (in the order given) into the cache, two at a time, in
 * the background; stops quietly when aborted or offline.
 */
export async function warmFrames(urls: readonly string[], signal: AbortSignal): Promise<number> {
  const cache = await openCache();
  if (!cache) return 0;
  let stored = 0;
  let next = 0;
  const worker = async () => {
    while (!signal.aborted && next < urls.length) {
      const url = urls[next++];
      if (url === undefined) return;
      try {
        if (await cache.match(url)) continue;
        const res = await fetch(url, { signal, credentials: "same-origin" });
        if (!res.ok) continue;
        await cache.put(url, res);
        stored += 1;
      } catch {
        return; // offline or aborted: what is cached stays
      }
    }
  };
  await Promise.all([worker(), worker()]);
  await prune(cache);
  return stored;
}

async function prune(cache: Cache): Promise<void> {
  try {
    const keys = await cache.keys();
    for (const req of keys.slice(0, Math.max(0, keys.length - MAX_ENTRIES))) await cache.delete(req);
  } catch {
    // pruning is best effort
  }
}
