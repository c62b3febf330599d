import type { KeyValueStorage } from "../phase1/outbox";
import { NO_PROVENANCE, frameList, type ProvenanceLists } from "./provenance";
import type { WirePoint } from "./trackEditor";

/**
 * The refiner's draft, kept in the browser at every change so that nothing is lost to a reload,
 * a crash or a network outage: the points as they are now, where this pass started, which
 * revision the next save goes on top of, the frames viewed and each frame's provenance (assist
 * proposals, confirmed or not, and frames assist left unfilled). One draft per lease and editor
 * (a browser tab: its id lives in sessionStorage, which survives a reload of that tab).
 *
 * Points are stored as base64 of float32 (x, y, visible) triples: a 1,000-frame track is 16 kB
 * and is written on every key press.
 */

export interface Draft {
  leaseId: number;
  editorId: string;
  /** The revision the next save names as its parent. */
  parentId: number;
  /** Where this pass started (the head when the track was opened). */
  base: WirePoint[];
  points: WirePoint[];
  /** Provenance of `points` (provenance.ts); every frame not listed is human. */
  provenance: ProvenanceLists;
  viewed: [number, number][];
  /** Grows with every local change; `savedVersion` is the newest one the server holds. */
  version: number;
  savedVersion: number;
  updatedAt: number;
}

export const DRAFT_PREFIX = "tracklabel:refine:draft:";
const EDITOR_PREFIX = "tracklabel:refine:editor:";

export function draftKey(leaseId: number, editorId: string): string {
  return `${DRAFT_PREFIX}${String(leaseId)}:${editorId}`;
}

export function encodePoints(points: readonly WirePoint[]): string {
  const f = new Float32Array(points.length * 3);
  points.forEach((p, t) => {
    f[3 * t] = p[0];
    f[3 * t + 1] = p[1];
    f[3 * t + 2] = p[2] ? 1 : 0;
  });
  const bytes = new Uint8Array(f.buffer);
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

export function decodePoints(text: string): WirePoint[] {
  const s = atob(text);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
  const f = new Float32Array(bytes.buffer, 0, Math.floor(bytes.length / 4));
  const out: WirePoint[] = [];
  for (let t = 0; t + 2 < f.length; t += 3) out.push([f[t] ?? 0, f[t + 1] ?? 0, (f[t + 2] ?? 0) > 0.5]);
  return out;
}

interface Stored extends Omit<Draft, "base" | "points" | "provenance"> {
  base: string;
  points: string;
  /** Absent in drafts written before assist. */
  provenance?: ProvenanceLists;
}

function readProvenance(v: unknown): ProvenanceLists {
  if (typeof v !== "object" || v === null) return { ...NO_PROVENANCE };
  const p = v as Record<string, unknown>;
  return { machine_frames: frameList(p.machine_frames), confirmed_frames: frameList(p.confirmed_frames), not_filled: frameList(p.not_filled) };
}

function isStored(v: unknown): v is Stored {
  if (typeof v !== "object" || v === null) return false;
  const d = v as Record<string, unknown>;
  return (
    typeof d.leaseId === "number" &&
    typeof d.editorId === "string" &&
    typeof d.parentId === "number" &&
    typeof d.base === "string" &&
    typeof d.points === "string" &&
    Array.isArray(d.viewed) &&
    typeof d.version === "number" &&
    typeof d.savedVersion === "number"
  );
}

export class DraftStore {
  private readonly storage: KeyValueStorage & { key?: (i: number) => string | null; length?: number };

  constructor(storage: KeyValueStorage & { key?: (i: number) => string | null; length?: number }) {
    this.storage = storage;
  }

  load(leaseId: number, editorId: string): Draft | null {
    let raw: string | null;
    try {
      raw = this.storage.getItem(draftKey(leaseId, editorId));
    } catch {
      return null;
    }
    if (!raw) return null;
    try {
      const parsed: unknown = JSON.parse(raw);
      if (!isStored(parsed)) return null;
      return { ...parsed, base: decodePoints(parsed.base), points: decodePoints(parsed.points), provenance: readProvenance(parsed.provenance) };
    } catch {
      return null;
    }
  }

  save(draft: Draft): boolean {
    const stored: Stored = { ...draft, base: encodePoints(draft.base), points: encodePoints(draft.points) };
    try {
      this.storage.setItem(draftKey(draft.leaseId, draft.editorId), JSON.stringify(stored));
      return true;
    } catch {
      return false; // storage full or off: the edits still live in memory and go to the server
    }
  }

  remove(leaseId: number, editorId: string): void {
    try {
      this.storage.removeItem(draftKey(leaseId, editorId));
    } catch {
      // nothing to do
    }
  }

  /** Editor ids of other drafts of this lease with changes the server does not have (a closed tab's). */
  orphans(leaseId: number, except: string): string[] {
    const out: string[] = [];
    const n = this.storage.length ?? 0;
    const prefix = `${DRAFT_PREFIX}${String(leaseId)}:`;
    for (let i = 0; i < n; i++) {
      const k = this.storage.key?.(i);
      if (!k?.startsWith(prefix)) continue;
      const editor = k.slice(prefix.length);
      if (editor === except) continue;
      const d = this.load(leaseId, editor);
      if (d && d.version > d.savedVersion) out.push(editor);
    }
    return out;
  }
}

/** This tab's editor id for a lease (kept across reloads of the tab, new in a new tab). */
export function editorIdFor(leaseId: number, session: KeyValueStorage, make: () => string): string {
  const k = `${EDITOR_PREFIX}${String(leaseId)}`;
  try {
    const known = session.getItem(k);
    if (known) return known;
    const id = make();
    session.setItem(k, id);
    return id;
  } catch {
    return make();
  }
}

export function adoptEditorId(leaseId: number, session: KeyValueStorage, editorId: string): void {
  try {
    session.setItem(`${EDITOR_PREFIX}${String(leaseId)}`, editorId);
  } catch {
    // a tab without sessionStorage keeps the adopted id in memory only
  }
}
