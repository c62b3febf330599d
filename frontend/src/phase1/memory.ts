import type { Assignment } from "../api/phase1Api";

/**
 * What the labelling page remembers in localStorage besides the outbox: the last assignment per
 * campaign (so a reload while offline can still show the task, and a reload after submitting
 * shows the completion code instead of starting a new segment), whether the worker has
 * closed the instructions, and the address of the work page they were last on (the logo and
 * the home page lead back to it).
 */

const PREFIX = "tracklabel:phase1:";

export interface LastAssignment {
  assignment: Assignment;
  /** The MTurk assignment it was done for (a new HIT is new work). */
  platformAssignment: string | null;
  /** Set once submitted. */
  completion: { code: string; redirectUrl: string | null } | null;
  user: { id: number | string; display_name: string } | null;
  /** The MTurk externalSubmit form was posted (a reload must not post it twice). */
  mturkPosted?: boolean;
}

function storage(): Storage | null {
  try {
    return window.localStorage;
  } catch {
    return null;
  }
}

export function loadLast(campaignId: number | string): LastAssignment | null {
  try {
    const raw = storage()?.getItem(`${PREFIX}last:${String(campaignId)}`);
    return raw ? (JSON.parse(raw) as LastAssignment) : null;
  } catch {
    return null;
  }
}

export function saveLast(campaignId: number | string, last: LastAssignment): void {
  try {
    storage()?.setItem(`${PREFIX}last:${String(campaignId)}`, JSON.stringify(last));
  } catch {
    // storage full or disabled: only the offline reload loses its snapshot
  }
}

export function instructionsSeen(): boolean {
  try {
    return storage()?.getItem(`${PREFIX}instructions-seen`) === "1";
  } catch {
    return false;
  }
}

export function markInstructionsSeen(): void {
  try {
    storage()?.setItem(`${PREFIX}instructions-seen`, "1");
  } catch {
    // ignore
  }
}

/** The work page (path and query string) the worker is on, so the logo leads back to it. */
export function rememberWorkPage(path: string): void {
  try {
    storage()?.setItem(`${PREFIX}work-page`, path);
  } catch {
    // ignore: the logo then leads to the home page
  }
}

export function lastWorkPage(): string | null {
  try {
    const path = storage()?.getItem(`${PREFIX}work-page`) ?? null;
    // Only a path of this app's work pages, never another origin.
    return path && /^\/work\/\d+(\?|$)/.test(path) ? path : null;
  } catch {
    return null;
  }
}
