import type { AnswerPayload, Outbox, OutboxEntry } from "./outbox";

/**
 * Sends the outbox to the server: at once after each answer, one request at a time (so the
 * server sees answers in the order they were made), retrying with backoff, again whenever the
 * browser says it is back online, and on a slow periodic tick as a safety net.
 */

export type SaveStatus =
  | { state: "saved"; pending: 0 }
  | { state: "saving"; pending: number }
  | { state: "offline"; pending: number }
  | { state: "error"; pending: number; message: string };

/** What to do after a failed request. */
export type Failure =
  | { kind: "offline" } // no answer from the server at all: keep, retry later
  | { kind: "retry"; message?: string } // 5xx, 429…: keep, retry later
  | { kind: "drop"; message: string } // the server refuses these answers for good
  | { kind: "stop"; message: string }; // nothing more can be sent (session gone, segment closed)

export interface SendResult {
  /** Idempotency keys the server holds now (stored by this request or an earlier one). */
  saved: string[];
  leaseActive: boolean;
}

export interface Timers {
  setTimeout(fn: () => void, ms: number): unknown;
  clearTimeout(handle: unknown): void;
  setInterval(fn: () => void, ms: number): unknown;
  clearInterval(handle: unknown): void;
}

export interface SenderOptions<P extends object = AnswerPayload> {
  outbox: Outbox<P>;
  send: (batch: OutboxEntry<P>[]) => Promise<SendResult>;
  classify: (error: unknown) => Failure;
  onStatus?: (status: SaveStatus) => void;
  onLeaseInactive?: () => void;
  isOnline?: () => boolean;
  timers?: Timers;
  /** Answers per request (the server takes 1–500). */
  batchSize?: number;
  /** Safety-net flush interval. */
  periodMs?: number;
  backoffMs?: (attempt: number) => number;
  /**
   * Send an enqueued payload at most this long after it was made instead of at once, so that
   * payloads made meanwhile replace it (the refiner's autosave; 0: send at once, phase 1).
   */
  coalesceMs?: number;
}

export const defaultBackoff = (attempt: number): number => Math.min(15_000, 500 * 2 ** attempt);

const realTimers: Timers = {
  setTimeout: (fn, ms) => globalThis.setTimeout(fn, ms),
  clearTimeout: (h) => {
    globalThis.clearTimeout(h as ReturnType<typeof setTimeout>);
  },
  setInterval: (fn, ms) => globalThis.setInterval(fn, ms),
  clearInterval: (h) => {
    globalThis.clearInterval(h as ReturnType<typeof setInterval>);
  },
};

export class OutboxSender<P extends object = AnswerPayload> {
  private readonly o: Required<Omit<SenderOptions<P>, "onStatus" | "onLeaseInactive">> & Pick<SenderOptions<P>, "onStatus">;
  private coalesceTimer: unknown = null;
  private leaseInactive: (() => void) | undefined;
  private running: Promise<void> | null = null;
  private again = false;
  private attempt = 0;
  private offline = false;
  private error: string | null = null;
  private stopped = false;
  private retryTimer: unknown = null;
  private periodic: unknown = null;
  private unsubscribe: (() => void) | null = null;
  private disposed = false;
  private last: SaveStatus | null = null;
  private readonly listeners = new Set<(s: SaveStatus) => void>();

  constructor(options: SenderOptions<P>) {
    this.o = {
      ...options,
      batchSize: options.batchSize ?? 100,
      periodMs: options.periodMs ?? 5_000,
      backoffMs: options.backoffMs ?? defaultBackoff,
      coalesceMs: options.coalesceMs ?? 0,
      isOnline: options.isOnline ?? (() => true),
      timers: options.timers ?? realTimers,
    };
    this.leaseInactive = options.onLeaseInactive;
  }

  /** Start (again after dispose()): the periodic tick, and send what a previous page left. */
  start(): void {
    this.disposed = false;
    this.unsubscribe ??= this.o.outbox.subscribe(() => {
      this.emit();
    });
    if (this.periodic === null) {
      this.periodic = this.o.timers.setInterval(() => {
        if (!this.o.outbox.isEmpty && !this.running && this.retryTimer === null) void this.flush(true);
      }, this.o.periodMs);
    }
    this.emit();
    void this.flush();
  }

  get status(): SaveStatus {
    const pending = this.o.outbox.size;
    if (this.error !== null && (pending > 0 || this.stopped)) return { state: "error", pending, message: this.error };
    if (pending === 0 && !this.o.outbox.hasInFlight) return { state: "saved", pending: 0 };
    if (this.offline) return { state: "offline", pending };
    return { state: "saving", pending };
  }

  get isStopped(): boolean {
    return this.stopped;
  }

  /** The browser is back online: forget the backoff and send now. */
  online(): void {
    this.offline = false;
    this.attempt = 0;
    this.clearRetry();
    this.emit();
    void this.flush();
  }

  /** Send again after a stop (e.g. once the refiner resolved a conflict). */
  resume(): void {
    this.stopped = false;
    this.error = null;
    this.attempt = 0;
    this.clearRetry();
    this.emit();
    void this.flush();
  }

  /** The browser went offline: say so at once (sending would fail anyway). */
  wentOffline(): void {
    if (!this.o.outbox.isEmpty) this.offline = true;
    this.emit();
  }

  /** Record a payload and send it at once (or within `coalesceMs`). */
  enqueue(payload: P): OutboxEntry<P> {
    const entry = this.o.outbox.enqueue(payload);
    if (this.o.coalesceMs <= 0) {
      void this.flush();
    } else if (this.coalesceTimer === null) {
      this.coalesceTimer = this.o.timers.setTimeout(() => {
        this.coalesceTimer = null;
        void this.flush();
      }, this.o.coalesceMs);
    }
    return entry;
  }

  /**
   * Send everything pending; resolves when the outbox is empty or a request failed (a retry is
   * then scheduled). A flush asked for while one runs makes that one go round again.
   */
  flush(force = false): Promise<void> {
    if (this.stopped || this.disposed) return Promise.resolve();
    if (this.running) {
      this.again = true;
      return this.running;
    }
    this.clearRetry();
    this.running = (async () => {
      do {
        this.again = false;
      } while ((await this.loop(force)) && this.askedAgain());
    })().finally(() => {
      this.running = null;
      this.emit();
    });
    return this.running;
  }

  /** Who hears that the server calls the lease no longer active. */
  setOnLeaseInactive(listener: (() => void) | undefined): void {
    this.leaseInactive = listener;
  }

  /** Status changes (also reported to `onStatus`). */
  subscribe(listener: (s: SaveStatus) => void): () => void {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  }

  /** Stop timers and listening; what is pending stays in the outbox for the next page. */
  dispose(): void {
    this.disposed = true;
    this.clearRetry();
    if (this.coalesceTimer !== null) this.o.timers.clearTimeout(this.coalesceTimer);
    this.coalesceTimer = null;
    if (this.periodic !== null) this.o.timers.clearInterval(this.periodic);
    this.periodic = null;
    this.unsubscribe?.();
    this.unsubscribe = null;
  }

  /**
   * One pass over the outbox; false when a request failed. `navigator.onLine === false` skips
   * the attempt unless `force` (retries and the periodic tick try anyway: onLine can be wrong).
   */
  private async loop(force: boolean): Promise<boolean> {
    for (;;) {
      if (this.stopped || this.disposed) return false;
      if (this.o.outbox.isEmpty) {
        this.offline = false;
        return true;
      }
      if (!force && !this.o.isOnline()) {
        this.offline = true;
        this.scheduleRetry();
        return false;
      }
      const batch = this.o.outbox.take(this.o.batchSize);
      if (batch.length === 0) return true; // everything left is in flight
      this.emit();
      const keys = batch.map((e) => e.key);
      let result: SendResult;
      try {
        result = await this.o.send(batch);
      } catch (err) {
        const failure = this.o.classify(err);
        if (failure.kind === "drop") {
          this.o.outbox.drop(keys);
          this.error = failure.message;
          continue;
        }
        this.o.outbox.release(keys);
        if (failure.kind === "stop") {
          this.stopped = true;
          this.error = failure.message;
          return false;
        }
        this.offline = failure.kind === "offline";
        this.error = failure.kind === "retry" ? (failure.message ?? null) : null;
        this.scheduleRetry();
        return false;
      }
      const saved = new Set(result.saved);
      this.o.outbox.ack(keys.filter((k) => saved.has(k)));
      this.o.outbox.release(keys.filter((k) => !saved.has(k)));
      this.attempt = 0;
      this.offline = false;
      this.error = null;
      if (!result.leaseActive) this.leaseInactive?.();
      if (keys.some((k) => !saved.has(k))) {
        // The server did not confirm some answers: try them again later, not in a tight loop.
        this.scheduleRetry();
        return false;
      }
    }
  }

  /** A flush was asked for while the last pass ran (read through a call: it changes under await). */
  private askedAgain(): boolean {
    return this.again && !this.stopped;
  }

  private scheduleRetry(): void {
    if (this.stopped || this.disposed || this.retryTimer !== null) return;
    const delay = this.o.backoffMs(this.attempt);
    this.attempt += 1;
    this.retryTimer = this.o.timers.setTimeout(() => {
      this.retryTimer = null;
      void this.flush(true);
    }, delay);
  }

  private clearRetry(): void {
    if (this.retryTimer !== null) this.o.timers.clearTimeout(this.retryTimer);
    this.retryTimer = null;
  }

  private emit(): void {
    const s = this.status;
    const prev = this.last;
    if (prev?.state === s.state && prev.pending === s.pending && ("message" in prev ? prev.message : "") === ("message" in s ? s.message : "")) return;
    this.last = s;
    this.o.onStatus?.(s);
    for (const l of this.listeners) l(s);
  }
}

/** The status line: "Saved", "Saving…", "Offline — 3 pending". */
export function statusText(s: SaveStatus): string {
  switch (s.state) {
    case "saved":
      return "Saved";
    case "saving":
      return "Saving…";
    case "offline":
      return `Offline — ${s.pending} pending`;
    case "error":
      return s.pending > 0 ? `Not saved — ${s.pending} pending: ${s.message}` : s.message;
  }
}
