import { useEffect, useMemo, useSyncExternalStore } from "react";
import { ApiError, NetworkError } from "../api/errors";
import { phase1Api } from "../api/phase1Api";
import { Outbox, type KeyValueStorage } from "./outbox";
import { OutboxSender, type Failure, type SaveStatus } from "./sender";
import { ensureSession } from "./session";

/** How a failed save is handled; the server's words are shown as they are. */
export function classifySaveError(err: unknown): Failure {
  if (err instanceof NetworkError) return { kind: "offline" };
  if (err instanceof ApiError) {
    if (err.status === 409 && err.code === "submitted") return { kind: "stop", message: err.detail };
    if (err.status === 401) return { kind: "stop", message: "Your session has ended. Open your task link again; your answers are kept on this computer." };
    if (err.status === 403 || err.status === 404) return { kind: "stop", message: err.detail };
    if (err.status === 408 || err.status === 429 || err.status >= 500) return { kind: "retry", message: err.detail };
    return { kind: "drop", message: err.detail };
  }
  return { kind: "retry", message: "Saving failed; retrying." };
}

function browserStorage(): KeyValueStorage {
  try {
    return window.localStorage;
  } catch {
    const m = new Map<string, string>();
    return { getItem: (k) => m.get(k) ?? null, setItem: (k, v) => m.set(k, v), removeItem: (k) => m.delete(k) };
  }
}

export interface Saver {
  outbox: Outbox;
  sender: OutboxSender;
}

/** The outbox of one assignment and its sender, alive while the labelling page is open. */
export function useSaver(assignmentId: number, onLeaseInactive: () => void): { saver: Saver; status: SaveStatus } {
  const saver = useMemo<Saver>(() => {
    const outbox = new Outbox(browserStorage(), assignmentId);
    const sender = new OutboxSender({
      outbox,
      send: async (batch) => {
        await ensureSession();
        const res = await phase1Api.saveAnswers(
          assignmentId,
          batch.map((e) => ({
            idempotency_key: e.key,
            frame: e.frame,
            visible: e.visible,
            x: e.x,
            y: e.y,
            duration_ms: e.duration_ms ?? null,
          })),
        );
        return { saved: res.saved.map((s) => s.idempotency_key), leaseActive: res.lease_active };
      },
      classify: classifySaveError,
      isOnline: () => navigator.onLine,
    });
    return { outbox, sender };
  }, [assignmentId]);

  useEffect(() => {
    saver.sender.setOnLeaseInactive(onLeaseInactive);
  }, [saver, onLeaseInactive]);

  useEffect(() => {
    const { sender } = saver;
    sender.start();
    const online = () => {
      sender.online();
    };
    const offline = () => {
      sender.wentOffline();
    };
    window.addEventListener("online", online);
    window.addEventListener("offline", offline);
    return () => {
      window.removeEventListener("online", online);
      window.removeEventListener("offline", offline);
      sender.dispose();
    };
  }, [saver]);

  const status = useSyncExternalStore(
    (cb) => {
      const a = saver.outbox.subscribe(cb);
      const b = saver.sender.subscribe(cb);
      return () => {
        a();
        b();
      };
    },
    () => statusKey(saver.sender.status),
  );
  return { saver, status: parseStatus(status) };
}

/** useSyncExternalStore needs a stable snapshot: the status as a string. */
function statusKey(s: SaveStatus): string {
  return JSON.stringify(s);
}

function parseStatus(key: string): SaveStatus {
  return JSON.parse(key) as SaveStatus;
}
