import { useEffect, useRef } from "react";
import { ApiError } from "../api/errors";
import { phase1Api } from "../api/phase1Api";
import { ensureSession } from "./session";

/**
 * Keep the lease alive while the page is open: a heartbeat every lease/3 (at least every 10 s,
 * at most every 10 min). A 409 lease_expired means the segment was given to someone else.
 */
export function useHeartbeat(assignmentId: number, leaseSeconds: number, enabled: boolean, onExpired: () => void): void {
  const expired = useRef(onExpired);
  useEffect(() => {
    expired.current = onExpired;
  });
  useEffect(() => {
    if (!enabled) return;
    const every = Math.min(600, Math.max(10, leaseSeconds / 3)) * 1000;
    const beat = () => {
      ensureSession().then(() => phase1Api.heartbeat(assignmentId)).catch((err: unknown) => {
        if (err instanceof ApiError && err.status === 409 && err.code === "lease_expired") expired.current();
      });
    };
    const timer = window.setInterval(beat, every);
    // Coming back online (or to the tab) renews at once: the lease may be close to running out.
    window.addEventListener("online", beat);
    return () => {
      window.clearInterval(timer);
      window.removeEventListener("online", beat);
    };
  }, [assignmentId, leaseSeconds, enabled]);
}
