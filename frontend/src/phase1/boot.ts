import { ApiError, NetworkError } from "../api/errors";
import type { Assignment } from "../api/phase1Api";
import type { Session } from "../api/types";
import type { LastAssignment } from "./memory";

/**
 * How the labelling page starts, as a pure function over its dependencies:
 *  - a segment submitted for this same platform assignment shows its completion code again
 *    (a reload after submitting must not silently start new work);
 *  - otherwise the server's next assignment (the current one while its lease lives: resume);
 *  - without a network, the last assignment remembered on this computer, so the worker keeps
 *    labelling and the outbox keeps the answers until the connection is back.
 */

export type BootState =
  | { kind: "task"; assignment: Assignment; offline: boolean; user: LastAssignment["user"] }
  | { kind: "done"; code: string; redirectUrl: string | null; user: LastAssignment["user"]; platformPosted: boolean }
  | { kind: "none"; user: LastAssignment["user"] }
  | { kind: "paused"; message: string; user: LastAssignment["user"] }
  | { kind: "closed"; message: string; user: LastAssignment["user"] }
  | { kind: "signed-out" }
  | { kind: "offline" }
  | { kind: "error"; error: unknown };

export interface BootDeps {
  me: () => Promise<Session>;
  get: (assignmentId: number) => Promise<Assignment>;
  next: (campaignId: number | string) => Promise<Assignment | undefined>;
  loadLast: (campaignId: number | string) => LastAssignment | null;
  saveLast: (campaignId: number | string, last: LastAssignment) => void;
}

export async function bootWork(
  campaignId: number | string,
  platformAssignment: string | null,
  deps: BootDeps,
  options: { another?: boolean } = {},
): Promise<BootState> {
  const last = deps.loadLast(campaignId);
  const sameWork = last !== null && last.platformAssignment === platformAssignment;

  const offline = (): BootState => {
    if (last && sameWork && last.completion) return done(last, last.user);
    if (last && sameWork && !last.assignment.submitted) {
      return { kind: "task", assignment: last.assignment, offline: true, user: last.user };
    }
    return { kind: "offline" };
  };

  let user: LastAssignment["user"];
  try {
    const s = await deps.me();
    user = { id: s.user.id, display_name: s.user.display_name };
  } catch (err) {
    if (err instanceof NetworkError) return offline();
    if (err instanceof ApiError && err.status === 401) return { kind: "signed-out" };
    return { kind: "error", error: err };
  }
  const mine = last !== null && sameWork && last.user !== null && String(last.user.id) === String(user.id);

  const remember = (assignment: Assignment, completion: LastAssignment["completion"]) => {
    deps.saveLast(campaignId, { assignment, platformAssignment, completion, user });
  };

  try {
    if (mine && !options.another) {
      if (last.completion) return done(last, user);
      const current = await deps.get(last.assignment.id);
      if (current.submitted && current.completion_code) {
        const completion = { code: current.completion_code, redirectUrl: current.redirect_url };
        remember(current, completion);
        return { kind: "done", code: completion.code, redirectUrl: completion.redirectUrl, user, platformPosted: false };
      }
    }
    const a = await deps.next(campaignId);
    if (!a) return { kind: "none", user };
    if (a.submitted && a.completion_code) {
      remember(a, { code: a.completion_code, redirectUrl: a.redirect_url });
      return { kind: "done", code: a.completion_code, redirectUrl: a.redirect_url, user, platformPosted: false };
    }
    remember(a, null);
    return { kind: "task", assignment: a, offline: false, user };
  } catch (err) {
    if (err instanceof NetworkError) return offline();
    if (err instanceof ApiError && err.status === 401) return { kind: "signed-out" };
    if (err instanceof ApiError && err.status === 409) {
      return { kind: err.code === "closed" ? "closed" : "paused", message: err.detail, user };
    }
    return { kind: "error", error: err };
  }
}

function done(last: LastAssignment, user: LastAssignment["user"]): BootState {
  const c = last.completion;
  if (!c) return { kind: "offline" };
  return { kind: "done", code: c.code, redirectUrl: c.redirectUrl, user, platformPosted: last.mturkPosted === true };
}
