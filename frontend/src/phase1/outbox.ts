/**
 * The outbox: saves not yet acknowledged by the server, persisted per assignment so that they
 * survive a reload, a crash or a lost connection (PRODUCT.md "Never lose work"). Phase 1 keeps
 * the worker's answers in it; the refiner's player its pending track save (OutboxKind).
 *
 * Pure logic over a small storage interface (localStorage in the app, a Map in tests):
 *  - every answer gets a fresh idempotency key, so a resent request never stores twice;
 *  - one entry per frame: a newer answer for a frame replaces the older one locally and goes to
 *    the back of the queue, so the server (whose newest answer per frame counts) ends up with
 *    the worker's last word even when the older one was already on its way;
 *  - entries go out in the order they were made, a batch at a time, by OutboxSender below.
 */

export interface AnswerPayload {
  frame: number;
  visible: boolean;
  x: number | null;
  y: number | null;
  duration_ms?: number | null;
}

/**
 * A pending payload with its idempotency key (8–64 chars, sent with it) and when it was made
 * (ms since the epoch, client clock: newer local entries win).
 */
export type OutboxEntry<P = AnswerPayload> = P & { key: string; at: number };

/**
 * What an outbox holds: phase 1 keeps one answer per frame; the refiner's player keeps one
 * pending save of the whole track. A newer payload in the same slot replaces the older one.
 */
export interface OutboxKind<P> {
  prefix: string;
  slotOf: (payload: P) => string | number;
  /** Whether a stored value (from an older page) is a payload of this kind. */
  isPayload: (value: unknown) => value is P;
  /** The payload as stored (e.g. a hidden answer carries no position). */
  normalise?: (payload: P) => P;
}

/** The part of the Web Storage API the outbox needs. */
export interface KeyValueStorage {
  getItem(key: string): string | null;
  setItem(key: string, value: string): void;
  removeItem(key: string): void;
}

export const OUTBOX_PREFIX = "tracklabel:phase1:outbox:";

export function outboxStorageKey(assignmentId: number | string): string {
  return `${OUTBOX_PREFIX}${String(assignmentId)}`;
}

/** A UUID where the browser offers one, else 128 random bits in hex. */
export function newIdempotencyKey(): string {
  const c = globalThis.crypto as Crypto | undefined;
  if (c && typeof c.randomUUID === "function") return c.randomUUID();
  const bytes = new Uint8Array(16);
  if (c) c.getRandomValues(bytes);
  else for (let i = 0; i < bytes.length; i++) bytes[i] = Math.floor(Math.random() * 256);
  return Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("");
}

function isAnswer(v: unknown): v is AnswerPayload {
  if (typeof v !== "object" || v === null) return false;
  const e = v as Record<string, unknown>;
  return (
    typeof e.frame === "number" &&
    typeof e.visible === "boolean" &&
    (e.x === null || typeof e.x === "number") &&
    (e.y === null || typeof e.y === "number")
  );
}

/** Phase 1: one answer per frame. */
export const ANSWERS: OutboxKind<AnswerPayload> = {
  prefix: OUTBOX_PREFIX,
  slotOf: (a) => a.frame,
  isPayload: isAnswer,
  normalise: (a) => ({
    frame: a.frame,
    visible: a.visible,
    x: a.visible ? a.x : null,
    y: a.visible ? a.y : null,
    duration_ms: a.duration_ms ?? null,
  }),
};

export interface OutboxOptions {
  newKey?: () => string;
  now?: () => number;
}

export class Outbox<P extends object = AnswerPayload> {
  readonly storageKey: string;
  private readonly storage: KeyValueStorage;
  private readonly kind: OutboxKind<P>;
  private readonly newKey: () => string;
  private readonly now: () => number;
  /** Latest unacknowledged payload per slot, in send order. */
  private entries: OutboxEntry<P>[];
  /** Keys of entries handed to a request that has not settled yet. */
  private readonly inFlight = new Set<string>();
  private readonly listeners = new Set<() => void>();

  constructor(
    storage: KeyValueStorage,
    assignmentId: number | string,
    options: OutboxOptions = {},
    kind: OutboxKind<P> = ANSWERS as unknown as OutboxKind<P>,
  ) {
    this.storage = storage;
    this.kind = kind;
    this.storageKey = `${kind.prefix}${String(assignmentId)}`;
    this.newKey = options.newKey ?? newIdempotencyKey;
    this.now = options.now ?? Date.now;
    this.entries = this.load();
  }

  /** Unacknowledged payloads (one per slot), in send order. */
  get pending(): readonly OutboxEntry<P>[] {
    return this.entries;
  }

  get size(): number {
    return this.entries.length;
  }

  get isEmpty(): boolean {
    return this.entries.length === 0;
  }

  get hasInFlight(): boolean {
    return this.inFlight.size > 0;
  }

  /** Called after every change (the status display listens). */
  subscribe(listener: () => void): () => void {
    this.listeners.add(listener);
    return () => {
      this.listeners.delete(listener);
    };
  }

  /** Record a payload with a fresh idempotency key; it replaces any pending one of its slot. */
  enqueue(payload: P): OutboxEntry<P> {
    const stored = this.kind.normalise ? this.kind.normalise(payload) : payload;
    const entry: OutboxEntry<P> = { ...stored, key: this.newKey(), at: this.now() };
    const slot = this.kind.slotOf(entry);
    // An older payload of this slot that is in flight stays in `inFlight` until its request
    // settles; it is no longer ours to resend.
    this.entries = this.entries.filter((e) => this.kind.slotOf(e) !== slot);
    this.entries.push(entry);
    this.changed();
    return entry;
  }

  /** Up to `max` entries that are not in flight, oldest first, now marked in flight. */
  take(max: number): OutboxEntry<P>[] {
    const batch: OutboxEntry<P>[] = [];
    for (const e of this.entries) {
      if (batch.length >= max) break;
      if (this.inFlight.has(e.key)) continue;
      batch.push(e);
      this.inFlight.add(e.key);
    }
    return batch;
  }

  /** The server stored these keys: forget them. */
  ack(keys: Iterable<string>): void {
    const done = new Set(keys);
    for (const k of done) this.inFlight.delete(k);
    const before = this.entries.length;
    this.entries = this.entries.filter((e) => !done.has(e.key));
    if (this.entries.length !== before) this.changed();
    else this.notify();
  }

  /** The request failed: these keys may be sent again (entries replaced meanwhile are gone). */
  release(keys: Iterable<string>): void {
    for (const k of keys) this.inFlight.delete(k);
    this.notify();
  }

  /** The server refused these for good (e.g. the segment is submitted): stop sending them. */
  drop(keys: Iterable<string>): void {
    this.ack(keys);
  }

  /** Forget everything (after a successful submit). */
  clear(): void {
    this.entries = [];
    this.inFlight.clear();
    this.changed();
  }

  private load(): OutboxEntry<P>[] {
    let raw: string | null;
    try {
      raw = this.storage.getItem(this.storageKey);
    } catch {
      return [];
    }
    if (!raw) return [];
    try {
      const parsed: unknown = JSON.parse(raw);
      if (!Array.isArray(parsed)) return [];
      // Keep only the last entry per slot, in case an older build stored more.
      const bySlot = new Map<string | number, OutboxEntry<P>>();
      for (const e of parsed) {
        if (!this.isEntry(e)) continue;
        const slot = this.kind.slotOf(e);
        bySlot.delete(slot);
        bySlot.set(slot, e);
      }
      return [...bySlot.values()];
    } catch {
      return [];
    }
  }

  private isEntry(v: unknown): v is OutboxEntry<P> {
    if (!this.kind.isPayload(v)) return false;
    const e = v as Record<string, unknown>;
    return typeof e.key === "string" && typeof e.at === "number";
  }

  private changed(): void {
    try {
      if (this.entries.length === 0) this.storage.removeItem(this.storageKey);
      else this.storage.setItem(this.storageKey, JSON.stringify(this.entries));
    } catch {
      // Storage full or disabled: the answers still live in memory and are being sent.
    }
    this.notify();
  }

  private notify(): void {
    for (const l of this.listeners) l();
  }
}
