/**
 * Fetches frames and decodes them into ImageBitmaps off the main thread (the refiner's player
 * keeps two of these busy). Messages: {id, url} to load, {id, cancel: true} to abort; answers
 * {id, bitmap} (transferred) or {id, error, aborted}.
 */

interface LoadMessage {
  id: number;
  url: string;
}
interface CancelMessage {
  id: number;
  cancel: true;
}

const running = new Map<number, AbortController>();

self.addEventListener("message", (event: MessageEvent<LoadMessage | CancelMessage>) => {
  const msg = event.data;
  if ("cancel" in msg) {
    running.get(msg.id)?.abort();
    running.delete(msg.id);
    return;
  }
  void load(msg);
});

async function load(msg: LoadMessage): Promise<void> {
  const controller = new AbortController();
  running.set(msg.id, controller);
  try {
    const res = await fetch(msg.url, { signal: controller.signal, credentials: "same-origin" });
    if (!res.ok) throw new Error(`HTTP ${String(res.status)}`);
    const bitmap = await createImageBitmap(await res.blob());
    if (controller.signal.aborted) {
      bitmap.close();
      self.postMessage({ id: msg.id, error: "aborted", aborted: true });
      return;
    }
    self.postMessage({ id: msg.id, bitmap }, { transfer: [bitmap] });
  } catch (err) {
    self.postMessage({ id: msg.id, error: err instanceof Error ? err.message : String(err), aborted: controller.signal.aborted });
  } finally {
    running.delete(msg.id);
  }
}
