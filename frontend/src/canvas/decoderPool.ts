import type { FrameLoader } from "./FrameCache";
import { imageBitmapLoader } from "./FrameCache";

/**
 * A FrameLoader that fetches and decodes in Web Workers (frameDecoder.worker.ts), so that the
 * main thread only draws: a 1080p JPEG takes ~10 ms to decode, which would otherwise land
 * between key presses. Loads go to the least busy worker; an aborted load is cancelled in its
 * worker (its fetch stops; a bitmap already decoded is closed there). Where workers are not
 * available (tests, old browsers) it falls back to decoding with createImageBitmap here.
 */

interface Pending {
  resolve: (bitmap: ImageBitmap) => void;
  reject: (err: Error) => void;
  worker: number;
}

function abortError(): Error {
  const err = new Error("Frame load aborted");
  err.name = "AbortError";
  return err;
}

export class DecoderPool {
  readonly load: FrameLoader<ImageBitmap>;
  private readonly workers: Worker[] = [];
  private readonly busy: number[] = [];
  private readonly pending = new Map<number, Pending>();
  private nextId = 1;

  constructor(urlFor: (t: number) => string, size = 2, makeWorker: (() => Worker) | null = defaultWorker) {
    if (makeWorker === null || typeof Worker === "undefined") {
      this.load = imageBitmapLoader(urlFor);
      return;
    }
    for (let i = 0; i < size; i++) {
      const w = makeWorker();
      const index = i;
      w.addEventListener("message", (e: MessageEvent<{ id: number; bitmap?: ImageBitmap; error?: string; aborted?: boolean }>) => {
        this.settle(index, e.data);
      });
      this.workers.push(w);
      this.busy.push(0);
    }
    this.load = (t, signal) => this.request(urlFor(t), signal);
  }

  get size(): number {
    return this.workers.length;
  }

  dispose(): void {
    for (const w of this.workers) w.terminate();
    for (const p of this.pending.values()) p.reject(abortError());
    this.pending.clear();
  }

  private request(url: string, signal: AbortSignal): Promise<ImageBitmap> {
    if (signal.aborted) return Promise.reject(abortError());
    const id = this.nextId++;
    let worker = 0;
    for (let i = 1; i < this.busy.length; i++) if ((this.busy[i] ?? 0) < (this.busy[worker] ?? 0)) worker = i;
    return new Promise<ImageBitmap>((resolve, reject) => {
      this.pending.set(id, { resolve, reject, worker });
      this.busy[worker] = (this.busy[worker] ?? 0) + 1;
      signal.addEventListener(
        "abort",
        () => {
          const p = this.pending.get(id);
          if (!p) return;
          this.pending.delete(id);
          this.busy[worker] = (this.busy[worker] ?? 1) - 1;
          this.workers[worker]?.postMessage({ id, cancel: true });
          p.reject(abortError());
        },
        { once: true },
      );
      this.workers[worker]?.postMessage({ id, url });
    });
  }

  private settle(worker: number, msg: { id: number; bitmap?: ImageBitmap; error?: string; aborted?: boolean }): void {
    const p = this.pending.get(msg.id);
    if (!p) {
      msg.bitmap?.close(); // cancelled meanwhile
      return;
    }
    this.pending.delete(msg.id);
    this.busy[worker] = Math.max(0, (this.busy[worker] ?? 1) - 1);
    if (msg.bitmap) p.resolve(msg.bitmap);
    else p.reject(msg.aborted ? abortError() : new Error(msg.error ?? "frame load failed"));
  }
}

function defaultWorker(): Worker {
  return new Worker(new URL("./frameDecoder.worker.ts", import.meta.url), { type: "module" });
}
