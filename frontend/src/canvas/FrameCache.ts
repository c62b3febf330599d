/**
 * Decoded frames around the cursor, keyed by the ingest frame index (never by a media time).
 *
 * - Frames within `radius` of the cursor are kept and prefetched, nearest first, alternating
 *   forward and backward (forward first: stepping forward is the common case).
 * - Up to `spare` frames outside the window stay cached in LRU order, so jumping back and forth
 *   between two places stays instant. Evicted bitmaps are closed to release their memory.
 * - Loads outside the window are aborted when the cursor moves, so a fast scrub never queues
 *   up stale downloads; at most `maxConcurrent` loads run at once.
 */

export type FrameLoader<B> = (index: number, signal: AbortSignal) => Promise<B>;

export interface FrameCacheOptions<B> {
  numFrames: number;
  load: FrameLoader<B>;
  /** Frames kept and prefetched on each side of the cursor. */
  radius?: number;
  /**
   * Motion-aware mode (the refiner's player): `window` frames in all around the cursor, most of
   * them ahead in the direction of motion (see setMotion); overrides `radius`.
   */
  window?: number;
  /** Extra frames outside the window kept in LRU order. */
  spare?: number;
  maxConcurrent?: number;
  /** Called when a bitmap is evicted; defaults to bitmap.close() when it exists. */
  release?: (bitmap: B) => void;
  /** Called once a frame is in the cache (a load ended, or offer() kept it). */
  stored?: (index: number) => void;
}

interface InFlight<B> {
  controller: AbortController;
  promise: Promise<B>;
}

export const DEFAULT_PREFETCH_RADIUS = 8;

export function isAbortError(err: unknown): boolean {
  return (
    (err instanceof DOMException && err.name === "AbortError") ||
    (err instanceof Error && err.name === "AbortError")
  );
}

function abortError(): Error {
  const err = new Error("Frame load aborted");
  err.name = "AbortError";
  return err;
}

function defaultRelease(bitmap: unknown): void {
  if (typeof bitmap === "object" && bitmap !== null && "close" in bitmap) {
    const close = bitmap.close;
    if (typeof close === "function") (close as () => void).call(bitmap);
  }
}

export interface Motion {
  /** +1 forward, -1 backward. */
  direction: 1 | -1;
  /** Frames per step (1, or 5 for Shift+D / Shift+A). */
  step: number;
  playing: boolean;
  /**
   * The cursor moves by key repeats (a held key): a frame it passed while loading is no longer
   * waited for — its load is aborted when the cursor moves on (a decode already running still
   * ends: FrameCache.offer) and frames behind are not prefetched — so a decoder slower than
   * the repeats skips frames instead of falling further and further behind.
   */
  held?: boolean;
}

/** Frames kept ahead of and behind the cursor out of a window of `window` frames. */
export function windowSplit(window: number, motion: Motion): { ahead: number; behind: number } {
  const share = motion.playing ? 0.85 : 0.65;
  const ahead = Math.max(1, Math.ceil(window * share));
  return { ahead, behind: Math.max(1, window - ahead) };
}

/**
 * Indices to prefetch for a cursor moving in `motion`: the cursor, then alternately the next
 * step stops ahead (cursor + 5, + 10… when stepping by 5), the next frames ahead and the
 * frames behind, each as far as the window reaches.
 */
export function motionOrder(cursor: number, motion: Motion, ahead: number, behind: number, numFrames: number): number[] {
  const order: number[] = [];
  const seen = new Set<number>();
  const add = (i: number) => {
    if (i >= 0 && i < numFrames && !seen.has(i)) {
      seen.add(i);
      order.push(i);
    }
  };
  const d = motion.direction;
  const step = Math.max(1, Math.trunc(motion.step));
  add(cursor);
  for (let k = 1; k <= Math.max(ahead, behind); k++) {
    if (step > 1 && k * step <= ahead) add(cursor + d * k * step);
    if (k <= ahead) add(cursor + d * k);
    if (k <= behind) add(cursor - d * k);
  }
  return order;
}

/** Indices to prefetch around `cursor`, nearest first, forward before backward. */
export function prefetchOrder(cursor: number, radius: number, numFrames: number): number[] {
  const order: number[] = [];
  if (cursor >= 0 && cursor < numFrames) order.push(cursor);
  for (let d = 1; d <= radius; d++) {
    if (cursor + d < numFrames) order.push(cursor + d);
    if (cursor - d >= 0) order.push(cursor - d);
  }
  return order;
}

export class FrameCache<B = ImageBitmap> {
  readonly numFrames: number;
  readonly radius: number;
  readonly spare: number;
  private readonly maxConcurrent: number;
  private readonly loader: FrameLoader<B>;
  private readonly release: (bitmap: B) => void;
  private readonly stored: ((index: number) => void) | null;

  /** Map iteration order is the LRU order (oldest first). */
  private readonly frames = new Map<number, B>();
  private readonly inFlight = new Map<number, InFlight<B>>();
  /** Frames whose last load failed: prefetching skips them, an explicit fetch retries. */
  private readonly failed = new Set<number>();
  private cursor = 0;
  private pinned: number | null = null;
  /** The cold cursor frame loading alone (setCursor), until it lands or the cursor moves. */
  private alone: number | null = null;
  private disposed = false;
  private readonly window: number | null;
  private motion: Motion = { direction: 1, step: 1, playing: false };
  private ahead: number;
  private behind: number;

  constructor(options: FrameCacheOptions<B>) {
    this.numFrames = options.numFrames;
    this.loader = options.load;
    this.radius = Math.max(0, options.radius ?? DEFAULT_PREFETCH_RADIUS);
    this.spare = Math.max(0, options.spare ?? this.radius);
    this.maxConcurrent = Math.max(1, options.maxConcurrent ?? 4);
    this.release = options.release ?? defaultRelease;
    this.stored = options.stored ?? null;
    this.window = options.window !== undefined ? Math.max(2, Math.trunc(options.window)) : null;
    const split = this.window !== null ? windowSplit(this.window, this.motion) : { ahead: this.radius, behind: this.radius };
    this.ahead = split.ahead;
    this.behind = split.behind;
  }

  /**
   * Say how the cursor is moving (motion-aware mode): the window leans that way and prefetching
   * follows the step. Takes effect at the next setCursor().
   */
  setMotion(motion: Motion): void {
    this.motion = { ...motion, step: Math.max(1, Math.trunc(motion.step)) };
    if (this.window !== null) {
      const split = windowSplit(this.window, this.motion);
      this.ahead = split.ahead;
      this.behind = split.behind;
    }
  }

  /** Decoded frames the cache may hold at most (window, pinned frame and spares). */
  get capacity(): number {
    return this.ahead + this.behind + 1 + this.spare + 1;
  }

  /** The decoded frame if it is cached (marks it recently used). */
  get(index: number): B | undefined {
    const bitmap = this.frames.get(index);
    if (bitmap !== undefined) {
      this.frames.delete(index);
      this.frames.set(index, bitmap);
    }
    return bitmap;
  }

  has(index: number): boolean {
    return this.frames.has(index);
  }

  /** The decoded frame if it is cached, without marking it used. */
  peek(index: number): B | undefined {
    return this.frames.get(index);
  }

  isLoading(index: number): boolean {
    return this.inFlight.has(index);
  }

  get cachedIndices(): number[] {
    return [...this.frames.keys()].sort((a, b) => a - b);
  }

  get loadingIndices(): number[] {
    return [...this.inFlight.keys()].sort((a, b) => a - b);
  }

  /**
   * Move the cursor: abort loads that fell out of the window, evict, and start prefetching.
   * Returns the frame at the cursor, loading it first if needed.
   */
  setCursor(index: number): Promise<B> {
    this.assertAlive();
    this.cursor = Math.min(Math.max(Math.trunc(index), 0), Math.max(0, this.numFrames - 1));
    for (const [i, job] of this.inFlight) {
      if (!this.inWindow(i) || this.passed(i)) {
        job.controller.abort();
        this.inFlight.delete(i);
      }
    }
    // The player (motion-aware mode): a frame nothing had asked for yet (a jump) is loaded
    // alone, its fetch and decode sharing no core or connection with prefetches, which start
    // at the next setCursor once it has landed (start).
    // Asked for again while it loads (a click's pointerup after its pointerdown): still alone.
    const cold =
      this.window !== null &&
      !this.frames.has(this.cursor) &&
      (!this.inFlight.has(this.cursor) || this.alone === this.cursor);
    this.alone = cold ? this.cursor : null;
    const wanted = this.fetch(this.cursor);
    if (!cold) this.pump();
    this.evict();
    return wanted;
  }

  /** Load one frame (shared with a load already running for it); retries a failed frame. */
  fetch(index: number): Promise<B> {
    this.assertAlive();
    const cached = this.get(index);
    if (cached !== undefined) return Promise.resolve(cached);
    const running = this.inFlight.get(index);
    if (running) return running.promise;
    this.failed.delete(index);
    return this.start(index);
  }

  /**
   * A frame decoded for a load that was aborted (its decode was already running): kept when it
   * is in the window and not cached yet; released otherwise. True when kept.
   */
  offer(index: number, bitmap: B): boolean {
    if (this.disposed || !this.inWindow(index) || this.frames.has(index) || this.inFlight.has(index)) {
      this.release(bitmap);
      return false;
    }
    this.frames.set(index, bitmap);
    this.evict();
    this.stored?.(index);
    return true;
  }

  /**
   * Keep frame `index` even outside the window (the frame on screen must stay drawable while
   * the cursor waits for a far-away frame); null unpins.
   */
  pin(index: number | null): void {
    this.pinned = index;
    this.evict();
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    for (const job of this.inFlight.values()) job.controller.abort();
    this.inFlight.clear();
    for (const bitmap of this.frames.values()) this.release(bitmap);
    this.frames.clear();
  }

  /** Behind the cursor while a key is held (Motion.held): not waited for. */
  private passed(index: number): boolean {
    return this.window !== null && this.motion.held === true && !this.motion.playing && (index - this.cursor) * this.motion.direction < 0;
  }

  private inWindow(index: number): boolean {
    const d = (index - this.cursor) * this.motion.direction;
    return d <= this.ahead && -d <= this.behind;
  }

  private start(index: number): Promise<B> {
    const controller = new AbortController();
    const promise = this.loader(index, controller.signal).then(
      (bitmap) => {
        const current = this.inFlight.get(index);
        if (current?.controller === controller) this.inFlight.delete(index);
        if (controller.signal.aborted || this.disposed) {
          this.release(bitmap);
          throw abortError();
        }
        this.frames.set(index, bitmap);
        this.evict();
        // A jump's frame landed: the prefetches wait for the next setCursor (the player's, once
        // the frame is painted), so that no decode shares the cores with its first paint.
        if (this.alone === index) this.alone = null;
        else this.pump();
        this.stored?.(index);
        return bitmap;
      },
      (err: unknown) => {
        const current = this.inFlight.get(index);
        if (current?.controller === controller) this.inFlight.delete(index);
        if (controller.signal.aborted) throw abortError();
        if (this.alone === index) this.alone = null;
        // Remembered so that pump() does not hammer a frame that keeps failing.
        this.failed.add(index);
        if (!this.disposed) this.pump();
        throw err;
      },
    );
    // Prefetches nobody awaits must not surface as unhandled rejections.
    promise.catch(() => undefined);
    this.inFlight.set(index, { controller, promise });
    return promise;
  }

  /** Start prefetches, nearest first, while there is a free slot. */
  private pump(): void {
    if (this.disposed) return;
    if (this.alone !== null && this.inFlight.has(this.alone)) return; // a jump lands first
    const order =
      this.window !== null
        ? motionOrder(this.cursor, this.motion, this.ahead, this.behind, this.numFrames)
        : prefetchOrder(this.cursor, this.radius, this.numFrames);
    for (const i of order) {
      if (this.inFlight.size >= this.maxConcurrent) return;
      if (this.passed(i)) continue;
      if (!this.frames.has(i) && !this.inFlight.has(i) && !this.failed.has(i)) void this.start(i);
    }
  }

  private evict(): void {
    const outside: number[] = [];
    for (const i of this.frames.keys()) {
      if (!this.inWindow(i) && i !== this.pinned) outside.push(i);
    }
    // `outside` is in LRU order (oldest first); keep the `spare` most recent.
    for (const i of outside.slice(0, Math.max(0, outside.length - this.spare))) {
      const bitmap = this.frames.get(i);
      this.frames.delete(i);
      if (bitmap !== undefined) this.release(bitmap);
    }
  }

  private assertAlive(): void {
    if (this.disposed) throw new Error("FrameCache used after dispose()");
  }
}

/** fetch → blob → createImageBitmap, for frames served as images. */
export function imageBitmapLoader(urlFor: (index: number) => string): FrameLoader<ImageBitmap> {
  return async (index, signal) => {
    const response = await fetch(urlFor(index), { signal, credentials: "same-origin" });
    if (!response.ok) throw new Error(`Frame ${index}: HTTP ${response.status}`);
    const blob = await response.blob();
    // Decoding cannot be cancelled; FrameCache closes the bitmap if it arrives stale.
    return createImageBitmap(blob);
  };
}
