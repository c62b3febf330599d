import { DecodeQueue } from "./decodeQueue";

/**
 * Fetches frames and decodes them into ImageBitmaps off the main thread (the refiner's player
 * keeps one or two of these busy), at most two decodes at a time, the earliest asked first. Messages:
 * {id, url, fit} to load, {id, cancel: true} to abort (a load still fetching or waiting is
 * dropped; one decoding ends and is answered); answers {id, bitmap} (transferred) or
 * {id, error, aborted}; with `fit`, the bitmap is the frame scaled to that size.
 */

interface LoadMessage {
  id: number;
  url: string;
  /** Answer the frame scaled to this size (decoderPool.ts: fitted). */
  fit?: { width: number; height: number } | null;
}

interface CancelMessage {
  id: number;
  cancel: true;
}

/** The frame, or with `fit` only its copy at that size (the full frame is not sent). */
async function decode(job: { blob: Blob; fit: LoadMessage["fit"] }): Promise<ImageBitmap> {
  const full = await createImageBitmap(job.blob);
  const fit = job.fit;
  if (!fit) return full;
  try {
    return await createImageBitmap(full, { resizeWidth: fit.width, resizeHeight: fit.height, resizeQuality: "medium" });
  } finally {
    full.close();
  }
}

const running = new Map<number, AbortController>();
// At most two decodes at a time per worker (decodeQueue.ts says why); fetches overlap.
const decodes = new DecodeQueue(decode, 2);

self.addEventListener("message", (event: MessageEvent<LoadMessage | CancelMessage>) => {
  const msg = event.data;
  if ("cancel" in msg) {
    running.get(msg.id)?.abort();
    running.delete(msg.id);
    return;
  }
  void load(msg);
});

function fail(id: number, err: unknown, aborted: boolean): void {
  self.postMessage({ id, error: err instanceof Error ? err.message : String(err), aborted });
}

async function load(msg: LoadMessage): Promise<void> {
  const controller = new AbortController();
  running.set(msg.id, controller);
  let blob: Blob;
  try {
    const res = await fetch(msg.url, { signal: controller.signal, credentials: "same-origin" });
    if (!res.ok) throw new Error(`HTTP ${String(res.status)}`);
    blob = await res.blob();
  } catch (err) {
    running.delete(msg.id);
    fail(msg.id, err, controller.signal.aborted);
    return;
  }
  // A scaled copy is an upgrade of a frame the page has: every frame asked for goes first.
  decodes.add(msg.fit ? msg.id + 2 ** 40 : msg.id, {
    input: { blob, fit: msg.fit ?? null },
    cancelled: () => controller.signal.aborted,
    done: (result) => {
      running.delete(msg.id);
      if ("output" in result) {
        // Sent even when the load was cancelled while it decoded: the page may still keep it
        // (decoderPool.ts: onLate), and a decode thrown away is a held key's frame lost.
        const bitmap = result.output;
        self.postMessage({ id: msg.id, bitmap }, { transfer: [bitmap] });
      } else if ("error" in result) {
        fail(msg.id, result.error, controller.signal.aborted);
      } else {
        fail(msg.id, "aborted", true);
      }
    },
  });
}
