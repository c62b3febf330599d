import type { FrameLoader } from "./FrameCache";
import { imageBitmapLoader } from "./FrameCache";

/**
 * A FrameLoader that fetches and decodes in Web Workers (frameDecoder.worker.ts), so that the
 * main thread only draws: a 1080p JPEG takes ~10 ms to decode, which would otherwise land
 * between key presses. `fitted` also scales a frame in the worker to the size a view draws it
 * at (a plain ~1:1 draw then, where drawing the full frame downscaled costs the page ≈ 4–5 ms
 * of filtering per frame at 720p and 1080p). Loads go to the least busy worker; an aborted load is cancelled in its
 * worker (its fetch stops, or it is never decoded; a decode already running ends, and its
 * frame goes to `onLate`). Where workers are not
 * available (tests, old browsers) it falls back to decoding with createImageBitmap here.
 */

interface WorkerAnswer {
  id: number;
  bitmap?: ImageBitmap;
  error?: string;
  aborted?: boolean;
}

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

export type FittedLoader = (t: number, size: { width: number; height: number }, signal: AbortSignal) => Promise<ImageBitmap>;

export class DecoderPool {
  readonly load: FrameLoader<ImageBitmap>;
  /**
   * Frame t scaled to `size` (canvas px) in a worker; null where there are no workers (the
   * fallback decodes on the page, where scaling would cost what it saves).
   */
  readonly fitted: FittedLoader | null;
  private readonly workers: Worker[] = [];
  private readonly busy: number[] = [];
  private readonly pending = new Map<number, Pending>();
  /** Loads aborted before their answer came: id → frame index (a decode may still end). */
  private readonly abandoned = new Map<number, number>();
  /**
   * A frame whose load was aborted while the worker decoded it (its decode cannot be stopped):
   * the owner may keep it (FrameCache.offer) and must then close it. Unset: it is closed.
   */
  onLate: ((t: number, bitmap: ImageBitmap) => void) | null = null;
  private nextId = 1;

  constructor(urlFor: (t: number) => string, size = 2, makeWorker: (() => Worker) | null = defaultWorker) {
    if (makeWorker === null || typeof Worker === "undefined") {
      this.load = imageBitmapLoader(urlFor);
      this.fitted = null;
      return;
    }
    for (let i = 0; i < size; i++) {
      const w = makeWorker();
      const index = i;
      w.addEventListener("message", (e: MessageEvent<WorkerAnswer>) => {
        this.settle(index, e.data);
      });
      this.workers.push(w);
      this.busy.push(0);
    }
    this.load = (t, signal) => this.request({ url: urlFor(t) }, signal, t);
    this.fitted = (t, size, signal) => this.request({ url: urlFor(t), fit: size }, signal, null);
  }

  get size(): number {
    return this.workers.length;
  }

  dispose(): void {
    for (const w of this.workers) w.terminate();
    for (const p of this.pending.values()) p.reject(abortError());
    this.pending.clear();
    this.abandoned.clear();
    this.onLate = null;
  }

  private request(job: { url: string; fit?: { width: number; height: number } }, signal: AbortSignal, frame: number | null): Promise<ImageBitmap> {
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
          if (frame !== null) this.abandoned.set(id, frame);
          this.busy[worker] = (this.busy[worker] ?? 1) - 1;
          this.workers[worker]?.postMessage({ id, cancel: true });
          p.reject(abortError());
        },
        { once: true },
      );
      this.workers[worker]?.postMessage({ id, ...job });
    });
  }

  private settle(worker: number, msg: WorkerAnswer): void {
    const p = this.pending.get(msg.id);
    if (!p) {
      // Cancelled meanwhile: a frame that was decoding goes to onLate, anything else is dropped.
      const frame = this.abandoned.get(msg.id);
      this.abandoned.delete(msg.id);
      if (msg.bitmap && frame !== undefined && this.onLate) this.onLate(frame, msg.bitmap);
      else msg.bitmap?.close();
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
