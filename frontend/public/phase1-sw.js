/*
 * Tracklabel phase-1 offline shell (registered by the labelling page with scope /work/).
 *
 * A crowd worker who loses the connection keeps labelling: answers wait in the page's
 * localStorage outbox. This worker makes a reload of /work/... possible while offline by
 * serving the app shell (index.html and its hashed assets) from a cache. The API and the frames
 * are not touched here: frames are immutable and HTTP-cached, and API calls must fail honestly
 * so the page knows it is offline.
 */
const CACHE = "tracklabel-phase1-shell-v1";
const SHELL = "/work/__shell__";

async function cacheShell(response) {
  const cache = await caches.open(CACHE);
  const html = await response.clone().text();
  await cache.put(SHELL, response);
  const assets = [...html.matchAll(/(?:src|href)="(\/(?:assets\/[^"]+|favicon\.svg))"/g)].map((m) => m[1]);
  await Promise.all(
    assets.map(async (url) => {
      if (await cache.match(url)) return;
      try {
        const res = await fetch(url);
        if (res.ok) await cache.put(url, res);
      } catch {
        // offline again: the next navigation fills the gap
      }
    }),
  );
}

self.addEventListener("install", (event) => {
  event.waitUntil(
    (async () => {
      try {
        const res = await fetch("/", { cache: "no-cache" });
        if (res.ok) await cacheShell(res);
      } catch {
        // installed without a shell; the first online navigation stores it
      }
      await self.skipWaiting();
    })(),
  );
});

self.addEventListener("activate", (event) => {
  event.waitUntil(
    (async () => {
      for (const key of await caches.keys()) {
        if (key.startsWith("tracklabel-phase1-shell-") && key !== CACHE) await caches.delete(key);
      }
      await self.clients.claim();
    })(),
  );
});

self.addEventListener("fetch", (event) => {
  const req = event.request;
  if (req.method !== "GET") return;
  const url = new URL(req.url);
  if (url.origin !== self.location.origin) return;

  if (req.mode === "navigate") {
    // Network first (a new release must load), the cached shell when there is no network.
    event.respondWith(
      (async () => {
        try {
          const res = await fetch(req);
          if (res.ok && (res.headers.get("content-type") || "").includes("text/html")) {
            event.waitUntil(cacheShell(res.clone()));
          }
          return res;
        } catch (err) {
          const shell = await caches.match(SHELL);
          if (shell) return shell;
          throw err;
        }
      })(),
    );
    return;
  }

  if (url.pathname.startsWith("/assets/") || url.pathname === "/favicon.svg") {
    // Hashed file names never change content: cache first.
    event.respondWith(
      (async () => {
        const cached = await caches.match(req);
        if (cached) return cached;
        const res = await fetch(req);
        if (res.ok) {
          const copy = res.clone();
          event.waitUntil(caches.open(CACHE).then((c) => c.put(req, copy)));
        }
        return res;
      })(),
    );
  }
});
