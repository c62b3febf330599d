import { ApiError, NetworkError } from "../api/errors";
import type { RefineAssignment } from "../api/refineApi";
import type { KeyValueStorage } from "../phase1/outbox";
import { newIdempotencyKey } from "../phase1/outbox";
import { frameList } from "./provenance";
import { DraftStore, adoptEditorId, editorIdFor, type Draft } from "./draft";

/**
 * How the refiner's player starts, as a function over its dependencies: the assignment from
 * the server (remembered in localStorage, so a reload without a network still opens the track),
 * then this tab's draft: its unsaved edits win over the server's head (they are sent first);
 * without unsaved edits the server's head is the truth.
 */

export type PlayerBoot =
  | { kind: "ready"; assignment: RefineAssignment; draft: Draft; offline: boolean; restored: boolean }
  | { kind: "signed-out" }
  | { kind: "offline" }
  | { kind: "error"; error: unknown };

export interface PlayerBootDeps {
  get: (leaseId: number) => Promise<RefineAssignment>;
  local: KeyValueStorage;
  session: KeyValueStorage;
  store: DraftStore;
  newEditorId?: () => string;
}

const ASSIGNMENT_PREFIX = "tracklabel:refine:assignment:";

export function rememberAssignment(local: KeyValueStorage, a: RefineAssignment): void {
  try {
    local.setItem(`${ASSIGNMENT_PREFIX}${String(a.id)}`, JSON.stringify(a));
  } catch {
    // storage full: the page still works online
  }
}

export function rememberedAssignment(local: KeyValueStorage, leaseId: number): RefineAssignment | null {
  try {
    const raw = local.getItem(`${ASSIGNMENT_PREFIX}${String(leaseId)}`);
    return raw ? (JSON.parse(raw) as RefineAssignment) : null;
  } catch {
    return null;
  }
}

export async function bootPlayer(leaseId: number, deps: PlayerBootDeps): Promise<PlayerBoot> {
  let assignment: RefineAssignment;
  let offline = false;
  try {
    assignment = await deps.get(leaseId);
    rememberAssignment(deps.local, assignment);
  } catch (err) {
    if (err instanceof ApiError && err.status === 401) return { kind: "signed-out" };
    const known = err instanceof NetworkError ? rememberedAssignment(deps.local, leaseId) : null;
    if (!known) return err instanceof NetworkError ? { kind: "offline" } : { kind: "error", error: err };
    assignment = known;
    offline = true;
  }
  let editorId = editorIdFor(leaseId, deps.session, deps.newEditorId ?? newIdempotencyKey);
  let draft = deps.store.load(leaseId, editorId);
  if (!draft || draft.version <= draft.savedVersion) {
    // A tab that was closed with edits the server never got: take them over.
    const orphan = deps.store.orphans(leaseId, editorId)[0];
    if (orphan) {
      editorId = orphan;
      adoptEditorId(leaseId, deps.session, orphan);
      draft = deps.store.load(leaseId, orphan);
    }
  }
  const unsaved = draft !== null && draft.version > draft.savedVersion && !assignment.submitted;
  if (draft && unsaved) {
    return { kind: "ready", assignment, draft, offline, restored: true };
  }
  const fresh: Draft = {
    leaseId,
    editorId,
    parentId: assignment.head_revision_id,
    base: draft?.base.length === assignment.points.length ? draft.base : assignment.points,
    points: assignment.points,
    // frameList: an assignment remembered before assist existed has no provenance lists.
    provenance: { machine_frames: frameList(assignment.machine_frames), confirmed_frames: frameList(assignment.confirmed_frames), not_filled: [] },
    // Frames viewed under this lease: the server's, and any this tab had not sent yet.
    viewed: [...assignment.viewed, ...(draft?.viewed ?? [])].map(([a, b]) => [a, b]),
    version: 0,
    savedVersion: 0,
    updatedAt: Date.now(),
  };
  deps.store.save(fresh);
  return { kind: "ready", assignment, draft: fresh, offline, restored: false };
}
