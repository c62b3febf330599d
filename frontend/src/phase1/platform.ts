/**
 * What a crowd platform puts in the task link, and how the finished task goes back to it.
 * MTurk (ExternalQuestion): workerId, assignmentId, hitId, turkSubmitTo; while a worker only
 * previews the HIT, assignmentId is ASSIGNMENT_ID_NOT_AVAILABLE. Prolific: PROLIFIC_PID,
 * STUDY_ID, SESSION_ID.
 */

export const MTURK_PREVIEW_ID = "ASSIGNMENT_ID_NOT_AVAILABLE";

/** Query parameters passed on to the server at entry and kept in the /work URL. */
export const PLATFORM_PARAMS = [
  "workerId",
  "assignmentId",
  "hitId",
  "turkSubmitTo",
  "PROLIFIC_PID",
  "STUDY_ID",
  "SESSION_ID",
] as const;

export function platformParams(search: URLSearchParams): Record<string, string> {
  const out: Record<string, string> = {};
  for (const key of PLATFORM_PARAMS) {
    const v = search.get(key);
    if (v !== null && v !== "") out[key] = v.slice(0, 1024);
  }
  return out;
}

export function isMturkPreview(params: Record<string, string>): boolean {
  return params.assignmentId === MTURK_PREVIEW_ID;
}

/**
 * The MTurk externalSubmit endpoint for `turkSubmitTo`, or null when it is not an MTurk host
 * (a link could otherwise make the page post the completion code anywhere).
 */
export function mturkSubmitUrl(turkSubmitTo: string | undefined): string | null {
  if (!turkSubmitTo) return null;
  let url: URL;
  try {
    url = new URL(turkSubmitTo);
  } catch {
    return null;
  }
  const host = url.hostname.toLowerCase();
  if (url.protocol !== "https:" || !(host === "mturk.com" || host.endsWith(".mturk.com"))) return null;
  return `${url.origin}/mturk/externalSubmit`;
}

export interface MturkSubmission {
  action: string;
  fields: Record<string, string>;
}

/** The form to post when an MTurk worker is done (assignmentId plus the completion code). */
export function mturkSubmission(params: Record<string, string>, completionCode: string): MturkSubmission | null {
  const action = mturkSubmitUrl(params.turkSubmitTo);
  const assignmentId = params.assignmentId;
  if (!action || !assignmentId || assignmentId === MTURK_PREVIEW_ID) return null;
  return { action, fields: { assignmentId, completion_code: completionCode } };
}

/** The /work URL for a campaign, keeping the platform's parameters (they survive a reload). */
export function workPath(campaignId: number | string, params: Record<string, string>): string {
  const q = new URLSearchParams(params).toString();
  return `/work/${encodeURIComponent(String(campaignId))}${q ? `?${q}` : ""}`;
}
