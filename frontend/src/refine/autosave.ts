import type { HeadInfo, RevisionSave, SavedRevision } from "../api/refineApi";
import { ApiError, NetworkError } from "../api/errors";
import { Outbox, type KeyValueStorage, type OutboxKind } from "../phase1/outbox";
import { OutboxSender, type Failure, type SaveStatus, type Timers } from "../phase1/sender";
import type { Draft, DraftStore } from "./draft";
import { NO_PROVENANCE, type ProvenanceLists } from "./provenance";
import type { WirePoint } from "./trackEditor";

/**
 * The refiner's autosave. Every change is written to the draft at once (DraftStore) and queued
 * in the same outbox and sender phase 1 uses, as one pending "save the track" entry: changes
 * made while a save is on its way replace the pending one, so a burst of edits becomes one
 * revision. A save goes out at most `coalesceMs` after the change that made it.
 *
 * Each save names the revision the editor last saw as its parent. The server answers a stale
 * parent with 409 and its current head: the sender stops and `conflict` says who saved what,
 * until the refiner chooses to keep their version on top of the head, or to load the head.
 */

export interface TrackSave {
  slot: "track";
  version: number;
}

export const TRACK_SAVES: OutboxKind<TrackSave> = {
  prefix: "tracklabel:refine:outbox:",
  slotOf: () => "track",
  isPayload: (v): v is TrackSave =>
    typeof v === "object" && v !== null && (v as Record<string, unknown>).slot === "track" && typeof (v as Record<string, unknown>).version === "number",
};

export interface Conflict {
  head: HeadInfo | null;
  message: string;
}

export interface AutosaveOptions {
  draft: Draft;
  store: DraftStore;
  /** Where the outbox lives (localStorage in the app). */
  storage: KeyValueStorage;
  save: (body: RevisionSave) => Promise<SavedRevision>;
  isOnline?: () => boolean;
  timers?: Timers;
  coalesceMs?: number;
  newKey?: () => string;
  now?: () => number;
}

export class RefineAutosave {
  readonly sender: OutboxSender<TrackSave>;
  readonly outbox: Outbox<TrackSave>;
  private d: Draft;
  private readonly store: DraftStore;
  private readonly now: () => number;
  private conflictInfo: Conflict | null = null;
  private readonly listeners = new Set<() => void>();

  constructor(o: AutosaveOptions) {
    this.d = o.draft;
    this.store = o.store;
    this.now = o.now ?? Date.now;
    this.outbox = new Outbox<TrackSave>(o.storage, `${String(o.draft.leaseId)}:${o.draft.editorId}`, { newKey: o.newKey, now: o.now }, TRACK_SAVES);
    this.sender = new OutboxSender<TrackSave>({
      outbox: this.outbox,
      send: async (batch) => {
        const entry = batch[batch.length - 1];
        if (!entry) return { saved: [], leaseActive: true };
        const d = this.d;
        const res = await o.save({
          idempotency_key: entry.key,
          parent_id: d.parentId,
          editor_id: d.editorId,
          points: d.points.map((p) => [p[0], p[1], p[2]]),
          viewed: d.viewed,
          edited_frames: editedFrames(d.base, d.points),
          machine_frames: [...d.provenance.machine_frames],
          confirmed_frames: [...d.provenance.confirmed_frames],
        });
        d.parentId = res.revision_id;
        d.savedVersion = Math.max(d.savedVersion, entry.version);
        this.persist();
        return { saved: batch.map((e) => e.key), leaseActive: true };
      },
      classify: (err) => this.classify(err),
      isOnline: o.isOnline,
      timers: o.timers,
      batchSize: 1,
      coalesceMs: o.coalesceMs ?? 400,
    });
  }

  get draft(): Readonly<Draft> {
    return this.d;
  }

  get conflict(): Conflict | null {
    return this.conflictInfo;
  }

  get status(): SaveStatus {
    return this.sender.status;
  }

  get hasUnsaved(): boolean {
    return this.d.version > this.d.savedVersion;
  }

  /** Status and conflict changes. */
  subscribe(listener: () => void): () => void {
    this.listeners.add(listener);
    const offSender = this.sender.subscribe(() => {
      listener();
    });
    return () => {
      this.listeners.delete(listener);
      offSender();
    };
  }

  start(): void {
    this.sender.start();
  }

  dispose(): void {
    this.sender.dispose();
  }

  /** The track changed: keep it at once, save it soon. */
  changed(points: WirePoint[], viewed: [number, number][], provenance: ProvenanceLists = NO_PROVENANCE): void {
    this.d.points = points;
    this.d.provenance = provenance;
    this.d.viewed = viewed;
    this.d.version += 1;
    this.persist();
    this.sender.enqueue({ slot: "track", version: this.d.version });
  }

  /** More frames were viewed: kept with the draft, sent with the next save or heartbeat. */
  viewedChanged(viewed: [number, number][]): void {
    this.d.viewed = viewed;
    this.persist();
  }

  /** Resolve a conflict by saving this version on top of the head the server named. */
  keepMine(headId: number): void {
    this.d.parentId = headId;
    this.conflictInfo = null;
    if (this.outbox.isEmpty) this.d.version += 1;
    this.persist();
    if (this.outbox.isEmpty) this.outbox.enqueue({ slot: "track", version: this.d.version });
    this.notify();
    this.sender.resume();
  }

  /** Resolve a conflict by taking the server's head (this version's unsaved edits are dropped). */
  takeTheirs(headId: number, points: WirePoint[], provenance: ProvenanceLists = NO_PROVENANCE): void {
    this.outbox.clear();
    this.d.parentId = headId;
    this.d.points = points;
    this.d.provenance = provenance;
    this.d.version += 1;
    this.d.savedVersion = this.d.version;
    this.conflictInfo = null;
    this.persist();
    this.notify();
    this.sender.resume();
  }

  private persist(): void {
    this.d.updatedAt = this.now();
    this.store.save(this.d);
  }

  private classify(err: unknown): Failure {
    if (err instanceof NetworkError) return { kind: "offline" };
    if (err instanceof ApiError) {
      if (err.status === 409 && err.code === "stale_parent") {
        this.conflictInfo = { head: (err.body.head as HeadInfo | null | undefined) ?? null, message: err.detail };
        this.notify();
        return { kind: "stop", message: "Not saved: this track changed elsewhere (see above)." };
      }
      if (err.status === 401) {
        return { kind: "stop", message: "Your session has ended. Log in again; your edits are kept in this browser." };
      }
      if (err.status === 403 || err.status === 404 || err.status === 409) return { kind: "stop", message: err.detail };
      if (err.status === 408 || err.status === 429 || err.status >= 500) return { kind: "retry", message: err.detail };
      return { kind: "drop", message: err.detail };
    }
    return { kind: "retry", message: "Saving failed; retrying." };
  }

  private notify(): void {
    for (const l of this.listeners) l();
  }
}

export function editedFrames(base: readonly WirePoint[], points: readonly WirePoint[]): number[] {
  const out: number[] = [];
  for (let t = 0; t < points.length; t++) {
    const a = base[t];
    const b = points[t];
    if (!a || !b || a[0] !== b[0] || a[1] !== b[1] || a[2] !== b[2]) out.push(t);
  }
  return out;
}
