import { useEffect, useMemo, useRef, useState, useSyncExternalStore } from "react";
import { ApiError } from "../api/errors";
import { refineApi, type RefineAssignment } from "../api/refineApi";
import type { KeyValueStorage } from "../phase1/outbox";
import { ensureSession } from "../phase1/session";
import type { SaveStatus } from "../phase1/sender";
import { RefineAutosave, type Conflict } from "./autosave";
import { DraftStore, type Draft } from "./draft";
import { TrackEditor } from "./trackEditor";
import { ViewedFrames } from "./viewedFrames";

/**
 * Everything of one refinement session that outlives a render: the track editor, the frames
 * viewed, the autosave (draft + outbox + sender) and the lease heartbeat.
 */

export function browserStorage(kind: "local" | "session"): KeyValueStorage & { key?: (i: number) => string | null; length?: number } {
  try {
    return kind === "local" ? window.localStorage : window.sessionStorage;
  } catch {
    const m = new Map<string, string>();
    return {
      getItem: (k) => m.get(k) ?? null,
      setItem: (k, v) => m.set(k, v),
      removeItem: (k) => m.delete(k),
    };
  }
}

const HEARTBEAT_MS = 60_000;
const VIEWED_PERSIST_MS = 500;

/** The editor, viewed frames and autosave of one assignment (created once per assignment). */
export class RefineSession {
  readonly editor: TrackEditor;
  readonly viewed: ViewedFrames;
  readonly autosave: RefineAutosave;
  private persistTimer = 0;

  constructor(assignment: RefineAssignment, draft: Draft) {
    const { video, query } = assignment;
    this.editor = new TrackEditor(
      draft.points,
      { width: video.width, height: video.height, queryFrame: query.frame, provenance: draft.provenance },
      draft.base,
    );
    this.viewed = new ViewedFrames(video.num_frames, draft.viewed);
    const local = browserStorage("local");
    this.autosave = new RefineAutosave({
      draft,
      store: new DraftStore(local),
      storage: local,
      save: async (body) => {
        await ensureSession();
        return refineApi.save(assignment.id, body);
      },
      isOnline: () => navigator.onLine,
    });
  }

  /** Frame t was on screen (kept with the draft within half a second). */
  markViewed(t: number): void {
    if (!this.viewed.add(t) || this.persistTimer) return;
    this.persistTimer = window.setTimeout(() => {
      this.persistTimer = 0;
      this.autosave.viewedChanged(this.viewed.ranges());
    }, VIEWED_PERSIST_MS);
  }

  /** The track changed (an edit, undo or redo): keep it and save it. */
  changed(): void {
    this.autosave.changed(this.editor.toWire(), this.viewed.ranges(), this.editor.provenanceWire());
  }
}

export function useRefineSession(assignment: RefineAssignment, draft: Draft) {
  const session = useMemo(() => new RefineSession(assignment, draft), [assignment, draft]);

  const [leaseLost, setLeaseLost] = useState<string | null>(null);
  const leaseRef = useRef(leaseLost);
  useEffect(() => {
    leaseRef.current = leaseLost;
  }, [leaseLost]);

  useEffect(() => {
    const { autosave } = session;
    autosave.start();
    const online = () => {
      autosave.sender.online();
    };
    const offline = () => {
      autosave.sender.wentOffline();
    };
    window.addEventListener("online", online);
    window.addEventListener("offline", offline);
    const beat = window.setInterval(() => {
      if (assignment.submitted || leaseRef.current) return;
      void ensureSession()
        .then(() => refineApi.heartbeat(assignment.id, session.viewed.ranges()))
        .catch((err: unknown) => {
          if (err instanceof ApiError && err.status === 409) setLeaseLost(err.detail);
        });
    }, HEARTBEAT_MS);
    return () => {
      window.removeEventListener("online", online);
      window.removeEventListener("offline", offline);
      window.clearInterval(beat);
      autosave.dispose();
    };
  }, [session, assignment]);

  const statusKey = useSyncExternalStore(
    (cb) => session.autosave.subscribe(cb),
    () => JSON.stringify({ s: session.autosave.status, c: session.autosave.conflict }),
  );
  const { s: status, c: conflict } = JSON.parse(statusKey) as { s: SaveStatus; c: Conflict | null };
  return { session, status, conflict, leaseLost };
}
